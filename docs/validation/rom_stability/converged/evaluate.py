"""Does converging the training CFD's sub-iterations change the ROM's W? (issue 19, item 2)

Two CFD campaigns of the same case (NACA 65(1)-213, M 0.82, alpha -1 deg, Euler coarse,
dt 5e-4 s), each with the 20 forced harmonic runs about its own equilibrium
(`harmonic_cfd.py`) and the chirp8l training run (`training_cfd.py`):

* ``stalled``: today's setting, limiter van_albada, 30 sub-iterations (the sub-iterations stall
  near 0.5-1 order per step): ../harmonic, ../training/train_chirp8l.h5;
* ``converged``: limiter van_albada_smooth (`solver.reconstruction`), up to 100 sub-iterations,
  stop at 3 orders: harmonic/, training/train_chirp8l.h5 here (run_campaign.sh).

A ROM with the chirp8l recipe (m = n = 15 delays, 10 members, random_state 0; the shipped one
before the steady holds of rom_stability.md section 10) is trained on each training run and
compared, on W per cycle (`rom.stability`), with both references. The CFD campaigns are compared
with each other too (W, first-harmonic phase of C_MH). Writes here: ``rom_chirp8l.h5`` (the
converged campaign's ROM; the stalled one is ../models/chirp8l_15_15_mc10.h5, the ROM shipped
until section 10), ``chirp8l_rom_stability.{h5,md,png}`` (that ROM against its own CFD),
``cfd_vs_cfd.md`` and ``evaluation.md`` (the summary table and the buzz loops: each campaign's
monolithic free-aileron CFD, ``../buzz/mono_M0.82_d<s>.h5`` and run_free.sh's
``buzz/mono_M0.82_d<s>.h5``, against its ROM in the ROM FMU loop, `buzzsim cosim --aero rom
--rom-native`, to ``buzz/rom_<campaign>_d<s>.h5``; extrema, k per half-period and amplitude
ratio per period as ../buzz_loops.py).

    python docs/validation/rom_stability/converged/evaluate.py [--seeds 1 ...]

``--seeds``: the recipe again with other random_state values on both campaigns' training runs
(``seeds/rom_<campaign>_rs<seed>.h5``), each against its own campaign's CFD, as extra rows.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

from rom.stability import Summary, evaluate_files, read_harmonic_run, response, summarize
from rom.workflows import train_file

HERE = Path(__file__).resolve().parent
VAL = HERE.parent
sys.path.insert(0, str(VAL))
from buzz_loops import loop_cells  # noqa: E402

RECIPE = {"input_delays": 15, "output_delays": 15, "n_monte_carlo": 10, "random_state": 0}


class Campaign(NamedTuple):
    """One CFD campaign: its harmonic runs, chirp8l training run, ROM (RECIPE on that run)
    and the folder of its monolithic buzz runs."""

    harmonic: Path
    training: Path
    rom: Path
    buzz: Path


CAMPAIGNS = {
    # the ROM shipped until the holds (rom_stability.md section 10), RECIPE on this training run
    "stalled": Campaign(VAL / "harmonic", VAL / "training" / "train_chirp8l.h5",
                        VAL / "models" / "chirp8l_15_15_mc10.h5", VAL / "buzz"),
    "converged": Campaign(HERE / "harmonic", HERE / "training" / "train_chirp8l.h5",
                          HERE / "rom_chirp8l.h5", HERE / "buzz"),
}  # fmt: skip


def harmonic_runs(folder: Path) -> list[Path]:
    """The 20 forced harmonic runs of a campaign (the 60-sub-iteration checks left out)."""
    return sorted(p for p in folder.glob("harmonic_k*_A*.h5")
                  if "_s60" not in p.name and "checkpoint" not in p.name)  # fmt: skip


def _write(path: Path, text: str) -> None:
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def cfd_vs_cfd() -> str:
    """W and phase of the two CFD campaigns, run by run (``harmonic_k<k>_A<A>.h5`` against
    ``harmonic_k<k>_A<A>_s100.h5``)."""
    header = ("| A deg | k | W stalled | W converged | change | phase stalled deg | "
              "phase converged deg | median drop stalled / converged |")  # fmt: skip
    lines = [header, "|" + "---|" * 8]
    for old_path in harmonic_runs(CAMPAIGNS["stalled"].harmonic):
        path = CAMPAIGNS["converged"].harmonic / old_path.name.replace(".h5", "_s100.h5")
        if not path.is_file():
            continue
        old, run = read_harmonic_run(old_path), read_harmonic_run(path)
        a, b = response(old, old.cmh), response(run, run.cmh)
        lines.append(
            f"| {math.degrees(run.amplitude):g} | {run.k:.2f} | {a.work:+.3e} | {b.work:+.3e} | "
            f"{(b.work - a.work) / abs(a.work):+.1%} | {math.degrees(a.phase):.2f} | "
            f"{math.degrees(b.phase):.2f} | {_median_drop(old_path):.2f} / "
            f"{_median_drop(path):.2f} |"
        )
    return "\n".join(lines) + "\n"


def rom_loop(rom: Path, campaign: str, start: int) -> Path:
    """The ROM FMU buzz loop at M 0.82 from `start` deg (the CLI's default coupling)."""
    out = HERE / "buzz" / f"rom_{campaign}_d{start}.h5"
    if not out.is_file():
        out.parent.mkdir(exist_ok=True)
        case = ["--mach", "0.82", "--delta-start", str(start), "--t-end", "0.3", "-o", str(out)]
        cmd = ["buzzsim", "cosim", "--aero", "rom", "--rom", str(rom), "--rom-native", *case]
        subprocess.run(cmd, check=False, capture_output=True)
    return out


def buzz_loops() -> list[str]:
    """Rows of the buzz-loop table: monolithic CFD and ROM loop of each campaign."""
    import h5py

    rows = ["| campaign | loop | delta_start | t_end s | extrema deg | k | ratio per period |",
            "|---|---|---|---|---|---|---|"]  # fmt: skip
    for start in (4, 2):
        for name, campaign in CAMPAIGNS.items():
            with h5py.File(campaign.harmonic / "equilibrium.h5", "r") as f:
                d0 = float(f.attrs["delta_0"])
            mono = campaign.buzz / f"mono_M0.82_d{start}.h5"
            rom = rom_loop(campaign.rom, name, start)
            for loop, path in (("monolithic CFD", mono), ("ROM FMU", rom)):
                cells = loop_cells(path, d0)
                if cells is not None:
                    rows.append(f"| {name} | {loop} | {start} | {cells} |")
    return rows


def _median_drop(path: Path) -> float:
    import h5py
    import numpy as np

    with h5py.File(path, "r") as f:
        return float(np.median(f["history/drop_orders"][1:]))


def summary_row(rom: str, reference: str, s: Summary) -> str:
    """One row of the evaluation table."""
    return (f"| {rom} | {reference} | {s.n_within} of {s.n_significant} | "
            f"{s.n_same_verdict} of {s.n_significant} | {s.max_abs_rel_error:.0%} |")  # fmt: skip


def seed_row(name: str, seed: int) -> str:
    """W summary of the recipe with random_state `seed` on campaign `name` (own CFD)."""
    campaign = CAMPAIGNS[name]
    model = HERE / "seeds" / f"rom_{name}_rs{seed}.h5"
    if not model.is_file():
        model.parent.mkdir(exist_ok=True)
        train_file([campaign.training], model, **{**RECIPE, "random_state": seed})
    s = summarize(evaluate_files(model, harmonic_runs(campaign.harmonic)))
    return summary_row(f"{name} (random_state {seed})", name, s)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, nargs="*", default=[])
    args = parser.parse_args()
    converged = CAMPAIGNS["converged"]
    if not converged.rom.is_file():
        train_file([converged.training], converged.rom, **RECIPE)
    stem = HERE / "chirp8l_rom_stability"
    lines = ["| ROM trained on | CFD reference | W within 20 % | same verdict | worst |",
             "|---|---|---|---|---|"]  # fmt: skip
    for train_name, trained in CAMPAIGNS.items():
        for ref_name, reference in CAMPAIGNS.items():
            own = train_name == ref_name == "converged"
            outputs = {"plot": stem.with_suffix(".png"), "table_path": stem.with_suffix(".h5"),
                       "markdown": stem.with_suffix(".md")} if own else {}  # fmt: skip
            rows = evaluate_files(trained.rom, harmonic_runs(reference.harmonic), **outputs)
            lines.append(summary_row(train_name, ref_name, summarize(rows)))
    lines += [seed_row(name, seed) for seed in args.seeds for name in CAMPAIGNS]
    lines += ["", *buzz_loops()]
    _write(HERE / "cfd_vs_cfd.md", cfd_vs_cfd())
    _write(HERE / "evaluation.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    print((HERE / "cfd_vs_cfd.md").read_text())


if __name__ == "__main__":
    main()
