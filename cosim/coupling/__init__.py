"""The co-simulation itself: the fixed-step master on fmpy, FMU instances, the buzz loop, TOML
configurations (and their SSP export), checkpoints, results, buzz analysis and plots.
May import `cosim.export` (FMUs built on demand), `rom` and `solver`; not `cosim.study`,
`cosim.cli`.
"""
