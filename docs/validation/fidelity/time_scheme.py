"""BDF1 (the paper's first-order implicit time scheme) beside BDF2 in the free-aileron buzz runs.

Issue 15 asks for the effect of the paper's time scheme beside ours in every buzz table. The
runs are the free-aileron cases of docs/validation/cfd/free_aileron.py (Euler, coarse, 0.3 s,
15 deg range) and docs/validation/rans/rans_buzz.py (URANS-SA M 0.82, coarse, q = 1.3, 40
sub-iterations, 30 deg range), each with `--time-scheme bdf1` and without. Per run: k from the
zero crossings (`solver.runs.dominant_reduced_frequency`), the extrema of delta(t), the growth
per period from the swings between successive extrema s_1 .. s_n, (s_n / s_1)^(2 / (n - 1)),
and the time reached. For reference: BDF1 alone
multiplies a linear oscillator's amplitude by (1 + (omega dt)^2)^(-1/2) per step, i.e. by
0.88 per period at k 0.31 and 0.80 at k 0.51 with dt 5e-4 s, U 270 m/s
(`tests/test_ale.py::test_free_aileron_bdf1_is_implicit_euler`).

    python docs/validation/fidelity/time_scheme.py

Writes time_scheme.md (the table and the command).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

VALIDATION = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(VALIDATION / "cfd"), str(VALIDATION / "rans")]
from common import free_run_file  # noqa: E402
from rans_buzz import run_file as rans_buzz_file  # noqa: E402

from solver.files import atomic_path  # noqa: E402
from solver.runs import dominant_reduced_frequency, read_history  # noqa: E402

HERE = Path(__file__).resolve().parent
U_INF = 270.0
DT = 5e-4
SCHEMES = ("bdf2", "bdf1")
RUNS = {  # (model, Mach, delta_start deg): the files of SCHEMES
    **{("Euler", m, d0): tuple(free_run_file(m, "coarse", s) for s in SCHEMES)
       for m, d0 in ((0.80, 0), (0.82, 4), (0.83, 0))},
    ("URANS-SA", 0.82, 4): tuple(rans_buzz_file(0.82, "coarse", 1.3, 40, s) for s in SCHEMES),
}  # fmt: skip


def extrema_deg(t: np.ndarray, delta: np.ndarray) -> list[float]:
    """The local extrema of delta(t) (interior samples), degrees."""
    d = np.degrees(delta)
    k = np.flatnonzero(np.diff(np.sign(np.diff(d))) != 0) + 1
    return [float(d[i]) for i in k]


def describe(path: Path) -> dict[str, float | str]:
    """k, extrema, growth per period and the time reached of one free-aileron run."""
    h = read_history(path)
    ext = extrema_deg(h["t"], h["delta"])
    swings = np.abs(np.diff(ext))
    growth = (swings[-1] / swings[0]) ** (2.0 / (swings.size - 1)) if swings.size > 1 else math.nan
    return {
        "k": dominant_reduced_frequency(h["t"], h["delta"], U_INF),
        "extrema": ", ".join(f"{e:.1f}" for e in ext[:8]),
        "growth": growth,
        "t_end": float(h["t"][-1]),
    }


def bdf1_damping_per_period(k: float) -> float:
    """Amplitude factor per period of implicit Euler on an undamped oscillator at k."""
    omega = k * U_INF
    steps = 2.0 * math.pi / (omega * DT)
    return (1.0 + (omega * DT) ** 2) ** (-0.5 * steps)


def main() -> None:
    lines = [
        "# Free-aileron buzz: BDF2 (ours) and BDF1 (the paper's scheme), coarse grids",
        "",
        "| model | M | delta_start deg | scheme | k | growth per period | extrema deg (first 8) | "
        "t reached s | BDF1 damping of an undamped oscillator at this k, per period |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for (model, mach, d0), files in RUNS.items():
        for scheme, path in zip(SCHEMES, files, strict=True):
            if not path.is_file():
                continue
            r = describe(path)
            damping = f"{bdf1_damping_per_period(r['k']):.3f}" if scheme == "bdf1" else ""
            lines.append(
                f"| {model} | {mach:.2f} | {d0:g} | {scheme.upper()} | {r['k']:.3f} | "
                f"{r['growth']:.3f} "
                f"| {r['extrema']} | {r['t_end']:.4f} | {damping} |"
            )
    lines += ["", "Command: `python docs/validation/fidelity/time_scheme.py` (runs: module "
              "docstring)"]  # fmt: skip
    with atomic_path(HERE / "time_scheme.md") as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
