"""`buzzsim cfd`: steady, forced and free aileron runs of the Euler solver.

Each command maps its options 1:1 onto `solver.runs.run_steady`, `run_forced`, `run_free` and
`solver.stepper.CfdConfig`; the CLI speaks degrees, the results file SI (rad, s). The last line
printed is the final coefficients. Bad input prints one clear error line and exits with code 2;
a divergence exits with code 3 after saving the last good state.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import typer

app = typer.Typer(
    help="CFD solver runs: steady, forced and free aileron motion (Euler or RANS-SA, moving mesh).",
    no_args_is_help=True,
    add_completion=False,
)

AIRFOIL = typer.Option(
    "naca651213", "--airfoil", "--cfd-airfoil", help="naca651213, rae2822 or a NACA 4-digit name."
)
MACH = typer.Option(0.82, "--mach", help="Free-stream Mach number.")
ALPHA = typer.Option(-1.0, "--alpha", help="Angle of attack, deg.")
GRID = typer.Option("coarse", "--grid", "--cfd-grid", help="Grid level: coarse, medium or fine.")
OUTPUT = typer.Option(Path("result.h5"), "-o", "--output", help="Results HDF5 file.")
DT = typer.Option(
    5e-4, "--dt", "--cfd-dt", help="Physical time step, s (5e-4 s is Delta tau = 0.135)."
)
PARALLEL = typer.Option(False, "--parallel/--serial", help="Use all cores (numba threads).")
STEADY_ITER = typer.Option(3000, "--steady-iter", help="Iterations of the steady solution.")
SUBITER = typer.Option(
    30, "--subiter", "--cfd-subiter", help="Maximum dual-time sub-iterations per step."
)
SUBITER_DROP = typer.Option(
    3.0, "--subiter-drop", help="Orders of residual drop that end a step's sub-iterations."
)
LIMITER = typer.Option(
    "van_albada", "--limiter", "--cfd-limiter",
    help="MUSCL limiter: van_albada, van_albada_smooth (its sub-iterations converge; "
    "solver.reconstruction), minmod, van_leer, none, first_order.",
)  # fmt: skip
RESUME = typer.Option(None, "--resume", help="Continue from this checkpoint HDF5 file.")
CHECKPOINT_EVERY = typer.Option(100, "--checkpoint-every", help="Checkpoint every N steps.")
MODEL = typer.Option(
    "euler", "--model", "--cfd-model", help="euler or rans-sa (Navier-Stokes + SA, line-implicit)."
)
DEFLECTION_LIMIT = typer.Option(
    15.0, "--deflection-limit", help="Largest |delta| the run may reach, deg (at most 30)."
)
REYNOLDS = typer.Option(20.7e6, "--reynolds", help="Reynolds number on the chord.")
TIME_SCHEME = typer.Option(
    "bdf2", "--time-scheme",
    help="bdf2 (second order, the default) or bdf1 (implicit Euler, the paper's Fluent "
    "setting); flow, mesh and hinge equation alike.",
)  # fmt: skip
SA_VARIANT = typer.Option(
    "sa", "--sa-variant",
    help="With --model rans-sa: sa (the validated default), sa-noft2, sa-r (Dacles-Mariani "
    "rotation correction) or sa-comp (compressibility correction); solver.turbulence.",
)  # fmt: skip
OVERWRITE = typer.Option(
    False, "--overwrite", help="Replace an existing output (never one that is also an input)."
)


def _config(**kwargs: Any):
    """CfdConfig of the options (the pseudo-time scheme follows the model: rans-sa runs are
    line-implicit, `solver.stepper.PSEUDO_TIME_DEFAULTS`)."""
    from solver.stepper import CfdConfig

    return CfdConfig(**kwargs)


@contextmanager
def _errors() -> Iterator[None]:
    """Turn the solver's typed errors into one message line and a non-zero exit code."""
    from solver.errors import ConfigError, DivergenceError

    try:
        yield
    except ConfigError as exc:
        typer.echo(f"Error: {exc}", err=True)
        raise typer.Exit(code=2) from None
    except DivergenceError as exc:
        typer.echo(f"Diverged: {exc}", err=True)
        raise typer.Exit(code=3) from None
    except KeyboardInterrupt:
        typer.echo("Interrupted: the last good state is saved as a checkpoint.", err=True)
        raise typer.Exit(code=130) from None


@contextmanager
def _progress(title: str) -> Iterator[Callable[[int, int, dict[str, float]], None]]:
    """A rich progress bar fed by the runs' progress callback (steady residual, then steps)."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    columns = (  # fits 80 columns: a short bar, the step, the state, the time
        TextColumn("{task.description}"),
        BarColumn(bar_width=10),
        TextColumn("{task.completed}/{task.total}"),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, transient=False) as bar:
        tasks: dict[str, Any] = {}

        def update(done: int, total: int, info: dict[str, float]) -> None:
            if "residual" in info:
                it = int(info.get("steady_iteration", done))
                if "steady" not in tasks:
                    tasks["steady"] = bar.add_task("steady", total=None, info="")
                bar.update(
                    tasks["steady"], completed=it + 1, info=f"residual {info['residual']:.3e}"
                )
                return
            if title not in tasks:
                tasks[title] = bar.add_task(title, total=total, info="")
            bar.update(
                tasks[title],
                completed=done,
                info=(
                    f"{math.degrees(info['delta']):+.2f}deg CMH{info['CMH']:+.4f} "
                    f"sub{info['subiterations']} drop{info['residual_drop']:.1f}"
                ),
            )

        yield update


def _convergence_warnings(st: Any, output: Path) -> None:
    """Say when the steady start or the dual-time sub-iterations stalled or hit their cap."""
    import h5py
    import numpy as np

    cfg = st.config
    with h5py.File(output, "r") as f:
        steady = f["steady/residual"][()] if "steady" in f else None
        sub = f["history/subiterations"][1:]
        drop = f["history/residual_drop"][1:]
    if steady is not None and steady.size > 1:
        orders = math.log10(steady[0] / steady[-1]) if steady[-1] > 0 else math.inf
        if orders < cfg.steady_drop:
            typer.echo(
                f"warning: the steady start stopped at residual {steady[-1]:.3g} after "
                f"{steady.size - 1} iterations, {orders:.1f} of the {cfg.steady_drop:g} orders "
                "asked (--steady-iter for more)",
                err=True,
            )
    if sub.size:
        capped = int(np.count_nonzero(sub >= cfg.subiter_max))
        if capped:
            typer.echo(
                f"warning: {capped} of {sub.size} steps hit the {cfg.subiter_max} sub-iteration "
                f"cap; residual drop per step median {np.median(drop):.2f}, least "
                f"{np.min(drop):.2f} orders of the {cfg.subiter_drop:g} asked (--subiter"
                + (
                    "; with --limiter van_albada the sub-iterations stall near 1 order, "
                    "van_albada_smooth lets them converge)"
                    if cfg.limiter == "van_albada" else ")"
                ),
                err=True,
            )  # fmt: skip


def _buzz_outputs(st: Any, output: Path, csv: Path, png: Path) -> None:
    """`cfd free`: the buzz analysis (as `buzzsim cosim` prints it), CSV and PNG of the run."""
    import numpy as np

    from solver.buzz_analysis import analyze_buzz
    from solver.buzz_plots import plot_buzz
    from solver.files import atomic_path
    from solver.runs import HISTORY_KEYS, read_history

    h = read_history(output)
    analysis = None
    if h["t"].size >= 16:
        analysis = analyze_buzz(h["t"], h["delta"], h["CMH"], u_inf=st.fs.u_inf)
        typer.echo(analysis.summary())
        title = (
            f"CFD {st.config.model} {st.config.grid}, M {st.config.mach:g}, alpha "
            f"{st.config.alpha_deg:g} deg: free aileron"
        )
        plot_buzz(h["t"], h["delta"], h["CMH"], png, analysis=analysis, title=title)
    with atomic_path(csv) as tmp:
        np.savetxt(tmp, np.column_stack([h[k] for k in HISTORY_KEYS]), delimiter=",",
                   header=",".join(HISTORY_KEYS), comments="", fmt="%.17g")  # fmt: skip
    typer.echo(f"wrote {csv}" + (f", {png}" if analysis is not None else ""))


def _final_line(st: Any, output: Path) -> None:
    _convergence_warnings(st, output)
    loads = st.loads
    typer.echo(f"results: {output}")
    typer.echo(
        f"t = {st.t:.6g} s  delta = {math.degrees(st.delta):+.4f} deg  CL = {loads.CL:.6f}  "
        f"CD = {loads.CD:.6f}  CM = {loads.CM:.6f}  CMH = {loads.CMH:.6f}"
    )


@app.command()
def steady(
    airfoil: str = AIRFOIL,
    mach: float = MACH,
    alpha: float = ALPHA,
    grid: str = GRID,
    model: str = MODEL,
    reynolds: float = REYNOLDS,
    delta: float = typer.Option(0.0, "--delta", help="Aileron deflection, deg (TE up > 0)."),
    output: Path = OUTPUT,
    parallel: bool = PARALLEL,
    steady_iter: int = STEADY_ITER,
    drop: float = typer.Option(8.0, "--drop", help="Stop at this many orders of residual drop."),
    limiter: str = LIMITER,
    sa_variant: str = SA_VARIANT,
    overwrite: bool = OVERWRITE,
    multigrid: bool = typer.Option(
        False,
        "--multigrid/--no-multigrid",
        help="FAS multigrid V cycles on 4 grid levels (Euler; experimental, see solver.multigrid).",
    ),
) -> None:
    """Steady solution (LU-SGS to a residual drop); writes CL, CD, CM, CMH and surface Cp."""
    with _errors():
        cfg = _config(
            airfoil=airfoil, mach=mach, alpha_deg=alpha, grid=grid, model=model,
            reynolds=reynolds, delta_start=math.radians(delta), parallel=parallel,
            steady_max_iter=steady_iter, steady_drop=drop, multigrid_levels=4 if multigrid else 0,
            limiter=limiter, sa_variant=sa_variant,
        )  # fmt: skip
        from solver.runs import run_steady

        with _progress("steady") as progress:
            st = run_steady(cfg, output, progress=progress, overwrite=overwrite)
        _final_line(st, output)


def _motion(signal: str, k: float, delta_min: float, delta_max: float, u_inf: float):
    from solver.errors import ConfigError
    from solver.motion import Harmonic, Step, Table

    if signal == "harmonic":
        return Harmonic.from_min_max(math.radians(delta_min), math.radians(delta_max), k, u_inf)
    if signal == "step":
        return Step(delta0=math.radians(delta_min), delta1=math.radians(delta_max), t_step=1e-12)
    if signal.lower().endswith(".csv") or Path(signal).exists():
        return Table.from_csv(signal)
    raise ConfigError(f"--signal {signal!r} is not known: use harmonic, step or a FILE.csv")


@app.command()
def forced(
    signal: str = typer.Option("harmonic", "--signal", help="harmonic, step or FILE.csv."),
    k: float = typer.Option(0.76, "--k", help="Reduced frequency 2 pi f c / U (harmonic)."),
    delta_min: float = typer.Option(-12.0, "--delta-min", help="Lowest deflection, deg."),
    delta_max: float = typer.Option(9.0, "--delta-max", help="Highest deflection, deg."),
    periods: float = typer.Option(None, "--periods", help="Harmonic periods to run."),
    t_end: float = typer.Option(None, "--t-end", help="End time, s (instead of --periods)."),
    airfoil: str = AIRFOIL,
    mach: float = MACH,
    alpha: float = ALPHA,
    grid: str = GRID,
    model: str = MODEL,
    reynolds: float = REYNOLDS,
    dt: float = DT,
    output: Path = OUTPUT,
    parallel: bool = PARALLEL,
    steady_iter: int = STEADY_ITER,
    subiter: int = SUBITER,
    subiter_drop: float = SUBITER_DROP,
    limiter: str = LIMITER,
    sa_variant: str = SA_VARIANT,
    time_scheme: str = TIME_SCHEME,
    resume: Path = RESUME,
    checkpoint_every: int = CHECKPOINT_EVERY,
    deflection_limit: float = DEFLECTION_LIMIT,
    overwrite: bool = OVERWRITE,
) -> None:
    """Prescribed aileron motion from the steady state at delta(0): C_MH(t) and loads."""
    with _errors():
        from solver.errors import ConfigError
        from solver.files import check_outputs
        from solver.motion import Harmonic, Table
        from solver.runs import run_forced

        cfg = _config(
            airfoil=airfoil, mach=mach, alpha_deg=alpha, grid=grid, dt=dt, parallel=parallel,
            model=model, reynolds=reynolds,
            steady_max_iter=steady_iter, subiter_max=subiter, subiter_drop=subiter_drop,
            limiter=limiter, sa_variant=sa_variant, deflection_limit_deg=deflection_limit,
            time_scheme=time_scheme,
        )  # fmt: skip
        motion = _motion(signal, k, delta_min, delta_max, cfg.u_inf)
        if isinstance(motion, Table):
            check_outputs([output], inputs=[signal], overwrite=True)  # the table is an input
        if periods is not None and t_end is not None:
            raise ConfigError("give --periods or --t-end, not both")
        if periods is not None:
            if not isinstance(motion, Harmonic):
                raise ConfigError(f"--periods needs --signal harmonic, got {signal!r}")
            t_end = periods * motion.period
        elif t_end is None:
            t_end = motion.t_end if isinstance(motion, Table) else None
        if t_end is None:
            raise ConfigError("give --periods or --t-end (s)")
        with _progress("forced") as progress:
            st = run_forced(
                cfg, motion, t_end, output, resume=resume, checkpoint_every=checkpoint_every,
                progress=progress, overwrite=overwrite,
            )  # fmt: skip
        _final_line(st, output)


@app.command()
def free(
    inertia: float = typer.Option(0.554, "--inertia", help="I_H, kg m^2 per m of span."),
    stiffness: float = typer.Option(0.0, "--stiffness", help="Hinge spring k, N m/rad per m."),
    delta_start: float = typer.Option(
        4.0, "--delta-start", help="Initial deflection, deg (as `buzzsim cosim`)."
    ),
    t_end: float = typer.Option(0.5, "--t-end", help="End time, s (as `buzzsim cosim`)."),
    airfoil: str = AIRFOIL,
    mach: float = MACH,
    alpha: float = ALPHA,
    grid: str = GRID,
    model: str = MODEL,
    reynolds: float = REYNOLDS,
    dt: float = DT,
    output: Path = OUTPUT,
    parallel: bool = PARALLEL,
    steady_iter: int = STEADY_ITER,
    subiter: int = SUBITER,
    subiter_drop: float = SUBITER_DROP,
    limiter: str = LIMITER,
    sa_variant: str = SA_VARIANT,
    time_scheme: str = TIME_SCHEME,
    resume: Path = RESUME,
    checkpoint_every: int = CHECKPOINT_EVERY,
    deflection_limit: float = DEFLECTION_LIMIT,
    overwrite: bool = OVERWRITE,
) -> None:
    """Free aileron (eq. 4: I_H delta'' + k delta = M_H), strongly coupled, from rest; prints
    the buzz frequency, k and amplitude and writes OUTPUT.csv and OUTPUT.png beside it."""
    with _errors():
        from solver.files import check_outputs
        from solver.runs import run_free

        csv, png = output.with_suffix(".csv"), output.with_suffix(".png")
        check_outputs([csv, png], overwrite=overwrite or resume is not None)

        cfg = _config(
            airfoil=airfoil, mach=mach, alpha_deg=alpha, grid=grid, dt=dt, parallel=parallel,
            model=model, reynolds=reynolds,
            delta_start=math.radians(delta_start), steady_max_iter=steady_iter,
            subiter_max=subiter, subiter_drop=subiter_drop, limiter=limiter,
            sa_variant=sa_variant, time_scheme=time_scheme,
            deflection_limit_deg=deflection_limit,
        )  # fmt: skip
        with _progress("free") as progress:
            st = run_free(
                cfg, inertia=inertia, stiffness=stiffness, t_end=t_end, output=output,
                resume=resume, checkpoint_every=checkpoint_every, progress=progress,
                overwrite=overwrite,
            )  # fmt: skip
        _buzz_outputs(st, output, csv, png)
        _final_line(st, output)
