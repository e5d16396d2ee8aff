"""CLI commands of the native FMUs, the loop FMU and the SSP export, registered by
`cosim/cli/fmu_cli.py` (``buzzsim fmu build rom --native``, ``buzzsim fmu build hinge
--native``, ``buzzsim fmu build loop``) and
`cosim/cli/cosim_cli.py` (``buzzsim cosim export``). Each maps its options 1:1 onto the keyword
arguments of `cosim.export.native_rom.build_native_rom_fmu`, `cosim.export.loop_fmu.build_loop_fmu`
and `cosim.coupling.ssp_export.export_ssp`.

    buzzsim fmu build rom --model rom.h5 --native -o rom_native.fmu
    buzzsim fmu build hinge --delta-start 4 --native -o hinge_native.fmu
    buzzsim fmu build loop --aero rom --rom rom.h5 --delta-start 4 -o buzz.fmu
    buzzsim cosim export examples/buzz_rom.toml -o buzz.ssp
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer

from cosim.cli.fmu_table import print_variables

COMPILER = typer.Option(None, help="C compiler (name or path) ($CC, else gcc, else cc).")
FMU_OUTPUT = typer.Option(..., "-o", "--output", help="The .fmu file to write.")
SSP_OUTPUT = typer.Option(..., "-o", "--output", help="The .ssp file to write.")


def _run(what: str, build: Callable[[], Path], show: bool = True) -> Path:
    """Run a build, print its variables and where it is; exit 1 with the message on error."""
    from rich.console import Console

    from cosim.export.native_build import NativeBuildError
    from rom.errors import RomFileError
    from solver.errors import ConfigError

    console = Console()
    try:
        path = build()
    except (NativeBuildError, ConfigError, RomFileError) as exc:
        console.print(f"[red]error:[/red] {exc}")
        raise typer.Exit(code=1) from exc
    if show:
        print_variables(console, path)
    console.print(f"[green]built and validated[/green] {what}: {path.resolve()}")
    return path


def build_native_rom(model: Path, output: Path, compiler: str | None) -> None:
    """`buzzsim fmu build rom --native`: the ROM as a plain C FMU (no Python at run time)."""
    from cosim.export.native_rom import build_native_rom_fmu

    _run("native ROM FMU", lambda: build_native_rom_fmu(model, output, compiler=compiler))


def build_native_hinge(parameters: dict[str, float], output: Path, compiler: str | None) -> None:
    """`buzzsim fmu build hinge --native`: the hinge dynamics as a plain C FMU."""
    from cosim.export.native_hinge import build_native_hinge_fmu

    _run(
        "native hinge FMU",
        lambda: build_native_hinge_fmu(output, parameters=parameters, compiler=compiler),
    )


def build_loop(
    output: Path = FMU_OUTPUT,
    aero: str = typer.Option("rom", help="Aerodynamics inside the loop FMU: rom."),
    rom: Annotated[
        Path | None, typer.Option(help="Trained ROM, HDF5 file (default: the shipped ROM).")
    ] = None,
    mach: float = typer.Option(0.82, help="Mach number: q_inf = FreeStream(mach).q_inf."),
    delta_start: float = typer.Option(4.0, help="Initial deflection, deg (> 0 TE up)."),
    inertia: float = typer.Option(0.554, help="I_H, kg m^2 per m of span."),
    stiffness: float = typer.Option(0.0, help="k, N m/rad per m of span."),
    compiler: str | None = COMPILER,
) -> None:
    """The buzz loop (hinge + ROM, native FMUs) as one container FMU: `fmpy simulate` runs it.

    Fixed internal step (the ROM sample time), Jacobi coupling inside, no rollback."""
    from cosim.export.loop_fmu import build_loop_fmu

    _run(
        "buzz loop FMU",
        lambda: build_loop_fmu(
            output,
            aero=aero,
            rom=rom,
            mach=mach,
            delta_start=delta_start,
            inertia=inertia,
            stiffness=stiffness,
            compiler=compiler,
        ),
    )


def export_command(
    config: Annotated[Path, typer.Argument(help="TOML configuration (cosim/coupling/config.py).")],
    output: Path = SSP_OUTPUT,
    native: bool = typer.Option(True, help="ROM and hinge as native C FMUs (else pythonfmu)."),
    compiler: str | None = COMPILER,
) -> None:
    """Export a TOML co-simulation as an SSP 1.0 package (SSD, FMUs, parameter values).

    Run it with fmpy: fmpy.ssp.simulation.simulate_ssp(ssp, stop_time=..., step_size=...)."""
    from cosim.coupling.ssp_export import export_ssp

    _run(
        "SSP package",
        lambda: export_ssp(config, output, native=native, compiler=compiler),
        show=False,
    )
