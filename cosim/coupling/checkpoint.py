"""Checkpoints of a co-simulation: every FMU's serialized FMU state and the results so far.

    /record          (n_done + 1, n_recorded) recorded values at t_0 .. t_n_done
    /iterations      (n_done,) passes per step
    /states/<fmu>    uint8 bytes of fmi2SerializeFMUstate
    attrs: format, n_done, resumable (JSON of the run without t_end), previous_outputs (the
           coupled FMU outputs at t_n-1, JSON), + provenance

Written to a temporary file and renamed, so a crash while writing keeps the previous one.
A run resumes from it with the same FMUs, parameters, connections and master settings; only
t_end may differ (to extend a run).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from solver.errors import ConfigError
from solver.files import atomic_path
from solver.provenance import write_provenance

FORMAT = "buzzsim-cosim-checkpoint-1"


def resumable_settings(settings: dict[str, Any]) -> str:
    """The part of a run's settings a checkpoint must match (all but t_end and FMU paths)."""
    options = {k: v for k, v in settings["options"].items() if k != "t_end"}
    fmus = [{k: v for k, v in f.items() if k != "path"} for f in settings["fmus"]]
    return json.dumps(
        {"options": options, "fmus": fmus, "connections": settings["connections"]},
        sort_keys=True,
        default=str,
    )


@dataclass
class Checkpoint:
    n_done: int
    record: np.ndarray
    iterations: np.ndarray
    states: dict[str, bytes]
    previous_outputs: list[list[float]] | None = None  # outputs at t_n-1 (midpoint holds)


def write_checkpoint(path: str | Path, settings: dict[str, Any], checkpoint: Checkpoint) -> None:
    import h5py

    with atomic_path(path) as part, h5py.File(part, "w") as f:
        write_provenance(f, settings)
        f.attrs["format"] = FORMAT
        f.attrs["n_done"] = checkpoint.n_done
        f.attrs["resumable"] = resumable_settings(settings)
        f.attrs["previous_outputs"] = json.dumps(checkpoint.previous_outputs)
        f.create_dataset("record", data=checkpoint.record)
        f.create_dataset("iterations", data=checkpoint.iterations)
        group = f.create_group("states")
        for name, blob in checkpoint.states.items():
            group.create_dataset(name, data=np.frombuffer(blob, dtype=np.uint8))


def read_checkpoint(path: str | Path, settings: dict[str, Any]) -> Checkpoint:
    """Read a checkpoint; ConfigError if it is not one or belongs to another run."""
    import h5py

    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ConfigError(f"checkpoint {str(path)!r} is not readable HDF5: {exc}") from None
    with f:
        if f.attrs.get("format") != FORMAT:
            raise ConfigError(f"{str(path)!r} is not a co-simulation checkpoint ({FORMAT})")
        if f.attrs["resumable"] != resumable_settings(settings):
            raise ConfigError(
                f"checkpoint {str(path)!r} is of another run (FMUs, parameters, connections or "
                "master settings differ; only t_end may change): remove it or start afresh"
            )
        return Checkpoint(
            n_done=int(f.attrs["n_done"]),
            record=f["record"][()],
            iterations=f["iterations"][()],
            states={name: ds[()].tobytes() for name, ds in f["states"].items()},
            previous_outputs=json.loads(f.attrs.get("previous_outputs", "null")),
        )
