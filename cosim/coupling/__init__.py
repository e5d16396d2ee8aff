"""The co-simulation itself: the fixed-step master on fmpy, FMU instances, the buzz loop, TOML
configurations (and their SSP export), checkpoints, results and the operating-range guard.
May import `cosim.export` (FMUs built on demand), `rom`, `solver`; not `cosim.study`, `cosim.cli`.
"""
