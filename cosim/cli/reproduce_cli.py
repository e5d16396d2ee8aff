"""`buzzsim reproduce`: the paper's workflow as a resumable pipeline.

    buzzsim reproduce paper -o runs/paper                  # all stages, local Dask cluster
    buzzsim reproduce paper -o runs/paper --stage cfd_training --workers 0   # one, in-process
    buzzsim reproduce paper -o runs/paper --scheduler tcp://host:8786        # existing cluster

A rerun skips finished stages (their HDF5 files under OUTPUT/stages/); an interrupted CFD stage
resumes from its last checkpoint. Options map onto `cosim.study.paper_study.PaperStudy` (sizes)
and `cosim.study.reproduce_paper.reproduce_paper` (execution).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(
    help="Reproduce the paper's study (Zahn & Breitsamter 2020) as a resumable pipeline.",
    no_args_is_help=True,
    add_completion=False,
)


def _floats(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(p) for p in text.split(",") if p.strip())
    except ValueError:
        raise typer.BadParameter(f"expected comma-separated numbers, got {text!r}") from None


@app.command("paper")
def paper(
    output: Annotated[Path, typer.Option("-o", "--output", help="Pipeline folder.")] = Path(
        "runs/paper"
    ),
    stage: Annotated[
        list[str] | None,
        typer.Option(help="Run only these stages (and what they need); repeatable."),
    ] = None,
    report_dir: Annotated[
        Path | None,
        typer.Option(help="Where paper.md and paper/ go \\[default: OUTPUT/report]."),
    ] = None,
    workers: Annotated[
        int, typer.Option(help="Local Dask workers; 0 runs everything in this process.")
    ] = 2,
    scheduler: Annotated[
        str | None, typer.Option(help="Address of an existing Dask scheduler.")
    ] = None,
    grid: Annotated[str, typer.Option(help="CFD grid level of every run.")] = "coarse",
    train_mach: Annotated[
        float, typer.Option(help="Mach number of the training and harmonic CFD runs.")
    ] = 0.82,
    alpha: Annotated[float, typer.Option(help="Angle of attack of every run, deg.")] = -1.0,
    inertia: Annotated[float, typer.Option(help="I_H of the buzz runs, kg m^2 per m.")] = 0.554,
    train_steps: Annotated[int, typer.Option(help="Steps of the APRBS training run.")] = 6000,
    n_monte_carlo: Annotated[int, typer.Option(help="ROM ensemble members (paper: 10).")] = 10,
    harmonic_k: Annotated[
        str, typer.Option(help="Reduced frequencies of the harmonic runs.")
    ] = "0.5,0.6,0.7,0.8",
    harmonic_periods: Annotated[float, typer.Option(help="Periods per harmonic run.")] = 4.0,
    buzz_machs: Annotated[str, typer.Option(help="Mach numbers of the buzz runs.")] = (
        "0.80,0.82,0.83"
    ),
    buzz_t_end: Annotated[float, typer.Option(help="End time of the buzz runs, s.")] = 0.5,
    cfd_fmu_machs: Annotated[
        str, typer.Option(help="Buzz cases also run with the CFD FMU in the master.")
    ] = "0.82",
    compare_delays: Annotated[
        str, typer.Option(help="Also ROMs with these fixed delays m = n (e.g. '150').")
    ] = "",
) -> None:
    """Forced CFD, delay orders, ROM ensemble, harmonic and buzz validation, report."""
    from rich.console import Console

    from cosim.study.paper_study import PaperStudy
    from cosim.study.reproduce_paper import reproduce_paper
    from solver.errors import ConfigError

    console = Console()
    study = PaperStudy(
        grid=grid,
        train_mach=train_mach,
        alpha_deg=alpha,
        inertia=inertia,
        train_steps=train_steps,
        n_monte_carlo=n_monte_carlo,
        harmonic_k=_floats(harmonic_k),
        harmonic_periods=harmonic_periods,
        buzz_machs=_floats(buzz_machs),
        buzz_t_end=buzz_t_end,
        cfd_fmu_machs=_floats(cfd_fmu_machs),
    )
    try:
        reports = reproduce_paper(
            study,
            output,
            stages=stage or None,
            report_dir=report_dir,
            workers=workers,
            scheduler=scheduler,
            compare_delays=tuple(int(d) for d in _floats(compare_delays)),
            on_event=lambda r: console.print(
                f"{r.status:>7} {r.name} ({r.wall_time:.1f} s) {r.path} {r.message}"
            ),
        )
    except ConfigError as exc:
        console.print(f"[red]error:[/red] {exc}")
        raise typer.Exit(code=1) from exc
    failed = [r for r in reports if r.status == "failed"]
    if failed:
        raise typer.Exit(code=1)
