"""Steady RANS runs of the validation scripts: the wake-spacing tag of their output names, and
`run_steady` in resumable pieces (long fine-grid runs checkpoint and survive a kill).

`solver.runs.run_steady` writes its checkpoint only at the end. `steady_in_pieces` calls it
for `piece` iterations at a time, each piece starting from the previous one's final state
with the CFL ramp where the previous piece left it (cfl_start = the CFL of the cumulative
iteration), so the iterates are those of one uninterrupted run (to round-off, 1e-14
measured). After each piece the results file carries the cumulative residual
history (`steady/residual`) and the attributes `iterations`, `wall_s`, `complete`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np

from solver.errors import DivergenceError
from solver.runs import run_steady
from solver.stepper import CfdConfig, CfdStepper


def wake_tag(growth: float | None) -> str:
    """File-name suffix of a run on CfdConfig(wake_spacing_growth=growth): '' when the option
    was not given (the committed q = 1 files), else '_q<growth>' (also '_q1' for a rerun of
    q = 1, so it never overwrites them)."""
    return "" if growth is None else f"_q{growth:g}"


@dataclasses.dataclass(frozen=True)
class SteadyRecord:
    """What a (possibly pieced) steady run reached: iterations, residual history (density RMS),
    its drop in orders overall and over the last 1000 iterations, the wall time."""

    iterations: int
    history: np.ndarray
    wall_s: float

    @property
    def drop(self) -> float:
        """log10(first / last residual)."""
        return float(np.log10(self.history[0] / self.history[-1]))

    @property
    def drop_last_1000(self) -> float:
        """log10 of the residual 1000 iterations before the end over the last one."""
        return float(np.log10(self.history[-min(1001, len(self.history))] / self.history[-1]))

    @property
    def seconds_per_iteration(self) -> float:
        return self.wall_s / max(self.iterations, 1)


def read_record(out: Path) -> SteadyRecord | None:
    """The record of a results file written by `steady_in_pieces`, None if there is none."""
    if not out.is_file():
        return None
    with h5py.File(out, "r") as f:
        if "wall_s" not in f.attrs:
            return None
        return SteadyRecord(
            int(f.attrs["iterations"]), f["steady/residual"][...], float(f.attrs["wall_s"])
        )


def _resumable(checkpoint: Path, cfg: CfdConfig) -> CfdStepper | None:
    """The stepper of `checkpoint` if it is a state of `cfg` (the same settings but the steady
    budget and CFL start) on the grid the current code builds for it, else None."""
    if not checkpoint.is_file():
        return None
    st, _ = CfdStepper.load_checkpoint(checkpoint)
    free = {"steady_max_iter", "steady_drop", "cfl_start"}
    saved, wanted = st.config.as_dict(), cfg.as_dict()
    if any(saved[k] != wanted[k] for k in wanted if k not in free):
        return None
    same_grid = np.array_equal(st.grid.x, st.mesh.x_n) and np.array_equal(st.grid.y, st.mesh.y_n)
    return st if same_grid else None


def _sequenced(out: Path) -> bool:
    """Whether the run in `out` started from a given state (its provenance `run.sequenced`)."""
    with h5py.File(out, "r") as f:
        return bool(json.loads(f.attrs["settings"])["run"].get("sequenced", False))


def _is_complete(out: Path) -> bool:
    """Whether the run in `out` reached its target (iterations or drop)."""
    with h5py.File(out, "r") as f:
        return bool(f.attrs.get("complete", False))


def steady_in_pieces(
    cfg: CfdConfig,
    out: Path,
    *,
    initial_state: np.ndarray | None = None,
    piece: int = 0,
    log: Callable[[str], None] = print,
) -> tuple[CfdStepper, SteadyRecord]:
    """Steady run of `cfg` (cfg.steady_max_iter iterations or cfg.steady_drop orders) written to
    `out` and its checkpoint by `run_steady`, in pieces of `piece` iterations (0: one piece).
    Resumes from out's checkpoint when `out` holds an unfinished record of this function and the
    checkpoint is a state of `cfg` on the grid the current code builds (then `initial_state` is
    ignored); returns the final stepper and the record (at once, the stepper from the
    checkpoint, for a complete one). A divergence re-raises DivergenceError with the cumulative
    iteration in the message; the checkpoint of the last finished piece stays."""
    target = cfg.steady_max_iter
    pt = cfg.pseudo_time()
    checkpoint = out.with_suffix(".checkpoint.h5")
    done = read_record(out)
    resumable = _resumable(checkpoint, cfg) if done is not None else None
    if resumable is None:
        if done is not None:
            log(f"{out.name}: other settings or another grid than this run's: starting afresh")
        done = None
    elif _is_complete(out) and (done.iterations >= target or done.drop >= cfg.steady_drop):
        return resumable, done
    else:
        initial_state = resumable.q
        log(f"{out.name}: resuming at iteration {done.iterations}")
    sequenced = initial_state is not None if done is None else _sequenced(out)
    history = [] if done is None else list(done.history)
    wall = 0.0 if done is None else done.wall_s
    state = initial_state
    while True:
        n_done = len(history)
        size = target - n_done if piece <= 0 else min(piece, target - n_done)
        reached = math.log10(history[0] / history[-1]) if history else 0.0
        piece_cfg = dataclasses.replace(
            cfg, steady_max_iter=size, steady_drop=cfg.steady_drop - reached,
            cfl_start=pt.cfl(n_done),
        )  # fmt: skip
        t0 = time.perf_counter()
        try:
            st = run_steady(piece_cfg, out, initial_state=state, overwrite=True)
        except DivergenceError as exc:
            raise DivergenceError(
                f"{exc} (piece starting at cumulative iteration {n_done}: add that to the "
                f"iteration above); last piece's state in {str(checkpoint)!r}"
            ) from None
        wall += time.perf_counter() - t0
        history += list(st.steady_result.history)
        record = SteadyRecord(len(history), np.asarray(history), wall)
        complete = record.drop >= cfg.steady_drop or record.iterations >= target
        with h5py.File(out, "a") as f:
            del f["steady/residual"]
            f["steady"].create_dataset("residual", data=np.asarray(history))
            settings = json.loads(f.attrs["settings"])
            settings["run"]["sequenced"] = sequenced  # the first piece's start, not this one's
            f.attrs["settings"] = json.dumps(settings)
            f.attrs.update(
                iterations=len(history), wall_s=wall, complete=complete, piece=piece,
                target_iterations=target, wake_spacing_growth=cfg.wake_growth,
            )  # fmt: skip
        log(
            f"{out.name}: iteration {record.iterations}, drop {record.drop:.2f} orders, "
            f"CL {st.loads.CL:.4f}, CMH {st.loads.CMH:.5f}, {wall:.0f} s"
        )
        if complete:
            return st, record
        state = st.q
