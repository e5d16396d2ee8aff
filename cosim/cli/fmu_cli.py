"""`buzzsim fmu`: build and validate the FMI 2.0 co-simulation FMUs.

    buzzsim fmu build hinge -o hinge.fmu --inertia 0.554 --delta-start 4 --mach 0.82
    buzzsim fmu build hinge -o hinge_native.fmu --delta-start 4 --native
    buzzsim fmu build signal -o signal.fmu --kind harmonic --amplitude 2 --frequency 20
    buzzsim fmu build rom --model rom.h5 -o rom.fmu
    buzzsim fmu build rom --model rom.h5 --native -o rom_native.fmu
    buzzsim fmu build loop --aero rom --rom rom.h5 --delta-start 4 -o buzz.fmu
    buzzsim fmu build cfd -o cfd.fmu --mach 0.82 --alpha -1 --grid coarse
    buzzsim fmu build cfd -o cfd_rans.fmu --model rans-sa
    buzzsim fmu validate rom.fmu

Every option is one parameter start value of the FMU (angles in degrees here, radians in the
FMU); `cosim.export.fmu_build.build_fmu(kind, output, parameters=..., resources=...)` does the work.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

import typer

from cosim.cli.fmu_table import print_variables

app = typer.Typer(help="Build and validate the FMI 2.0 co-simulation FMUs.", no_args_is_help=True)
build_app = typer.Typer(
    help="Build one FMU (pythonfmu), patch units, validate.", no_args_is_help=True
)
app.add_typer(build_app, name="build")

OUTPUT = typer.Option(..., "-o", "--output", help="The .fmu file to write.")


def _build(
    kind: str, output: Path, parameters: dict[str, Any], resources: dict[str, Path] | None = None
) -> None:
    from rich.console import Console

    from cosim.export.fmu_build import FmuBuildError, build_fmu
    from solver.errors import ConfigError

    console = Console()
    try:
        path = build_fmu(kind, output, parameters=parameters, resources=resources)
    except (FmuBuildError, ConfigError) as exc:
        console.print(f"[red]error:[/red] {exc}")
        raise typer.Exit(code=1) from exc
    print_variables(console, path)
    console.print(f"[green]built and validated[/green] {kind} FMU: {path.resolve()}")


@build_app.command("hinge")
def build_hinge(
    output: Path = OUTPUT,
    inertia: float = typer.Option(0.554, help="I_H, kg m^2 per m of span (paper: 0.554)."),
    stiffness: float = typer.Option(0.0, help="k, N m/rad per m of span (buzz: 0)."),
    delta_start: float = typer.Option(0.0, help="Initial deflection, deg (> 0 TE up)."),
    mach: float = typer.Option(0.82, help="Mach number: q_inf = FreeStream(mach).q_inf."),
    native: bool = typer.Option(False, "--native", help="Plain C FMU, no Python at run time."),
    compiler: str | None = typer.Option(
        None, help="C compiler for --native ($CC, else gcc, else cc)."
    ),
) -> None:
    """Hinge dynamics I_H delta'' + k delta = C_MH q_inf c_ref^2 (eq. 4), exact per step."""
    from solver.freestream import FreeStream

    fs = FreeStream(mach=mach)
    parameters = {
        "I_H": inertia,
        "k": stiffness,
        "delta_start": math.radians(delta_start),
        "q_inf": fs.q_inf,
        "c_ref": fs.c_ref,
    }
    if native:  # cosim/cli/native_cli.py
        from cosim.cli.native_cli import build_native_hinge

        build_native_hinge(parameters, output, compiler)
        return
    _build("hinge", output, parameters)


@build_app.command("signal")
def build_signal(
    output: Path = OUTPUT,
    kind: str = typer.Option("harmonic", help="harmonic, step, aprbs or table."),
    offset: float = typer.Option(0.0, help="Mean deflection, deg (harmonic, step)."),
    amplitude: float = typer.Option(1.0, help="Amplitude (harmonic) or jump (step), deg."),
    frequency: float = typer.Option(20.0, help="Frequency, Hz (harmonic)."),
    t_step: float = typer.Option(0.0, help="Time of the jump, s (step)."),
    delta_min: float = typer.Option(-12.0, help="Lowest level, deg (aprbs)."),
    delta_max: float = typer.Option(9.0, help="Highest level, deg (aprbs)."),
    hold_min: float = typer.Option(0.005, help="Shortest hold, s (aprbs)."),
    hold_max: float = typer.Option(0.05, help="Longest hold, s (aprbs)."),
    seed: int = typer.Option(0, help="Random seed (aprbs)."),
    duration: float = typer.Option(1.0, help="Length of the drawn sequence, s (aprbs)."),
    table: Annotated[Path | None, typer.Option(help="CSV 'time,delta' (s, rad), table")] = None,
) -> None:
    """Forced-motion signal delta(t) (harmonic, step, APRBS or table)."""
    rad = math.radians
    parameters = {
        "kind": kind,
        "offset": rad(offset),
        "amplitude": rad(amplitude),
        "frequency": frequency,
        "t_step": t_step,
        "delta_min": rad(delta_min),
        "delta_max": rad(delta_max),
        "hold_min": hold_min,
        "hold_max": hold_max,
        "seed": seed,
        "duration": duration,
    }
    if kind == "table" and table is None:
        raise typer.BadParameter("--kind table needs --table FILE.csv", param_hint="--table")
    _build("signal", output, parameters, {"table.csv": table} if table else None)


@build_app.command("linear-aero")
def build_linear_aero(
    output: Path = OUTPUT,
    a: float = typer.Option(0.05, help="-dC_MH/ddelta, 1/rad."),
    b: float = typer.Option(1e-4, help="-dC_MH/ddelta_dot, s/rad."),
) -> None:
    """Linear test aerodynamics C_MH = -a delta - b delta_dot."""
    _build("linear-aero", output, {"a": a, "b": b})


@build_app.command("rom")
def build_rom(
    model: Annotated[
        Path | None,
        typer.Option("--model", help="Trained ROM, HDF5 file (default: the shipped ROM)."),
    ] = None,
    output: Path = OUTPUT,
    native: bool = typer.Option(False, "--native", help="Plain C FMU, no Python at run time."),
    compiler: str | None = typer.Option(
        None, help="C compiler for --native ($CC, else gcc, else cc)."
    ),
) -> None:
    """The trained NFM-MLP ROM (embedded in the FMU): delta -> C_MH, C_MH_std."""
    if model is None:
        from rom.data import default_model_path

        model = default_model_path()
    if native:  # cosim/cli/native_cli.py
        from cosim.cli.native_cli import build_native_rom

        build_native_rom(model, output, compiler)
        return
    _build("rom", output, {}, {"rom_model.h5": model})


@build_app.command("cfd")
def build_cfd(
    output: Path = OUTPUT,
    model: str = typer.Option(
        "euler", help="Flow model: euler or rans-sa (URANS-SA, the paper's fidelity)."
    ),
    airfoil: str = typer.Option("naca651213", help="Airfoil name."),
    mach: float = typer.Option(0.82, help="Free-stream Mach number."),
    alpha: float = typer.Option(-1.0, help="Angle of attack, deg."),
    grid: str = typer.Option("coarse", help="Grid level."),
    dt: float = typer.Option(5e-4, help="Physical time step, s (the FMU's sample time)."),
    limiter: str = typer.Option("van_albada", help="MUSCL limiter."),
    subiter_max: int = typer.Option(30, help="Dual-time sub-iterations per step (max)."),
) -> None:
    """The CFD solver: delta -> C_MH, CL, CD, CM."""
    _build(
        "cfd",
        output,
        {
            "model": model,
            "airfoil": airfoil,
            "mach": mach,
            "alpha": math.radians(alpha),
            "grid": grid,
            "dt": dt,
            "limiter": limiter,
            "subiter_max": subiter_max,
        },
    )


@app.command("validate")
def validate_command(fmu: Annotated[Path, typer.Argument(help="The .fmu file.")]) -> None:
    """Run fmpy's validation and list the FMU's variables."""
    from rich.console import Console

    from cosim.export.fmi import validate

    console = Console()
    problems = validate(fmu)
    if problems:
        for p in problems:
            console.print(f"[red]problem:[/red] {p}")
        raise typer.Exit(code=1)
    print_variables(console, fmu)
    console.print(f"[green]valid[/green]: {fmu}")


# the buzz loop as one container FMU of native FMUs (cosim/cli/native_cli.py)
from cosim.cli.native_cli import build_loop  # noqa: E402

build_app.command("loop")(build_loop)
