"""TOML configuration of a co-simulation: FMUs, parameters, connections, master and outputs.

    [experiment]                      # MasterOptions (all optional)
    t_end = 0.5
    step = 5e-4
    scheme = "gauss-seidel"           # or "jacobi"
    iterate = false                   # strong coupling per step
    tolerance = 1e-10
    max_iterations = 20
    record = ["hinge.delta", "aero.C_MH"]   # default: every output

    [[fmu]]                           # in Gauss-Seidel order
    name = "hinge"
    build = "hinge"                   # build a buzzsim FMU (cached), or: path = "hinge.fmu"
    [fmu.parameters]
    I_H = 0.554
    delta_start = 0.0698

    [[fmu]]
    name = "aero"
    build = "rom"
    model = "rom.h5"                  # the trained ROM (build = "rom"); table = "x.csv" (signal)

    [[connection]]
    from = "hinge.delta"
    to = "aero.delta"
    # hold = "midpoint"               # for a moment the target integrates (cosim.coupling.master)

    [output]                          # all optional
    hdf5 = "runs/buzz.h5"
    csv = "runs/buzz.csv"
    plot = "runs/buzz.png"
    checkpoint = "runs/buzz.ckpt.h5"  # written on Ctrl-C and every checkpoint_every steps
    checkpoint_every = 0

    [analysis]                        # optional buzz analysis and plot
    delta = "hinge.delta"
    c_mh = "aero.C_MH"
    mach = 0.82                       # U_inf of FreeStream(mach) for k = 2 pi f c / U
    transient = 0.5

Relative paths are relative to the TOML file. Unknown keys are errors naming the allowed ones.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cosim.coupling.master import Connection, FmuSpec, MasterOptions
from solver.errors import ConfigError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_FMU_KEYS = {"name", "path", "build", "model", "table", "parameters"}
_RESOURCE_KEYS = {"model": "rom_model.h5", "table": "table.csv"}
_OUTPUT_KEYS = {"hdf5", "csv", "plot", "checkpoint", "checkpoint_every"}
_ANALYSIS_KEYS = {"delta", "c_mh", "mach", "transient"}
_EXPERIMENT_KEYS = set(MasterOptions.__dataclass_fields__)


@dataclass(frozen=True)
class FmuEntry:
    """An FMU of the configuration: a file, or a buzzsim FMU kind to build."""

    name: str
    path: Path | None = None
    build: str | None = None
    resources: Mapping[str, Path] = field(default_factory=dict)
    parameters: Mapping[str, float | str] = field(default_factory=dict)


@dataclass(frozen=True)
class CosimConfig:
    """A parsed configuration (see the module docstring)."""

    fmus: tuple[FmuEntry, ...]
    connections: tuple[Connection, ...]
    options: MasterOptions
    outputs: Mapping[str, Path]
    analysis: Mapping[str, Any] | None
    source: Path | None = None

    def fmu_specs(self, cache_dir: Path | None = None) -> list[FmuSpec]:
        """FmuSpecs for the master; FMUs to build are built once into `cache_dir`."""
        from cosim.export.cache import cached_fmu, default_cache_dir

        specs = []
        for entry in self.fmus:
            path = entry.path
            if path is None:
                resources = {_RESOURCE_KEYS[key]: value for key, value in entry.resources.items()}
                path = cached_fmu(
                    entry.build, cache_dir or default_cache_dir(), resources=resources
                )
            specs.append(FmuSpec(entry.name, path, dict(entry.parameters)))
        return specs


def _check_keys(where: str, table: Mapping[str, Any], allowed: set[str]) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ConfigError(f"{where}: unknown keys {unknown}; allowed: {sorted(allowed)}")


def parse_config(data: Mapping[str, Any], base: Path = Path()) -> CosimConfig:
    """Check and convert the TOML tables; relative paths are taken from `base`."""
    _check_keys("configuration", data, {"experiment", "fmu", "connection", "output", "analysis"})
    experiment = dict(data.get("experiment", {}))
    _check_keys("[experiment]", experiment, _EXPERIMENT_KEYS)
    if "record" in experiment:
        experiment["record"] = tuple(experiment["record"])
    options = MasterOptions(**experiment)

    raw_fmus = data.get("fmu", [])
    if not raw_fmus:
        raise ConfigError("configuration: no [[fmu]] table; each FMU needs name and path|build")
    fmus = []
    for i, raw in enumerate(raw_fmus):
        where = f"[[fmu]] #{i + 1}"
        _check_keys(where, raw, _FMU_KEYS)
        if "name" not in raw or ("path" in raw) == ("build" in raw):
            raise ConfigError(f"{where}: give name and exactly one of path, build")
        resources = {k: base / raw[k] for k in _RESOURCE_KEYS if k in raw}
        fmus.append(
            FmuEntry(
                name=str(raw["name"]),
                path=base / raw["path"] if "path" in raw else None,
                build=raw.get("build"),
                resources=resources,
                parameters=dict(raw.get("parameters", {})),
            )
        )
    connections = []
    for i, raw in enumerate(data.get("connection", [])):
        _check_keys(f"[[connection]] #{i + 1}", raw, {"from", "to", "hold"})
        if not {"from", "to"} <= set(raw):
            raise ConfigError(f"[[connection]] #{i + 1}: needs from and to")
        connections.append(
            Connection(str(raw["from"]), str(raw["to"]), str(raw.get("hold", "value")))
        )
    outputs = dict(data.get("output", {}))
    _check_keys("[output]", outputs, _OUTPUT_KEYS)
    analysis = data.get("analysis")
    if analysis is not None:
        _check_keys("[analysis]", analysis, _ANALYSIS_KEYS)
        if not {"delta", "c_mh"} <= set(analysis):
            raise ConfigError("[analysis]: needs delta and c_mh ('fmu.variable')")
    return CosimConfig(
        fmus=tuple(fmus),
        connections=tuple(connections),
        options=options,
        outputs={k: v if k == "checkpoint_every" else base / v for k, v in outputs.items()},
        analysis=analysis,
    )


def load_config(path: str | Path) -> CosimConfig:
    """Read and check a TOML configuration file."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"configuration file {str(path)!r} does not exist")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from exc
    config = parse_config(data, base=path.resolve().parent)
    return CosimConfig(**{**config.__dict__, "source": path.resolve()})
