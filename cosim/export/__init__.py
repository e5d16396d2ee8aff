"""Building FMUs: the pythonfmu slaves of `fmu_sources/` packed and validated, the native C ROM
and hinge FMUs, the loop (container) FMU, the shared FMI pieces and the FMU cache.
May import `rom` and `solver` only (the slave scripts are read as files, not imported).
"""
