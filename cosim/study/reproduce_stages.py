"""The stages of the paper's workflow (Zahn & Breitsamter 2020, Sec. 4), as functions
``stage(ctx, **params)`` for `cosim.study.reproduce.Pipeline` (each writes into ``ctx.output``).

Training signal (Sec. 4.1, `rom.signals.training_signal`): an APRBS of the deflection within +-12
deg at M 0.82, alpha -1 deg. Its time scales come from the buzz period: at k = 0.76 (Table 1)
f_B = k U_inf / (2 pi c) = 32.7 Hz, T_B = 30.6 ms = 61 steps of dt = 5e-4 s.

* hold times 15..120 steps (T_B/4 .. 2 T_B): the shortest holds put energy up to about twice
  the buzz frequency, the longest let the hinge moment settle to its static value (the
  step response decays within about 2 T_B), and the mean hold of ~1.1 T_B switches at about
  the buzz rate;
* ramps limited to 2 deg per step (4000 deg/s): a buzz cycle of 10 deg amplitude at f_B moves
  at most 2 pi f_B 10 deg = 2050 deg/s, so the ramps cover twice the rates of buzz without the
  infinite rate of a jump (which buzz never shows and which would shake the mesh deformation);
* a first hold at 0 deg (the steady start) of one buzz period;
* the length N from the CPU budget (one core, <= 40 min): see docs/validation/paper.md.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from typing import Any

import numpy as np

from cosim.study.reproduce import StageContext
from cosim.study.reproduce_cfd import forced_run, free_run, write_history
from solver.errors import ConfigError

SOLVER_DIR = Path(__file__).resolve().parents[2] / "solver"


def solver_fingerprint() -> str:
    """SHA-256 (16 hex) of the solver's source files: which CFD code made a data set."""
    digest = hashlib.sha256()
    for path in sorted(SOLVER_DIR.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def harmonic_signal(
    k_red: float, delta_min_deg: float, delta_max_deg: float, periods: float, dt: float,
    u_inf: float = 270.0,
) -> np.ndarray:  # fmt: skip
    """delta(t_k) = mean + amp sin(omega t_k) (rad), omega = k U/c, for `periods` periods."""
    omega = k_red * u_inf  # c_ref = 1 m
    n = math.ceil(periods * 2.0 * math.pi / omega / dt - 1e-9)
    t = np.arange(n + 1) * dt
    mean = 0.5 * math.radians(delta_max_deg + delta_min_deg)
    amp = 0.5 * math.radians(delta_max_deg - delta_min_deg)
    return mean + amp * np.sin(omega * t)


def forced_cfd_stage(
    ctx: StageContext, *, cfd: dict[str, Any], delta: list[float], checkpoint_every: int = 100
) -> None:
    """Forced-motion CFD (`cosim.study.reproduce_cfd.forced_run`) -> group ``history``."""
    from rich.progress import Progress

    ctx.output.attrs["solver_fingerprint"] = solver_fingerprint()  # the code at the start
    with Progress(transient=True) as bar:
        task = bar.add_task(f"{ctx.name}", total=len(delta) - 1)
        run = forced_run(
            cfd,
            np.asarray(delta),
            ctx.checkpoint,
            checkpoint_every=checkpoint_every,
            on_step=lambda k, n: bar.update(task, completed=k),
        )
    write_history(ctx.output.create_group("history"), run)


def free_cfd_stage(
    ctx: StageContext,
    *,
    cfd: dict[str, Any],
    inertia: float,
    stiffness: float,
    delta_start_deg: float,
    t_end: float,
    checkpoint_every: int = 100,
) -> None:
    """Monolithic free-aileron CFD (`cosim.study.reproduce_cfd.free_run`) -> group ``history``."""
    ctx.output.attrs["solver_fingerprint"] = solver_fingerprint()  # the code at the start
    run = free_run(
        cfd,
        inertia=inertia,
        stiffness=stiffness,
        delta_start=math.radians(delta_start_deg),
        t_end=t_end,
        checkpoint=ctx.checkpoint,
        checkpoint_every=checkpoint_every,
    )
    write_history(ctx.output.create_group("history"), run)


def read_history(path: Path) -> dict[str, np.ndarray]:
    """The ``history`` group of a CFD stage output as arrays."""
    import h5py

    with h5py.File(path, "r") as f:
        return {name: ds[()] for name, ds in f["history"].items()}


def orders_stage(ctx: StageContext, *, max_order: int, rel_tol: float = 0.01) -> None:
    """Lipschitz delay orders (m, n) of the training data (`rom.lipschitz_orders`)."""
    import time

    from rom import lipschitz_orders

    hist = read_history(ctx.inputs["cfd_training"])
    start = time.perf_counter()
    m, n = lipschitz_orders(hist["delta"], hist["CMH"], max_order, rel_tol=rel_tol)
    ctx.output.attrs["input_delays"] = m
    ctx.output.attrs["output_delays"] = n
    ctx.output.attrs["search_wall_s"] = time.perf_counter() - start


def _member_executor():
    """A context giving the Dask executor to train members on when this stage runs inside a
    Dask worker (the stage task secedes while its members run), else None (in-process)."""
    from contextlib import contextmanager

    @contextmanager
    def executor():
        try:
            from distributed import get_worker, worker_client

            get_worker()
        except (ImportError, ValueError):
            yield None
            return
        with worker_client() as client:
            yield client.get_executor()

    return executor()


def rom_stage(ctx: StageContext, *, delays: int | None, hyperparameters: dict[str, Any]) -> None:
    """Train the NFM-MLP ensemble on the training data, members as tasks
    (`cosim.study.campaign.train_ensemble`), each finished member kept in the stage's checkpoint;
    the model is the artifact ``rom.h5``."""
    import time

    import h5py

    from cosim.study.campaign import train_ensemble

    hist = read_history(ctx.inputs["cfd_training"])
    if delays is None:
        with h5py.File(ctx.inputs["orders"], "r") as f:
            m, n = int(f.attrs["input_delays"]), int(f.attrs["output_delays"])
    else:
        m = n = int(delays)
    dt = float(hist["t"][1] - hist["t"][0])
    start = time.perf_counter()
    with _member_executor() as executor:
        model = train_ensemble(
            hist["delta"], hist["CMH"], sample_time=dt, executor=executor,
            checkpoint=ctx.checkpoint, input_delays=m, output_delays=n, **hyperparameters,
        )  # fmt: skip
    wall = time.perf_counter() - start
    path = ctx.artifact("rom.h5")
    model.save(path)
    ctx.output.attrs["model_file"] = path.name
    ctx.output.attrs["train_wall_s"] = wall
    ctx.output.attrs["input_delays"] = m
    ctx.output.attrs["output_delays"] = n
    ctx.output.attrs["n_local_models"] = np.asarray(model.n_local_models_)


def model_path(rom_output: Path) -> Path:
    """The trained model file of a ``rom`` stage output."""
    import h5py

    with h5py.File(rom_output, "r") as f:
        return rom_output.with_name(str(f.attrs["model_file"]))


def _simulate(model: Any, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    import time

    start = time.perf_counter()
    mean, std = model.simulate(delta, return_std=True)
    return mean, std, time.perf_counter() - start


def rom_training_fit_stage(ctx: StageContext) -> None:
    """The ROM's free run on the training signal and its fit factor (Figure 7)."""
    from rom import NfmMlpRom, fit_factor

    hist = read_history(ctx.inputs["cfd_training"])
    model = NfmMlpRom.load(model_path(ctx.inputs["rom"]))
    mean, std, wall = _simulate(model, hist["delta"])
    ctx.output.create_dataset("CMH_rom", data=mean)
    ctx.output.create_dataset("CMH_rom_std", data=std)
    ctx.output.attrs["fit_factor_CMH"] = fit_factor(hist["CMH"], mean)
    ctx.output.attrs["simulate_wall_s"] = wall


def rom_harmonic_stage(ctx: StageContext, *, transient_periods: float = 1.0) -> None:
    """The ROM on each harmonic CFD signal; fit factors (Table 2) over the whole run and after
    the first ``transient_periods`` periods (the paper evaluates without transients)."""
    from rom import NfmMlpRom, fit_factor

    model = NfmMlpRom.load(model_path(ctx.inputs["rom"]))
    for name, path in sorted(ctx.inputs.items()):
        if not name.startswith("cfd_harmonic_"):
            continue
        hist = read_history(path)
        mean, std, wall = _simulate(model, hist["delta"])
        k_red = float(name.removeprefix("cfd_harmonic_k"))
        period = 2.0 * math.pi / (k_red * 270.0)
        w = hist["t"] >= transient_periods * period
        if np.count_nonzero(w) < 2:  # a run too short to drop its transient: use all of it
            w[:] = True
        g = ctx.output.create_group(name.removeprefix("cfd_"))
        g.attrs["k_red"] = k_red
        g.create_dataset("CMH_rom", data=mean)
        g.create_dataset("CMH_rom_std", data=std)
        g.attrs["fit_factor_CMH"] = fit_factor(hist["CMH"][w], mean[w])
        g.attrs["fit_factor_CMH_all"] = fit_factor(hist["CMH"], mean)
        g.attrs["simulate_wall_s"] = wall
        g.attrs["steps"] = hist["t"].size - 1


def _write_cosim(group: Any, result: Any, delta: str, cmh: str) -> None:
    group.create_dataset("t", data=result.time)
    group.create_dataset("delta", data=result[delta])
    group.create_dataset("CMH", data=result[cmh])
    for name, values in result.values.items():
        group.create_dataset(f"values/{name}", data=values)
    group.attrs["status"] = result.status
    group.attrs["message"] = result.message
    group.attrs["wall_time_s"] = result.wall_time
    group.attrs["steps"] = len(result.time) - 1


def cfd_fmu_buzz_stage(
    ctx: StageContext,
    *,
    cfd: dict[str, Any],
    inertia: float,
    delta_start_deg: float,
    t_end: float,
) -> None:
    """Buzz with the CFD FMU and the hinge FMU through the master (no checkpoint: the FMU
    run is one stage, rerun whole if interrupted). A run the FMU ends early is kept with its
    status and message (group ``cosim`` attributes)."""
    from cosim.coupling.buzz import run_buzz
    from cosim.export.cache import cached_fmu, default_cache_dir

    fmu_fields = ("airfoil", "grid", "mach", "alpha_deg", "dt", "subiter_max", "limiter")
    unknown = sorted(set(cfd) - set(fmu_fields))
    if unknown:
        raise ConfigError(f"the CFD FMU has no parameters {unknown}: it takes {fmu_fields}")
    parameters = {name: cfd[name] for name in fmu_fields if name in cfd}
    if "alpha_deg" in parameters:  # a CfdConfig field; the CFD FMU takes alpha in rad
        parameters["alpha"] = math.radians(parameters.pop("alpha_deg"))
    fmu = cached_fmu("cfd", default_cache_dir(), parameters=parameters)
    result = run_buzz(
        fmu,
        mach=cfd["mach"],
        delta_start_deg=delta_start_deg,
        t_end=t_end,
        inertia=inertia,
        aero_parameters=parameters,
    )
    # a run the FMU stopped (e.g. |delta| beyond the mesh's range) keeps its steps and says so
    _write_cosim(ctx.output.create_group("cosim"), result, "hinge.delta", "aero.C_MH")


def rom_buzz_stage(
    ctx: StageContext,
    *,
    cases: list[dict[str, float]],
    inertia: float,
    t_end: float,
) -> None:
    """Buzz with the ROM FMU and the hinge FMU through the master at each case (mach,
    delta_start_deg); fit factors Q(delta), Q(C_MH) against the monolithic CFD (Table 3).

    The fit factors cover the steps where both runs are valid: the CFD run's (it may stop
    where |delta| leaves the mesh's range) and the ROM's within the largest |delta| of its
    training data (``valid_steps``: the ROM does not extrapolate)."""
    from cosim.coupling.buzz import run_buzz
    from cosim.export.cache import cached_fmu, default_cache_dir
    from rom import fit_factor

    rom_fmu = cached_fmu(
        "rom", default_cache_dir(), resources={"rom_model.h5": model_path(ctx.inputs["rom"])}
    )
    delta_max = float(np.max(np.abs(read_history(ctx.inputs["cfd_training"])["delta"])))
    ctx.output.attrs["training_delta_max"] = delta_max
    for case in cases:
        mach = float(case["mach"])
        result = run_buzz(
            rom_fmu, mach=mach, delta_start_deg=case["delta_start_deg"], t_end=t_end,
            inertia=inertia,
        )  # fmt: skip
        g = ctx.output.create_group(f"M{mach:.2f}")
        _write_cosim(g, result, "hinge.delta", "aero.C_MH")
        cfd = read_history(ctx.inputs[f"cfd_buzz_M{mach:.2f}"])
        outside = np.flatnonzero(np.abs(result["hinge.delta"]) > delta_max)
        g.attrs["valid_steps"] = int(outside[0]) - 1 if outside.size else len(result.time) - 1
        n_cfd = int(np.count_nonzero(np.isfinite(cfd["delta"])))
        n = min(n_cfd, int(g.attrs["valid_steps"]) + 1)
        g.attrs["compared_steps"] = n - 1
        g.attrs["fit_factor_delta"] = fit_factor(cfd["delta"][:n], result["hinge.delta"][:n])
        g.attrs["fit_factor_CMH"] = fit_factor(cfd["CMH"][:n], result["aero.C_MH"][:n])
