"""Co-simulation results on disk: HDF5 with provenance, and CSV.

HDF5 layout (`write_hdf5`):

    /time                       (n,) s, the communication points t_0 .. t_{n-1}
    /values/<fmu.variable>      (n,) in the FMU's SI unit (attribute `unit`)
    /iterations                 (n-1,) passes per step (1 without strong coupling)
    /valid                      (n,) 1 where the point is within the loop's operating range
                                (a ROM's training range), 0 from where it left it
    /analysis (attributes)      buzz analysis, when given (of the valid points only)
    root attributes             status, message, wall_time_s, warnings (JSON list),
                                valid_until_s (last valid time; NaN: none valid) +
                                provenance (settings JSON, code version, date, command)

The CSV has the same columns plus ``valid`` (1/0).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from cosim.coupling.master import CosimResult
from solver.buzz_analysis import BuzzAnalysis
from solver.files import atomic_path
from solver.provenance import write_provenance


def write_hdf5(
    result: CosimResult,
    path: str | Path,
    *,
    analysis: BuzzAnalysis | None = None,
    settings: Mapping[str, Any] | None = None,
) -> Path:
    """Write a result (possibly partial: see `result.status`) to HDF5; returns the path.

    `settings` (e.g. the CLI's effective options) are stored with the master's settings.
    """
    import h5py

    path = Path(path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        write_provenance(f, {**result.settings, **dict(settings or {})})
        f.attrs["status"] = result.status
        f.attrs["message"] = result.message
        f.attrs["wall_time_s"] = result.wall_time
        f.attrs["warnings"] = json.dumps(result.warnings)
        f.create_dataset("time", data=result.time).attrs["unit"] = "s"
        group = f.create_group("values")
        for name, values in result.values.items():
            ds = group.create_dataset(name, data=values)
            ds.attrs["unit"] = result.units.get(name, "")
        f.create_dataset("iterations", data=result.iterations)
        valid = valid_mask(result)
        f.create_dataset("valid", data=valid.astype(np.int8))
        f.attrs["valid_until_s"] = float(result.time[valid][-1]) if valid.any() else math.nan
        if analysis is not None:
            g = f.create_group("analysis")
            for key, value in analysis.as_dict().items():
                g.attrs[key] = value
    return path


def read_hdf5(path: str | Path) -> CosimResult:
    """Read a result written by `write_hdf5`."""
    import h5py

    with h5py.File(path, "r") as f:
        return CosimResult(
            time=f["time"][()],
            values={name: ds[()] for name, ds in f["values"].items()},
            iterations=f["iterations"][()],
            status=str(f.attrs["status"]),
            message=str(f.attrs["message"]),
            settings=json.loads(f.attrs["settings"]),
            wall_time=float(f.attrs["wall_time_s"]),
            units={name: str(ds.attrs.get("unit", "")) for name, ds in f["values"].items()},
            warnings=json.loads(f.attrs.get("warnings", "[]")),
            valid_points=_valid_points(f["valid"][()]) if "valid" in f else None,
        )


def valid_mask(result: CosimResult) -> np.ndarray:
    """True for the points within the loop's operating range (`CosimResult.valid_points`)."""
    return np.arange(len(result.time)) < result.n_valid


def _valid_points(valid: np.ndarray) -> int | None:
    invalid = np.flatnonzero(valid == 0)
    return int(invalid[0]) if invalid.size else None


def write_csv(result: CosimResult, path: str | Path) -> Path:
    """time and every recorded variable as columns, full precision, one header line."""
    path = Path(path)
    names = list(result.values)
    table = np.column_stack(
        [result.time] + [result.values[n] for n in names] + [valid_mask(result).astype(float)]
    )
    with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["time", *names, "valid"])
        writer.writerows(table.tolist())
    return path
