"""buzzsim co-simulation, in four rooms whose imports run one way (cli -> study -> coupling ->
export -> rom, solver; `tests/test_import_graph.py` holds the code to it):

- `cosim.coupling`: the FMI 2.0 master on fmpy and what it needs (FMU instances, the buzz loop,
  TOML configurations and their SSP form, checkpoints, results, buzz analysis, plots);
- `cosim.export`: building FMUs (pythonfmu slaves, native C ROM and hinge, the loop FMU, cache);
- `cosim.study`: studies made of many runs (the paper's pipeline and report, the demo, campaigns);
- `cosim.cli`: the `buzzsim` command line.

Importing this package is cheap (no numba, no fmpy): the heavy modules are imported where used.
"""

#: The public names, importable from `cosim` whatever room they live in (loaded on first use).
_PUBLIC = {
    "run_buzz": "cosim.coupling.buzz",
    "cosimulate": "cosim.coupling.master",
    "analyze_result": "cosim.coupling.runner",
    "load_config": "cosim.coupling.config",
    "build_fmu": "cosim.export.fmu_build",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    """PEP 562: import the module of a public name on first access."""
    if name not in _PUBLIC:
        raise AttributeError(f"module 'cosim' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(_PUBLIC[name]), name)
