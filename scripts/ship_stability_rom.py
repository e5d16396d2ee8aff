"""Ship the ROM trained with the recipe that gives its CFD's buzz stability as the default.

    python3 scripts/ship_stability_rom.py          # ~3 min on one core

The recipe of docs/validation/rom_stability.md (issue 19, section 10) whose buzz loop gives
its CFD's growth or decay from both releases measured at M 0.82 (2 and 4 deg): eight chirps
of k 0.2..1.0, k exponential in time (equal cycles per unit of k), about the free aileron's
equilibrium (delta_0 = 1.339 deg; amplitudes 0.5, 1, 2, 2.5, 3, 3.5, 4, 6 deg, 8000 steps;
`buzzsim signal chirp --sweep log` makes the same signal), plus steady holds at six offsets
from delta_0 (+-2.5, +-4, +-3.25 deg, 400 steps each, 2460 steps: the slow static C_MH a
release from 4 deg starts from, which the chirps never hold), Euler CFD, M 0.82, alpha -1
deg, coarse grid; m = n = 15 delays, 10 members. Writes into rom/data/

* ``cfd_chirp8l_m082.h5``, ``cfd_holds6_m082.h5``: those CFD histories (copies of the
  validation runs' files);
* ``buzzsim_default_rom.h5``: the model with its training record (`rom.validity`);
* ``buzzsim_default_rom_stability.h5``: the aerodynamic work per cycle of model and CFD on the
  20 forced harmonic runs of docs/validation/rom_stability/harmonic (`rom.stability`), whose
  ``summary`` attribute `buzzsim demo` prints.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from rom.data import DATA_DIR, DEFAULT_MODEL, DEFAULT_STABILITY, DEFAULT_TRAINING_DATA
from rom.stability import evaluate_files, summarize
from rom.workflows import train_file

ROOT = Path(__file__).resolve().parents[1]
VALIDATION = ROOT / "docs" / "validation" / "rom_stability"
TRAINING = tuple(VALIDATION / "training" / f"train_{name}.h5" for name in ("chirp8l", "holds6"))
RECIPE = {"input_delays": 15, "output_delays": 15, "n_monte_carlo": 10, "random_state": 0}


def main() -> None:
    data = [DATA_DIR / name for name in DEFAULT_TRAINING_DATA]
    for source, copy in zip(TRAINING, data, strict=True):
        shutil.copyfile(source, copy)
    model = DATA_DIR / DEFAULT_MODEL
    train_file(data, model, overwrite=True, **RECIPE)
    runs = sorted(p for p in (VALIDATION / "harmonic").glob("harmonic_k*_A*.h5")
                  if "_s60" not in p.name)  # fmt: skip
    rows = evaluate_files(model, runs, table_path=DATA_DIR / DEFAULT_STABILITY)
    s = summarize(rows)
    print(
        f"wrote {', '.join(p.name for p in data)}, {model.name}, {DEFAULT_STABILITY}: "
        f"growth/decay verdict of the CFD at {s.n_same_verdict} of {s.n_significant} harmonic "
        "points, W within "
        f"{100 * s.tolerance:.0f} % at {s.n_within} (worst {100 * s.max_abs_rel_error:.0f} %)"
    )


if __name__ == "__main__":
    main()
