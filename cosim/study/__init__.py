"""Studies made of many runs: the resumable pipeline, the paper's study and its report, the
one-minute demo, and campaigns on Dask.
May import `cosim.coupling`, `cosim.export`, `rom` and `solver`; never `cosim.cli`.
"""
