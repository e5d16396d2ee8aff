"""CFD runs of the reproduce pipeline, resumable: prescribed deflection (forced) and free
aileron (monolithic, eq. 4 inside the sub-iterations), on `solver.stepper.CfdStepper`.

Both advance the stepper one physical step at a time and every ``checkpoint_every`` steps
write `CfdStepper.save_checkpoint` with the history so far in its ``extra`` group (written to
a temporary file, then renamed, so a crash never leaves a torn checkpoint). Called again with
the same checkpoint path, a run resumes from it bit-identically (the solver's guarantee) and
returns the whole history: Ctrl-C or a crash loses at most the steps since the last
checkpoint.

History arrays, one value per time level t_k = k dt, k = 0..N (k = 0 is the steady start):
t (s), delta (rad), CL, CD, CM, CMH, and per step the sub-iterations and the residual drop
reached (orders; index 0 is the steady solve's). ``cfd_wall_s`` sums the wall time of all
sessions of the run, ``steady_wall_s`` is the part the steady initial solution took.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from solver.errors import ConfigError, DivergenceError

LOAD_NAMES = ("CL", "CD", "CM", "CMH")
STEP_NAMES = ("subiterations", "drop_orders")


def _new_history(n_levels: int) -> dict[str, np.ndarray]:
    names = ("delta", *LOAD_NAMES, *STEP_NAMES)
    return {name: np.full(n_levels, np.nan) for name in names}


def _record(hist: dict[str, np.ndarray], k: int, st: Any) -> None:
    hist["delta"][k] = st.delta
    for name in LOAD_NAMES:
        hist[name][k] = getattr(st.loads, name)
    if st.last_step is not None:
        hist["subiterations"][k] = st.last_step.subiterations
        hist["drop_orders"][k] = st.last_step.drop_orders


def _save(st: Any, path: Path, hist: Mapping[str, np.ndarray], extra: Mapping[str, Any]) -> None:
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    st.save_checkpoint(tmp, extra={**{f"hist_{k}": v for k, v in hist.items()}, **extra})
    tmp.replace(path)


def _resume(
    checkpoint: Path, config: Any, n_levels: int
) -> tuple[Any, dict[str, np.ndarray], dict[str, Any]] | None:
    """(stepper, history, extra) from a checkpoint of the same configuration, else None."""
    from solver.stepper import CfdStepper

    if not checkpoint.is_file():
        return None
    st, extra = CfdStepper.load_checkpoint(checkpoint)
    if st.config != config:
        raise ConfigError(
            f"checkpoint {str(checkpoint)!r} holds a run of another configuration "
            f"({st.config}); delete it to start over with {config}"
        )
    hist = _new_history(n_levels)
    done = st.step_count
    for name in hist:
        hist[name][: done + 1] = np.asarray(extra[f"hist_{name}"])[: done + 1]
    return st, hist, extra


def _start(
    checkpoint: Path, config: Any, n_levels: int
) -> tuple[Any, dict[str, np.ndarray], dict[str, Any], float, float]:
    """(stepper, history, checkpoint extra, wall time so far, steady wall time): resumed from
    the checkpoint if there is one, else a new run after its steady solution (level 0 of the
    history recorded, its sub-iterations entry = the steady iterations)."""
    from solver.stepper import CfdStepper

    start = time.perf_counter()
    resumed = _resume(checkpoint, config, n_levels)
    if resumed is None:
        st, hist = CfdStepper(config), _new_history(n_levels)
        _record(hist, 0, st)
        hist["subiterations"][0] = getattr(st.steady_result, "iterations", np.nan)
        return st, hist, {}, 0.0, time.perf_counter() - start
    st, hist, extra = resumed
    steady_wall = float(extra.get("steady_wall_s", np.nan))  # absent: older checkpoints
    return st, hist, extra, float(extra["cfd_wall_s"]), steady_wall


def _finish(
    hist: dict[str, np.ndarray], dt: float, wall: float, steady_wall: float, st: Any
) -> dict[str, Any]:
    n = hist["delta"].size
    out: dict[str, Any] = {"t": np.arange(n) * dt, **hist}
    out["cfd_wall_s"] = wall
    out["steady_wall_s"] = steady_wall
    out["config"] = st.config.as_dict()
    out["steady_iterations"] = getattr(st.steady_result, "iterations", -1)
    return out


def forced_run(
    cfd: Mapping[str, Any],
    delta: np.ndarray,
    checkpoint: Path,
    *,
    checkpoint_every: int = 100,
    on_step: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """CFD with a prescribed deflection delta[k] (rad) at t_k = k dt, k = 0..N.

    ``cfd``: keyword arguments of `solver.stepper.CfdConfig` (without delta_start, which is
    delta[0]: the steady initial solution is computed there). Returns the history (module
    docstring).
    """
    from solver.stepper import CfdConfig

    delta = np.asarray(delta, dtype=float)
    if delta.ndim != 1 or delta.size < 2 or not np.all(np.isfinite(delta)):
        raise ConfigError(f"delta must be 1-D, finite, >= 2 samples; got shape {delta.shape}")
    config = CfdConfig(**{**dict(cfd), "delta_start": float(delta[0])})
    n_levels = delta.size
    start = time.perf_counter()
    st, hist, _, wall0, steady_wall = _start(Path(checkpoint), config, n_levels)
    for k in range(st.step_count + 1, n_levels):
        st.advance(delta[k])
        _record(hist, k, st)
        if k % checkpoint_every == 0 or k == n_levels - 1:
            wall = wall0 + time.perf_counter() - start
            _save(st, Path(checkpoint), hist, {"cfd_wall_s": wall, "steady_wall_s": steady_wall})
        if on_step is not None:
            on_step(k, n_levels - 1)
    return _finish(hist, config.dt, wall0 + time.perf_counter() - start, steady_wall, st)


def free_run(
    cfd: Mapping[str, Any],
    *,
    inertia: float,
    stiffness: float,
    delta_start: float,
    t_end: float,
    checkpoint: Path,
    checkpoint_every: int = 100,
    on_step: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Monolithic free-aileron CFD (eq. 4 strongly coupled in the sub-iterations), released at
    rest from delta_start (rad) after the steady solution there, to t_end (s).

    A step the solver refuses (|delta| beyond the mesh deformation's 15 deg, a divergence)
    ends the run there: the history after it is NaN and ``stop`` says why (else "").
    """
    from solver.aeroelastic import FreeAileron
    from solver.stepper import CfdConfig

    config = CfdConfig(**{**dict(cfd), "delta_start": float(delta_start)})
    n_levels = math.ceil(t_end / config.dt - 1e-9) + 1
    aileron = FreeAileron(
        inertia=inertia,
        stiffness=stiffness,
        delta_start=delta_start,
        q_inf=config.freestream().q_inf,
        c_ref=config.freestream().c_ref,
        scheme=config.time_scheme,
    )
    start = time.perf_counter()
    st, hist, extra, wall0, steady_wall = _start(Path(checkpoint), config, n_levels)
    if extra:
        aileron.set_state({k: float(extra[f"aileron_{k}"]) for k in aileron.get_state()})
    stop = ""
    for k in range(st.step_count + 1, n_levels):
        saved = (st.get_state(), aileron.get_state())
        try:
            st.advance_free(aileron)
        except (ConfigError, DivergenceError) as exc:  # e.g. |delta| beyond the mesh's range
            st.set_state(saved[0])
            aileron.set_state(saved[1])
            stop = f"stopped at t = {k * config.dt:.5g} s: {exc}"
            for values in hist.values():
                values[k:] = np.nan
            break
        _record(hist, k, st)
        if k % checkpoint_every == 0 or k == n_levels - 1:
            wall = wall0 + time.perf_counter() - start
            state = {f"aileron_{name}": v for name, v in aileron.get_state().items()}
            _save(st, Path(checkpoint), hist, {"cfd_wall_s": wall, "steady_wall_s": steady_wall,
                                               **state})  # fmt: skip
        if on_step is not None:
            on_step(k, n_levels - 1)
    out = _finish(hist, config.dt, wall0 + time.perf_counter() - start, steady_wall, st)
    out["stop"] = stop
    return out


def write_history(group: Any, run: Mapping[str, Any]) -> None:
    """The history datasets of a run into an h5py group (units as attributes), the CFD
    configuration and wall time as attributes."""
    import json

    units = {"t": "s", "delta": "rad"}
    for name in ("t", "delta", *LOAD_NAMES, *STEP_NAMES):
        ds = group.create_dataset(name, data=np.asarray(run[name]))
        ds.attrs["unit"] = units.get(name, "1")
    group.attrs["cfd_config"] = json.dumps(run["config"], sort_keys=True)
    group.attrs["cfd_wall_s"] = float(run["cfd_wall_s"])
    group.attrs["steady_wall_s"] = float(run["steady_wall_s"])
    group.attrs["n_steps"] = int(np.asarray(run["t"]).size - 1)
    group.attrs["stop"] = run.get("stop", "")
