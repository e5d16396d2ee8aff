"""`buzzsim map`: the buzz-boundary map of a ROM over Mach number x I_H.

    buzzsim map --rom rom_mach.h5 --mach 0.80:0.84:40 --inertia 0.3:1.2:20 -o map.h5

Every point is the ROM FMU buzz loop (`cosim.study.buzz_map`), points in parallel on Dask
workers (`--workers`, default one per core; `--scheduler` for a running cluster). Writes the
HDF5 (growth per period, k, f, amplitude, limit cycle, valid; provenance) and a PNG beside it.
`app` is a single command (cosim/cli/main.py registers a plain function as one command).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import numpy as np
import typer


def parse_axis(text: str, name: str) -> np.ndarray:
    """'start:stop:count' (count >= 1 values, ends included) or 'v1,v2,...' -> values."""
    from solver.errors import ConfigError

    try:
        if ":" in text:
            start, stop, count = text.split(":")
            n = int(count)
            if n < 1:
                raise ValueError
            return np.linspace(float(start), float(stop), n)
        values = np.array([float(v) for v in text.split(",") if v.strip()])
        if values.size:
            return values
    except ValueError:
        pass
    raise ConfigError(
        f"--{name} {text!r}: expected 'start:stop:count' (e.g. 0.80:0.84:40) or 'v1,v2,...'"
    )


def app(
    rom: Annotated[
        Path | None,
        typer.Option(help="Trained ROM: FILE.h5 (run as its native C FMU) or FILE.fmu; "
                     "default the shipped ROM."),
    ] = None,
    mach: Annotated[
        str | None,
        typer.Option(help="Mach axis 'start:stop:count' or 'v1,v2,..' (default: the ROM's "
                     "training range, 40 points, or its one Mach)."),
    ] = None,
    inertia: Annotated[
        str, typer.Option(help="I_H axis, kg m^2 per m: 'start:stop:count' or 'v1,v2,..'.")
    ] = "0.3:1.2:20",
    delta_start: Annotated[float, typer.Option(help="Release deflection, deg.")] = 2.0,
    t_end: Annotated[float, typer.Option(help="Simulated time per point, s.")] = 0.4,
    stiffness: Annotated[float, typer.Option(help="Hinge spring k, N m/rad per m.")] = 0.0,
    workers: Annotated[
        int | None, typer.Option(help="Local Dask workers (default: one per core; 0: none).")
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option(help="Address of a running Dask scheduler instead.")
    ] = None,
    output: Annotated[Path, typer.Option("-o", "--output", help="Map HDF5.")] = Path(
        "buzz_map.h5"
    ),
    overwrite: Annotated[bool, typer.Option(help="Replace existing outputs.")] = False,
) -> None:
    """Buzz-boundary map: growth per period, k and limit cycle of the ROM buzz loop over
    Mach x I_H, with the stability boundary and iso-k lines plotted."""
    from contextlib import nullcontext

    from rich.console import Console

    from cosim.coupling.fmu_instance import FmuCallError
    from cosim.coupling.validity import fmu_training_record
    from cosim.export.cache import cached_native_rom_fmu, default_cache_dir
    from cosim.study.buzz_map import buzz_map
    from cosim.study.campaign import dask_executor
    from cosim.study.map_plot import plot_map
    from rom.data import default_model_path
    from rom.errors import RomFileError
    from rom.validity import TrainingRecord
    from solver.errors import ConfigError
    from solver.files import claim_outputs

    console = Console()
    png = output.with_suffix(".png")
    try:
        rom = rom if rom is not None else default_model_path()
        claim = claim_outputs([output, png], inputs=[rom], overwrite=overwrite)
        if rom.suffix == ".fmu":
            fmu, record = rom, fmu_training_record(rom)
        else:
            record = TrainingRecord.read(rom)
            fmu = cached_native_rom_fmu(rom, default_cache_dir())
        if mach is not None:
            machs = parse_axis(mach, "mach")
        elif record is not None and record.mach_range is not None:
            lo, hi = record.mach_range
            machs = np.linspace(lo, hi, 40) if hi > lo else np.array([lo])
        else:
            raise ConfigError("--mach is needed: the ROM records no training Mach number")
        inertias = parse_axis(inertia, "inertia")
        pool = nullcontext(None) if workers == 0 else dask_executor(scheduler, workers)
        start = time.perf_counter()
        with claim, pool as executor:
            bmap = buzz_map(fmu, machs, inertias, delta_start_deg=delta_start, t_end=t_end,
                            stiffness=stiffness, executor=executor, training=record)  # fmt: skip
            wall = time.perf_counter() - start
            bmap.settings |= {"rom": str(rom), "wall_time_s": wall}
            bmap.save(output)
            plot_map(bmap, png, training_machs=record.machs if record is not None else (),
                     title=f"buzz map of {rom.name}, from {delta_start:g} deg")  # fmt: skip
    except (ConfigError, RomFileError, FmuCallError) as err:
        console.print(f"[red]error:[/red] {err}")
        raise typer.Exit(code=2) from None
    n_valid = int(bmap.fields["valid"].sum())
    unstable = int(bmap.unstable.sum())
    left = int(bmap.left_range.sum())
    k = bmap.fields["k"]
    console.print(
        f"wrote {output} and {png}: {machs.size} x {inertias.size} points in {wall:.1f} s, "
        f"{n_valid} valid, {unstable} growing, {left} left the ROM's training range before "
        f"the end; k {np.nanmin(k):.3f}..{np.nanmax(k):.3f}"
        if n_valid else f"wrote {output}: no valid point"
    )
    for message in bmap.messages[:3]:
        console.print(f"[yellow]note:[/yellow] {message}")
    if len(bmap.messages) > 3:
        console.print(f"[yellow]note:[/yellow] ... {len(bmap.messages) - 3} more in {output}")
