"""`buzzsim signal`: training signals designed for a case, and the spring they are designed from.

    buzzsim signal spring --mach 0.81 --inertia 0.8            # two steady CFD runs, ~1 min
    buzzsim signal chirp --center 1.3 --steps 6000 -o chirp.csv  # the stability recipe
    buzzsim signal holds --center 1.3 -o holds.csv               # and its steady holds
    buzzsim signal aprbs --buzz-k 0.45 --steps 6000 -o aprbs.csv
    buzzsim cfd forced --signal aprbs.csv --t-end 3.0 --mach 0.81 -o train.h5

`aprbs` writes ``t,delta_deg`` (s, deg) at t_k = k dt: `rom.signals.training_signal`, a
rate-limited APRBS whose hold times follow the expected buzz period (`holds_for_buzz`:
T_B/4 .. 2 T_B after a first hold of T_B). `spring` estimates that period from the steady
hinge-moment spring: two steady runs at delta_c -+ d give dC_MH/d delta, and the quasi-steady
free aileron (eq. 4 with the moment of the spring) oscillates at

    omega^2 = (k - q_inf c^2 dC_MH/d delta) / I_H,   k_red = omega c / U_inf.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, NoReturn

import typer

app = typer.Typer(
    help="Training signals designed for a case (APRBS with buzz-period holds).",
    no_args_is_help=True,
    add_completion=False,
)


#: options every signal command takes
Output = Annotated[Path, typer.Option("-o", "--output", help="CSV to write (t, delta_deg).")]
Steps = Annotated[int, typer.Option(help="Time steps after t = 0.")]
TimeStep = Annotated[float, typer.Option(help="Time step, s.")]
Centre = Annotated[
    float, typer.Option(help="Centre, deg: the free aileron's equilibrium of the case.")
]
StartHold = Annotated[int, typer.Option(help="Steps at the centre first.")]
Overwrite = Annotated[bool, typer.Option(help="Replace an existing output.")]


@contextmanager
def _checked(output: Path, overwrite: bool) -> Iterator[None]:
    """Refuse an existing output unless `overwrite`, then turn the signal builders' input
    errors into one message line and exit code 2 (`_fail`)."""
    from rom.errors import RomInputError
    from solver.errors import ConfigError
    from solver.files import check_outputs

    try:
        check_outputs([output], overwrite=overwrite)
        yield
    except (RomInputError, ConfigError) as err:
        _fail(err)


def _write_signal(output: Path, delta, dt: float):
    """The ``t,delta_deg`` CSV of `buzzsim cfd forced --signal` (through a temporary file);
    returns the times t_k = k dt."""
    import numpy as np

    from solver.files import atomic_path

    t = np.arange(delta.size) * dt
    with atomic_path(output) as tmp:
        np.savetxt(tmp, np.column_stack([t, np.degrees(delta)]), delimiter=",",
                   header="t,delta_deg", comments="", fmt="%.10g")  # fmt: skip
    return t


def _floats(text: str, option: str, example: str) -> tuple[float, ...]:
    """The numbers of a comma-separated option value; a clear error naming it otherwise."""
    try:
        return tuple(float(a) for a in text.split(",") if a.strip())
    except ValueError:
        _fail(ValueError(f"{option} {text!r}: expected numbers like {example!r}"))


def _fail(err: Exception) -> NoReturn:
    typer.echo(f"Error: {err}", err=True)
    raise typer.Exit(code=2) from None


@app.command()
def aprbs(
    output: Output,
    steps: Steps = 6000,
    dt: TimeStep = 5e-4,
    buzz_k: Annotated[
        float, typer.Option(help="Expected buzz reduced frequency k = 2 pi f c/U (sets holds).")
    ] = 0.76,
    delta_max: Annotated[float, typer.Option(help="Half range of the levels, deg.")] = 12.0,
    center: Annotated[float, typer.Option(help="Centre of the levels, deg.")] = 0.0,
    max_rate: Annotated[float, typer.Option(help="Ramp limit, deg per step.")] = 2.0,
    u_inf: Annotated[float, typer.Option(help="Free-stream speed, m/s.")] = 270.0,
    seed: Annotated[int, typer.Option(help="Seed of levels and holds.")] = 2020,
    overwrite: Overwrite = False,
) -> None:
    """A rate-limited APRBS with holds of T_B/4 .. 2 T_B of the expected buzz period.

    The defaults are the paper's case (k 0.76: holds 15..122 steps, +-12 deg); give your
    case's k (`buzzsim signal spring`) so the holds follow its period."""
    from rom.signals import holds_for_buzz, training_signal

    with _checked(output, overwrite):
        min_hold, max_hold, start_hold = holds_for_buzz(buzz_k, dt, u_inf)
        delta = training_signal(
            steps, delta_max_deg=delta_max, min_hold=min_hold, max_hold=max_hold,
            max_rate_deg=max_rate, start_hold=start_hold, seed=seed, center_deg=center,
        )  # fmt: skip
    t = _write_signal(output, delta, dt)
    typer.echo(
        f"wrote {output}: {delta.size} samples, t_end = {t[-1]:g} s; levels {center - delta_max:g}"
        f"..{center + delta_max:g} deg, holds {min_hold}..{max_hold} steps after {start_hold} "
        f"(buzz period {2 * math.pi / (buzz_k * u_inf * dt):.0f} steps at k = {buzz_k:g})"
    )


#: how each --sweep of `chirp` moves k in time
SWEEP_LAWS = {"k": "k linear in time", "period": "1/k linear in time", "log": "k exponential"}


@app.command()
def chirp(
    output: Output,
    steps: Steps = 4000,
    dt: TimeStep = 5e-4,
    amplitudes: Annotated[
        str, typer.Option(help="Amplitudes of the successive sweeps, deg, comma separated.")
    ] = "0.5,1,3,6",
    k_min: Annotated[float, typer.Option(help="Reduced frequency a sweep starts at.")] = 0.2,
    k_max: Annotated[float, typer.Option(help="Reduced frequency a sweep ends at.")] = 1.0,
    center: Centre = 0.0,
    start_hold: StartHold = 60,
    u_inf: Annotated[float, typer.Option(help="Free-stream speed, m/s.")] = 270.0,
    sweep: Annotated[
        str,
        typer.Option(help="'k': k linear in time; 'period': 1/k linear, as many cycles per "
                     "octave at the slow end as at the fast one; 'log': k exponential in "
                     "time, as many cycles per unit of k everywhere."),
    ] = "k",
    overwrite: Overwrite = False,
) -> None:
    """Chirps in k of growing amplitude about the equilibrium (`rom.signals.
    chirp_signal`): the training signal that gives the ROM the CFD's work per cycle."""
    from rom.signals import chirp_signal

    amps = _floats(amplitudes, "--amplitudes", "0.5,1,3,6")
    with _checked(output, overwrite):
        delta = chirp_signal(
            steps, amplitudes_deg=amps, k_range=(k_min, k_max), center_deg=center,
            start_hold=start_hold, dt=dt, u_inf=u_inf, sweep=sweep,
        )  # fmt: skip
    t = _write_signal(output, delta, dt)
    typer.echo(
        f"wrote {output}: {delta.size} samples, t_end = {t[-1]:g} s; {len(amps)} sweeps of k "
        f"{k_min:g}..{k_max:g} ({SWEEP_LAWS[sweep]}) at {', '.join(f'{a:g}' for a in amps)} "
        f"deg about {center:g} deg"
    )


@app.command()
def holds(
    output: Output,
    steps: Steps = 2460,
    dt: TimeStep = 5e-4,
    offsets: Annotated[
        str, typer.Option(help="Offsets from the centre, deg, held in this order, comma separated.")
    ] = "2.5,-2.5,4,-4,3.25,-3.25",
    center: Centre = 0.0,
    start_hold: StartHold = 60,
    max_rate: Annotated[float, typer.Option(help="Largest change per step, deg.")] = 1.0,
    overwrite: Overwrite = False,
) -> None:
    """Steady holds at offsets from the equilibrium (`rom.signals.holds_signal`): trained
    beside the chirps, they give the ROM the slow static hinge moment a release from a large
    deflection starts from (docs/validation/rom_stability.md, section 10)."""
    from rom.signals import holds_signal

    levels = _floats(offsets, "--offsets", "2.5,-2.5,4,-4")
    with _checked(output, overwrite):
        delta = holds_signal(steps, offsets_deg=levels, center_deg=center,
                             start_hold=start_hold, max_rate_deg=max_rate)  # fmt: skip
    t = _write_signal(output, delta, dt)
    per = (steps + 1 - start_hold) // len(levels)
    typer.echo(
        f"wrote {output}: {delta.size} samples, t_end = {t[-1]:g} s; holds of {per} steps at "
        f"{', '.join(f'{a:+g}' for a in levels)} deg about {center:g} deg"
    )


@app.command()
def spring(
    mach: Annotated[float, typer.Option(help="Free-stream Mach number.")] = 0.82,
    alpha: Annotated[float, typer.Option(help="Angle of attack, deg.")] = -1.0,
    inertia: Annotated[float, typer.Option(help="I_H, kg m^2 per m of span.")] = 0.554,
    stiffness: Annotated[float, typer.Option(help="Hinge spring k, N m/rad per m.")] = 0.0,
    center: Annotated[float, typer.Option(help="Deflection the spring is taken at, deg.")] = 0.0,
    step: Annotated[float, typer.Option(help="Half difference d of the two runs, deg.")] = 1.0,
    grid: Annotated[str, typer.Option(help="Grid level.")] = "coarse",
    model: Annotated[str, typer.Option(help="euler or rans-sa.")] = "euler",
    steady_iter: Annotated[int, typer.Option(help="Iterations per steady run.")] = 3000,
) -> None:
    """Quasi-steady buzz frequency from the steady spring dC_MH/d delta (two steady runs)."""
    from solver.errors import ConfigError
    from solver.stepper import CfdConfig, CfdStepper

    cmh = []
    try:
        for delta in (center - step, center + step):
            cfg = CfdConfig(
                mach=mach, alpha_deg=alpha, grid=grid, model=model,
                delta_start=math.radians(delta), steady_max_iter=steady_iter,
            )  # fmt: skip
            st = CfdStepper(cfg)
            drop = st.steady_result.history[0] / st.steady_result.history[-1]
            cmh.append(st.loads.CMH)
            typer.echo(
                f"steady at delta = {delta:+g} deg: C_MH = {st.loads.CMH:+.6f} "
                f"(residual down {math.log10(drop):.1f} orders)"
            )
    except ConfigError as err:
        _fail(err)
    fs = cfg.freestream()
    slope = (cmh[1] - cmh[0]) / math.radians(2 * step)
    # the free aileron's equilibrium (k = 0): C_MH = 0 on the secant through the two runs
    equilibrium = center - step - math.degrees(cmh[0] / slope) if slope else math.nan
    omega2 = (stiffness - fs.q_inf * fs.c_ref**2 * slope) / inertia
    typer.echo(f"spring dC_MH/d delta = {slope:+.4f} per rad at {center:g} deg")
    if stiffness == 0 and math.isfinite(equilibrium):
        typer.echo(f"equilibrium (C_MH = 0 on the secant): delta = {equilibrium:+.2f} deg")
    if not omega2 > 0:
        typer.echo("no quasi-steady oscillation: the spring is not restoring (omega^2 <= 0)")
        raise typer.Exit(code=1)
    omega = math.sqrt(omega2)
    k_red = omega * fs.c_ref / fs.u_inf
    typer.echo(
        f"quasi-steady buzz: f = {omega / (2 * math.pi):.2f} Hz, k = {k_red:.3f} "
        f"(I_H {inertia:g}, q_inf {fs.q_inf:.0f} Pa)\n"
        f"next: buzzsim signal chirp --center {equilibrium if stiffness == 0 else center:.2f} "
        "-o chirp.csv   (or signal aprbs --buzz-k "
        f"{k_red:.3f})"
    )
