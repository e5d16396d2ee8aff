"""One Mach-scheduled ROM against ROMs trained at a single Mach number (issue 17 item 2).

Training data: the chirp CFD runs about each Mach number's equilibrium (Euler coarse, alpha -1,
6000 steps; the stability recipe of docs/validation/rom_stability.md) listed in ``RUNS``.
The scheduled ROM (`buzzsim rom train ... --schedule mach`, m = n = 15, 10 members) is trained
on the ``--train`` Mach numbers and checked at every Mach number of ``RUNS``, held out or not:

* free-run fit factor Q (eq. 6) on that Mach number's chirp run;
* the aerodynamic work per cycle W of forced harmonic CFD runs at that Mach number (``HARMONIC``;
  `rom.stability`), against the CFD;
* the same for the ROM trained at that Mach number alone (``SINGLE``), where there is one.

Writes the model (``--output``, default ``rom_mach.h5`` here) and beside it
``<model>_validation.json`` and ``<model>_validation.md``.

    python docs/validation/mach_rom/train_and_validate.py --train 0.80,0.82,0.84 [--holds]

``--holds``: train on each Mach number's steady holds (``HOLDS``, the holds6 signal of
rom_stability/training_cfd.py about that Mach's equilibrium; rom_stability.md section 10) as
well as its chirps. M 0.84's: ``training/holds6_M0.84.csv`` about 1.12 deg, ``buzzsim cfd forced
--signal training/holds6_M0.84.csv --t-end 1.23 --mach 0.84 --alpha -1 --grid coarse -o
training/train_holds6_M0.84.h5``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
VAL = HERE.parent
#: Mach -> chirp training run of that Mach number
RUNS = {
    0.78: HERE / "training" / "train_M0.78.h5",
    0.80: VAL / "rom_stability" / "mach" / "M0.80" / "train_m081.h5",
    0.81: VAL / "own_case" / "run_chirp" / "train_m081.h5",
    0.82: VAL / "rom_stability" / "training" / "train_chirp6.h5",
    0.83: VAL / "rom_stability" / "mach" / "M0.83" / "train_m081.h5",
    0.84: HERE / "training" / "train_M0.84.h5",
}
#: Mach -> steady holds about that Mach's equilibrium (``--holds``)
HOLDS = {
    0.80: VAL / "rom_stability" / "mach" / "M0.80" / "train_holds6.h5",
    0.81: VAL / "own_case" / "run_chirp" / "train_holds6.h5",
    0.82: VAL / "rom_stability" / "training" / "train_holds6.h5",
    0.83: VAL / "rom_stability" / "mach" / "M0.83" / "train_holds6.h5",
    0.84: HERE / "training" / "train_holds6_M0.84.h5",
}
#: Mach -> forced harmonic CFD runs (+-1 and +-3 deg about the equilibrium at the spring's k;
#: at M 0.82 the 20 runs of rom_stability/harmonic, k 0.3-0.8 x A 0.5-6 deg)
HARMONIC = {
    0.80: [VAL / "rom_stability" / "mach" / "M0.80" / f"harm_A{a}.h5" for a in (1, 3)],
    0.81: [VAL / "own_case" / "run_chirp" / f"harm_A{a}.h5" for a in (1, 3)],
    0.82: sorted(p for p in (VAL / "rom_stability" / "harmonic").glob("harmonic_k*_A*.h5")
                 if "_s60" not in p.name),
    0.83: [VAL / "rom_stability" / "mach" / "M0.83" / f"harm_A{a}.h5" for a in (1, 3)],
}
#: Mach -> the ROM trained on that Mach number's chirps alone
SINGLE = {
    0.80: VAL / "rom_stability" / "mach" / "M0.80" / "rom_m081.h5",
    0.81: VAL / "own_case" / "run_chirp" / "rom_m081.h5",
    0.82: VAL / "rom_stability" / "models" / "chirp6_15_15_mc10.h5",  # shipped until session 5
    0.83: VAL / "rom_stability" / "mach" / "M0.83" / "rom_m081.h5",
}


def check(model_path: Path, mach: float) -> dict:
    """Q on the Mach number's chirp run and W on its harmonic runs, for one model file."""
    from rom.metrics import fit_factor
    from rom.model import NfmMlpRom
    from rom.stability import compare, read_harmonic_run, summarize
    from rom.workflows import read_history

    model = NfmMlpRom.load(model_path)
    at = {"schedule": mach} if model.scheduled else {}
    if at and not model.schedule_range_[0] <= mach <= model.schedule_range_[1]:
        return {"outside": True}  # the model refuses it: no extrapolation in Mach
    out: dict = {}
    if RUNS[mach].is_file():
        h = read_history(RUNS[mach])
        out["Q"] = fit_factor(h.cmh, model.simulate(h.delta, **at))
    runs = [read_harmonic_run(p) for p in HARMONIC.get(mach, []) if p.is_file()]
    if runs:
        rows = compare(model, runs)
        s = summarize(rows, 0.2)
        out["W"] = [{"k": r.k, "A_deg": round(r.amplitude * 57.29577951308232, 2),
                     "W_cfd": r.cfd.work, "W_rom": r.model.work, "rel_err": r.rel_error}
                    for r in rows]  # fmt: skip
        out["same_verdict"] = f"{s.n_same_verdict}/{s.n_significant}"
        out["within_20"] = f"{s.n_within}/{s.n_significant}"
    return out


def main() -> None:
    from rom.workflows import train_file

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--train", default="0.80,0.82,0.84")
    parser.add_argument("--output", type=Path, default=HERE / "rom_mach.h5")
    parser.add_argument("--overwrite", action="store_true")
    parser.add_argument("--max-local-models", type=int, default=20)
    parser.add_argument("--holds", action="store_true", help="train on the holds too (HOLDS)")
    args = parser.parse_args()
    train = [float(m) for m in args.train.split(",")]
    files = [RUNS[m] for m in train] + ([HOLDS[m] for m in train] if args.holds else [])
    missing = [m for m in train if not RUNS[m].is_file() or (args.holds and not HOLDS[m].is_file())]
    if missing:
        raise SystemExit(f"no chirp (or holds) run yet at Mach {missing}: run_training.sh first")
    start = time.perf_counter()
    if args.overwrite or not args.output.is_file():
        train_file(files, args.output, input_delays=15, output_delays=15,
                   n_monte_carlo=10, random_state=0, schedule="mach",
                   max_local_models=args.max_local_models, overwrite=args.overwrite)  # fmt: skip
    wall = time.perf_counter() - start
    results = {}
    for mach in sorted(RUNS):
        if not RUNS[mach].is_file() and mach not in HARMONIC:
            continue
        results[mach] = {"held_out": mach not in train, "scheduled": check(args.output, mach)}
        if mach in SINGLE and SINGLE[mach].is_file():
            results[mach]["single"] = check(SINGLE[mach], mach)
    summary = {"train": train, "model": str(args.output.name), "train_wall_s": wall,
               "max_local_models": args.max_local_models,
               "load": os.getloadavg(), "results": results}  # fmt: skip
    stem = args.output.with_suffix("")
    Path(f"{stem}_validation.json").write_text(json.dumps(summary, indent=1, default=float))
    Path(f"{stem}_validation.md").write_text(markdown(summary))
    print(markdown(summary))


def markdown(summary: dict) -> str:
    lines = [
        "| Mach | held out | scheduled ROM: Q % | W within 20 % / same sign | W_rom/W_cfd "
        "(first 4) | single-Mach ROM: Q % | W within 20 % / same sign | W_rom/W_cfd (first 4) |",
        "|---|---|---:|---|---|---:|---|---|",
    ]
    for mach, res in summary["results"].items():
        cells = [f"{float(mach):.2f}", "yes" if res["held_out"] else "no"]
        for key in ("scheduled", "single"):
            r = res.get(key, {})
            if r.get("outside"):
                cells += ["outside its Mach range", "-", "-"]
                continue
            ratio = ", ".join(f"{w['W_rom'] / w['W_cfd']:+.2f}" for w in r.get("W", [])[:4])
            verdicts = f"{r.get('within_20', '-')} / {r.get('same_verdict', '-')}"
            cells += [f"{r['Q']:.1f}" if "Q" in r else "-", verdicts, ratio or "-"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
