"""The buzz map of the Mach-scheduled ROM, and its check against the monolithic CFD.

1. `buzzsim map` of ``rom_mach.h5`` from 2 deg over Mach (its training range) x I_H 0.3-1.2
   kg m^2/m (40 x 20): ``map.h5`` / ``map.png`` here.
2. At every free-aileron CFD run of ``CHECKS`` (`buzzsim cfd free`, Euler coarse, each a case
   of docs/validation/rom_stability.md or own_case.md): the scheduled ROM's buzz loop at the
   same Mach number, I_H and release (`cosim.study.buzz_map.point_result` of `run_buzz`, the
   ROM's pythonfmu FMU) against the CFD's history analysed the same way (growth per period,
   k). Writes ``map_checks.md``.

    python docs/validation/mach_rom/map_checks.py [--skip-map]
"""

from __future__ import annotations

import argparse
import math
import subprocess
from pathlib import Path

import h5py
import numpy as np

HERE = Path(__file__).resolve().parent
VAL = HERE.parent
#: (label, monolithic CFD run, Mach, I_H, release deg); the runs are analysed after their
#: first 30 % (`cosim.study.buzz_map.TRANSIENT`); the one from 4 deg, which the CFD stops at
#: 15 deg after 1.5 periods, by its first swings instead (`first_swings_growth`)
CHECKS = (
    ("M 0.80 from 0 deg", VAL / "rom_stability/mach/M0.80/buzz_mono.h5", 0.80, 0.554, 0.0),
    ("M 0.81, I_H 0.8, from 2 deg", VAL / "own_case/run_chirp/buzz_mono.h5", 0.81, 0.8, 2.0),
    ("M 0.82 from 2 deg", VAL / "rom_stability/buzz/mono_M0.82_d2.h5", 0.82, 0.554, 2.0),
    ("M 0.82 from 4 deg (first swings)", VAL / "rom_stability/buzz/mono_M0.82_d4.h5", 0.82, 0.554,
     4.0),
    ("M 0.83 from 0 deg", VAL / "rom_stability/mach/M0.83/buzz_mono.h5", 0.83, 0.554, 0.0),
)


def first_swings_growth(delta: np.ndarray) -> float:
    """Growth per period from the first two half-period swings s_0, s_1 between successive
    extrema of delta(t): (s_1 / s_0)^2 (a period is two swings)."""
    d = np.diff(delta)
    idx = np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0) + 1
    if idx.size < 3:
        return math.nan
    swings = np.abs(np.diff(delta[idx[:3]]))
    return float((swings[1] / swings[0]) ** 2)


class _History:
    """A monolithic run's history in the shape `point_result` reads."""

    status = "completed"

    def __init__(self, path: Path) -> None:
        with h5py.File(path, "r") as f:
            h = {k: f["history"][k][()] for k in ("t", "delta", "CMH")}
        self.time, self.n_valid = h["t"], h["t"].size
        self._values = {"hinge.delta": h["delta"], "aero.C_MH": h["CMH"]}

    def __getitem__(self, name: str) -> np.ndarray:
        return self._values[name]


def main() -> None:
    from cosim.coupling.buzz import run_buzz
    from cosim.export.cache import cached_native_rom_fmu, default_cache_dir
    from cosim.study.buzz_map import point_result
    from rom.validity import TrainingRecord

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rom", type=Path, default=HERE / "rom_mach.h5")
    parser.add_argument("--skip-map", action="store_true")
    args = parser.parse_args()
    record = TrainingRecord.read(args.rom)
    tag = "" if args.rom.resolve() == (HERE / "rom_mach.h5").resolve() else f"_{args.rom.stem}"
    if not args.skip_map:
        lo, hi = record.mach_range
        subprocess.run(["buzzsim", "map", "--rom", str(args.rom), "--mach", f"{lo}:{hi}:40",
                        "--inertia", "0.3:1.2:20", "-o", str(HERE / f"map{tag}.h5"), "--overwrite"],
                       check=True)  # fmt: skip
    fmu = cached_native_rom_fmu(args.rom, default_cache_dir())
    lines = [
        "| case | CFD growth per period | ROM growth per period | CFD k | ROM k | verdict |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for label, mono, mach, inertia, start in CHECKS:
        if not mono.is_file():
            lines.append(f"| {label} | (no CFD run) | | | | |")
            continue
        history = _History(mono)
        cfd = point_result(history)
        try:
            loop = run_buzz(fmu, mach=mach, inertia=inertia, delta_start_deg=start,
                            t_end=0.5, training=record)  # fmt: skip
            rom = point_result(loop)
        except ValueError as err:  # outside the ROM's training record
            lines.append(f"| {label} | {cfd['growth_per_period']:.3f} | refused: {err} | | | |")
            continue
        if start == 4.0:
            cfd["growth_per_period"] = first_swings_growth(history["hinge.delta"])
            rom["growth_per_period"] = first_swings_growth(loop["hinge.delta"])
        same = (cfd["growth_per_period"] > 1) == (rom["growth_per_period"] > 1)
        verdict = "same" if same else "**opposite**"
        growths = (cfd["growth_per_period"], rom["growth_per_period"])
        if not all(math.isfinite(g) for g in growths):
            verdict = "undetermined"
        lines.append(
            f"| {label} | {cfd['growth_per_period']:.3f} | {rom['growth_per_period']:.3f} | "
            f"{cfd['k']:.4f} | {rom['k']:.4f} | {verdict} |"
        )
    text = "\n".join(lines) + "\n"
    (HERE / f"map_checks{tag}.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
