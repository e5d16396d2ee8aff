"""`buzzsim rom`: train the NFM-MLP ROM on CFD histories and evaluate it against CFD.

Each option is the keyword of the same name of :func:`rom.workflows.train_file` /
:func:`rom.workflows.evaluate_file`. Heavy imports (numba, h5py, matplotlib) happen inside
the commands.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(
    help="Train and evaluate the NFM-MLP reduced-order model.",
    no_args_is_help=True,
    add_completion=False,
)


def _parse_hidden(text: str) -> tuple[int, int] | None:
    if text.strip().lower() == "none":
        return None
    try:
        parts = tuple(int(p) for p in text.split(","))
    except ValueError:
        parts = ()
    if len(parts) != 2:
        raise typer.BadParameter(f"expected two neuron counts like '5,2' or 'none', got {text!r}")
    return parts  # type: ignore[return-value]


def _fail(console, err: Exception) -> None:
    """Report a user error (bad data, bad file, bad option) without a traceback."""
    console.print(f"[red]error:[/red] {err}")
    raise typer.Exit(code=2) from None


@app.command()
def train(
    data: Annotated[
        list[Path], typer.Argument(help="CFD result file(s) with history/{t,delta,CMH}.")
    ],
    output: Annotated[Path, typer.Option("--output", "-o", help="Model file to write (HDF5).")],
    input_delays: Annotated[int, typer.Option(help="m: input delays delta_k..delta_{k-m}.")] = 150,
    output_delays: Annotated[
        int, typer.Option(help="n: output delays C_MH_{k-1}..C_MH_{k-n}.")
    ] = 150,
    max_local_models: Annotated[
        int, typer.Option(help="LOLIMOT's local models per member, at most.")
    ] = 20,
    split_tol: Annotated[
        float, typer.Option(help="Stop splitting below this relative gain.")
    ] = 0.01,
    k_sigma: Annotated[float, typer.Option(help="Validity width per cell extent.")] = 1.0 / 3.0,
    mlp_hidden: Annotated[str, typer.Option(help="MLP hidden neurons 'H1,H2', or 'none'.")] = "5,2",
    mlp_delays: Annotated[
        int, typer.Option(help="Delays of delta and NFM output the MLP sees.")
    ] = 2,
    n_monte_carlo: Annotated[int, typer.Option(help="Ensemble members (own random splits).")] = 10,
    train_fraction: Annotated[float, typer.Option(help="Estimation part of each split.")] = 0.7,
    premise: Annotated[str, typer.Option(help="Premise entries, comma separated.")] = "u(k),y(k-1)",
    split_patience: Annotated[
        int, typer.Option(help="Further splits tried below split_tol; the best is kept.")
    ] = 3,
    split_loss: Annotated[
        str, typer.Option(help="LOLIMOT validation loss: simulation or one_step.")
    ] = "simulation",
    ridge: Annotated[
        float, typer.Option(help="Ridge of the local least squares (relative).")
    ] = 1e-10,
    random_state: Annotated[int, typer.Option(help="Seed of splits and initialisations.")] = 0,
    n_jobs: Annotated[int, typer.Option(help="Members trained in parallel (-1: all CPUs).")] = 1,
    checkpoint: Annotated[
        Path | None,
        typer.Option(help="Finished members kept here (default <output>.checkpoint.h5)."),
    ] = None,
    overwrite: Annotated[
        bool, typer.Option(help="Replace an existing model file (never a training file).")
    ] = False,
    schedule: Annotated[
        str | None,
        typer.Option(help="'mach': one Mach-scheduled ROM from files at several Mach numbers."),
    ] = None,
) -> None:
    """Train the ROM on forced-motion CFD data (delta -> C_MH) and save it.

    Finished members are kept in a checkpoint file: after Ctrl-C or a crash the same command
    trains only the missing ones. The checkpoint is removed when the model is written. The
    model file records what it was trained on (`buzzsim rom info`).
    """
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from rom.errors import RomFileError, RomInputError
    from rom.workflows import train_file
    from solver.errors import ConfigError

    console = Console()
    names = tuple(p.strip() for p in premise.split(",") if p.strip())
    kept = checkpoint or output.with_suffix(".checkpoint.h5")
    try:
        with Progress(
            "[bold]training members", BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
            console=console,
        ) as bar:  # fmt: skip
            task = bar.add_task("members", total=n_monte_carlo)
            model = train_file(
                data, output, input_delays=input_delays, output_delays=output_delays,
                max_local_models=max_local_models, split_tol=split_tol, k_sigma=k_sigma,
                mlp_hidden=_parse_hidden(mlp_hidden), mlp_delays=mlp_delays,
                n_monte_carlo=n_monte_carlo, train_fraction=train_fraction, premise=names,
                split_patience=split_patience, split_loss=split_loss, ridge=ridge,
                random_state=random_state, n_jobs=n_jobs,
                progress=lambda done, total: bar.update(task, completed=done),
                checkpoint=kept, overwrite=overwrite, schedule=schedule,
            )  # fmt: skip
    except (RomInputError, RomFileError, ConfigError) as err:
        _fail(console, err)
    except KeyboardInterrupt:
        console.print(
            f"[yellow]interrupted[/yellow]: {_members_in(kept)} finished member(s) kept in "
            f"{kept}; run the same command again to train only the missing ones"
        )
        raise typer.Exit(code=130) from None
    console.print(
        f"wrote {output}: {model.n_monte_carlo} members, local models "
        f"{model.n_local_models_.tolist()}, sample time {model.sample_time_:g} s"
    )


def _members_in(checkpoint: Path) -> int:
    """Finished members in a training checkpoint (0 if there is none)."""
    import h5py

    try:
        with h5py.File(checkpoint, "r") as f:
            return sum(name.startswith("member_") for name in f)
    except OSError:
        return 0


@app.command()
def orders(
    data: Annotated[Path, typer.Argument(help="CFD result file with history/{t,delta,CMH}.")],
    max_order: Annotated[int, typer.Option(help="Largest delay tried for either order.")] = 10,
    rel_tol: Annotated[
        float, typer.Option(help="Stop when the Lipschitz index falls by less than this.")
    ] = 0.01,
) -> None:
    """Delay orders m, n of eq. 3 by the Lipschitz index (He & Asada 1993) of the data.

    `rom train` defaults to the paper's m = n = 150 (Sec. 4.2: long memory, 301 regressors);
    the index of our CFD data flattens much earlier (the shipped model: m = 1, n = 7), and a
    model with these orders trains in seconds: pass them as --input-delays/--output-delays."""
    from rich.console import Console

    from rom.errors import RomFileError, RomInputError
    from rom.orders import lipschitz_orders
    from rom.workflows import read_history

    console = Console()
    try:
        history = read_history(data)
        m, n = lipschitz_orders(history.delta, history.cmh, max_order, rel_tol)
    except (RomInputError, RomFileError) as err:
        _fail(console, err)
    console.print(
        f"Lipschitz orders of {data}: m = {m} (input), n = {n} (output), searched up to "
        f"{max_order} with {rel_tol:g} relative tolerance\n"
        f"train with: buzzsim rom train {data} -o MODEL.h5 --input-delays {m} "
        f"--output-delays {n}"
    )


@app.command()
def info(
    model: Annotated[Path, typer.Argument(help="Model file written by `buzzsim rom train`.")],
) -> None:
    """What a model is and what it was trained on: structure, training record, provenance."""
    import json

    import h5py
    from rich.console import Console

    from rom.errors import RomFileError
    from rom.model import NfmMlpRom
    from rom.validity import TrainingRecord

    console = Console()
    try:
        rom_model = NfmMlpRom.load(model)
    except RomFileError as err:
        _fail(console, err)
    with h5py.File(model, "r") as f:
        attrs = dict(f.attrs)
    mlp = "none" if rom_model.mlp_hidden is None else ",".join(map(str, rom_model.mlp_hidden))
    console.print(
        f"[bold]{model}[/bold]: NFM-MLP ensemble of {len(rom_model.members_)} members, local "
        f"models {rom_model.n_local_models_.tolist()}\n"
        f"delays: m = {rom_model.input_delays} (input), n = {rom_model.output_delays} (output); "
        f"premise {', '.join(rom_model.premise_)}; MLP {mlp}; sample time "
        f"{rom_model.sample_time_:g} s"
    )
    for line in TrainingRecord.from_attrs(attrs).describe():
        console.print(line)
    settings = json.loads(attrs.get("settings", "{}"))
    console.print(
        f"made by buzzsim {attrs.get('code_version', '?')} on {attrs.get('date', '?')}: "
        f"{attrs.get('command', '?')}"
    )
    if settings:
        console.print("settings: " + ", ".join(f"{k}={v}" for k, v in sorted(settings.items())))


@app.command()
def evaluate(
    model: Annotated[Path, typer.Argument(help="Model file written by `buzzsim rom train`.")],
    data: Annotated[Path, typer.Argument(help="CFD result file with history/{t,delta,CMH}.")],
    plot: Annotated[
        Path | None,
        typer.Option(help="PNG of CFD vs ROM (default: <model>_vs_<data>.png beside the model)."),
    ] = None,
) -> None:
    """Free-run the ROM on the CFD deflection history and report the fit factor (eq. 6)."""
    from rich.console import Console

    from rom.errors import RomFileError, RomInputError
    from rom.workflows import evaluate_file

    console = Console()
    png = plot if plot is not None else model.with_name(f"{model.stem}_vs_{data.stem}.png")
    try:
        result = evaluate_file(model, data, plot=png)
    except (RomInputError, RomFileError) as err:
        _fail(console, err)
    console.print(
        f"fit factor Q(C_MH) = {result.fit_factor:.2f} % over {result.n_samples} samples "
        f"(ensemble std up to {result.max_std:.3g}); plot: {result.plot}"
    )


@app.command()
def stability(
    model: Annotated[Path, typer.Argument(help="Model file written by `buzzsim rom train`.")],
    runs: Annotated[
        list[Path],
        typer.Argument(help="Forced harmonic CFD files (history/{t,delta,CMH}, k and amplitude)."),
    ],
    skip_periods: Annotated[
        int, typer.Option(help="Leading whole periods left out as the start transient.")
    ] = 1,
    noise_factor: Annotated[
        float, typer.Option(help="|W_cfd| must exceed this x its period-to-period half-range.")
    ] = 2.0,
    tolerance: Annotated[float, typer.Option(help="Goal on |W_rom - W_cfd| / |W_cfd|.")] = 0.2,
    plot: Annotated[
        Path | None, typer.Option(help="PNG of W(k, A) (default: <model>_stability.png).")
    ] = None,
    table: Annotated[
        Path | None, typer.Option(help="HDF5 table (default: <model>_stability.h5).")
    ] = None,
    markdown: Annotated[Path | None, typer.Option(help="Also write the table as markdown.")] = None,
    overwrite: Annotated[
        bool, typer.Option(help="Replace existing outputs (never the model or a CFD file).")
    ] = False,
) -> None:
    """Aerodynamic work per cycle W = closed integral of C_MH d delta (W > 0 feeds the motion)
    and the first harmonic of C_MH, CFD vs the ROM free-run on the same delta(t)
    (`rom.stability`)."""
    from rich.console import Console

    from rom.errors import RomFileError, RomInputError
    from rom.stability import evaluate_files, markdown_table, summarize
    from solver.errors import ConfigError
    from solver.files import claim_outputs

    console = Console(width=200)
    plot = plot or model.with_name(f"{model.stem}_stability.png")
    table = table or model.with_name(f"{model.stem}_stability.h5")
    try:
        claim = claim_outputs([plot, table, markdown], inputs=[model, *runs], overwrite=overwrite)
        with claim:
            rows = evaluate_files(
                model, runs, skip_periods=skip_periods, noise_factor=noise_factor, plot=plot,
                table_path=table, markdown=markdown,
            )  # fmt: skip
    except (RomInputError, RomFileError, ConfigError) as err:
        _fail(console, err)
    console.print(markdown_table(rows), markup=False, highlight=False)
    s = summarize(rows, tolerance)
    console.print(
        f"{s.n_within} of {s.n_significant} rows above the noise within "
        f"{100 * tolerance:g} % of W_cfd (worst {100 * s.max_abs_rel_error:.0f} %), "
        f"{s.n_same_verdict} of them with the CFD's growth/decay verdict ({s.n_rows} rows): goal "
        f"{'met' if s.met else 'NOT met'}"
    )
