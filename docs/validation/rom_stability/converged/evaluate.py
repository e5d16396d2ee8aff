"""Does converging the training CFD's sub-iterations change the ROM's W? (issue 19, item 2)

Two CFD campaigns of the same case (NACA 65(1)-213, M 0.82, alpha -1 deg, Euler coarse,
dt 5e-4 s), each with the 20 forced harmonic runs about its own equilibrium
(`harmonic_cfd.py`) and the chirp8l training run (`training_cfd.py`):

* ``stalled``: today's setting, limiter van_albada, 30 sub-iterations (the sub-iterations stall
  near 0.5-1 order per step): ../harmonic, ../training/train_chirp8l.h5;
* ``converged``: limiter van_albada_smooth (`solver.reconstruction`), up to 100 sub-iterations,
  stop at 3 orders: harmonic/, training/train_chirp8l.h5 here (run_campaign.sh).

A ROM with the shipped recipe (m = n = 15 delays, 10 members, random_state 0;
scripts/ship_stability_rom.py) is trained on each training run and compared, on W per cycle
(`rom.stability`), with both references. The CFD campaigns are compared with each other too
(W, first-harmonic phase of C_MH). Writes here: ``rom_chirp8l.h5`` (the converged campaign's
ROM; the stalled one is rom/data/buzzsim_default_rom.h5), ``chirp8l_rom_stability.{h5,md,png}``
(that ROM against its own CFD), ``cfd_vs_cfd.md`` and ``evaluation.md`` (the summary table).

    python docs/validation/rom_stability/converged/evaluate.py
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from rom.data import DATA_DIR, DEFAULT_MODEL
from rom.stability import evaluate_files, read_harmonic_run, response, summarize
from rom.workflows import train_file

HERE = Path(__file__).resolve().parent
VAL = HERE.parent
RECIPE = {"input_delays": 15, "output_delays": 15, "n_monte_carlo": 10, "random_state": 0}
CAMPAIGNS = {
    "stalled": (VAL / "harmonic", VAL / "training" / "train_chirp8l.h5", DATA_DIR / DEFAULT_MODEL),
    "converged": (HERE / "harmonic", HERE / "training" / "train_chirp8l.h5",
                  HERE / "rom_chirp8l.h5"),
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
    for old_path in harmonic_runs(CAMPAIGNS["stalled"][0]):
        path = CAMPAIGNS["converged"][0] / old_path.name.replace(".h5", "_s100.h5")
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


def _median_drop(path: Path) -> float:
    import h5py
    import numpy as np

    with h5py.File(path, "r") as f:
        return float(np.median(f["history/drop_orders"][1:]))


def main() -> None:
    model = CAMPAIGNS["converged"][2]
    if not model.is_file():
        train_file([CAMPAIGNS["converged"][1]], model, **RECIPE)
    stem = HERE / "chirp8l_rom_stability"
    lines = ["| ROM trained on | CFD reference | W within 20 % | same verdict | worst |",
             "|---|---|---|---|---|"]  # fmt: skip
    for train_name, (_, _, rom) in CAMPAIGNS.items():
        for ref_name, (folder, _, _) in CAMPAIGNS.items():
            own = train_name == ref_name == "converged"
            outputs = {"plot": stem.with_suffix(".png"), "table_path": stem.with_suffix(".h5"),
                       "markdown": stem.with_suffix(".md")} if own else {}  # fmt: skip
            s = summarize(evaluate_files(rom, harmonic_runs(folder), **outputs))
            lines.append(
                f"| {train_name} | {ref_name} | {s.n_within} of {s.n_significant} | "
                f"{s.n_same_verdict} of {s.n_significant} | {s.max_abs_rel_error:.0%} |"
            )
    _write(HERE / "cfd_vs_cfd.md", cfd_vs_cfd())
    _write(HERE / "evaluation.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    print((HERE / "cfd_vs_cfd.md").read_text())


if __name__ == "__main__":
    main()
