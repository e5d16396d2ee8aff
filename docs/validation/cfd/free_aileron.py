"""Free aileron (eq. 4), NACA 65(1)-213, alpha -1 deg, I_H = 0.554 kg m^2 per m, k = 0:
M 0.80 / 0.82 / 0.83 with delta_start 0 / 4 / 0 deg. Does a limit cycle appear, and at which
reduced frequency (paper Table 1: 0.67, 0.76, 0.79, URANS-SA)?

    python docs/validation/cfd/free_aileron.py [--grid coarse] [--t-end 0.3] [--time-scheme bdf1]

writes free_M*.h5, free_aileron.png and free_aileron.json (with --time-scheme bdf1, the paper's
first-order implicit scheme: the same names with the suffix _bdf1).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from common import HERE, free_run_file, scheme_suffix

from solver.errors import DivergenceError
from solver.runs import dominant_reduced_frequency, read_history, run_free
from solver.stepper import CfdConfig

CASES = ((0.80, 0.0, 0.67), (0.82, 4.0, 0.76), (0.83, 0.0, 0.79))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--grid", default="coarse")
    parser.add_argument("--t-end", type=float, default=0.3)
    parser.add_argument("--time-scheme", default="bdf2", help="bdf2 or bdf1 (the paper's)")
    args = parser.parse_args()
    suffix = scheme_suffix(args.time_scheme)
    summary: dict = {
        "grid": args.grid, "t_end": args.t_end, "time_scheme": args.time_scheme, "cases": {},
    }  # fmt: skip
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for ax, (mach, d0, k_paper) in zip(axes, CASES, strict=True):
        cfg = CfdConfig(
            airfoil="naca651213", mach=mach, alpha_deg=-1.0, grid=args.grid,
            delta_start=math.radians(d0), time_scheme=args.time_scheme,
        )  # fmt: skip
        out = free_run_file(mach, args.grid, args.time_scheme)
        stopped = ""
        try:
            run_free(
                cfg, inertia=0.554, stiffness=0.0, t_end=args.t_end, output=out, overwrite=True
            )
        except DivergenceError as exc:  # e.g. the amplitude left the 15 deg mesh range
            stopped = str(exc)
        h = read_history(out)
        half = h["t"] >= 0.5 * h["t"][-1]
        d = np.degrees(h["delta"][half])
        summary["cases"][f"{mach:.2f}"] = {
            "delta_start_deg": d0,
            "stopped": stopped,
            "t_reached": float(h["t"][-1]),
            "k_paper": k_paper,
            "k_euler": dominant_reduced_frequency(h["t"], h["delta"], cfg.u_inf),
            "delta_amplitude_deg_last_half": float(0.5 * (d.max() - d.min())),
            "delta_mean_deg_last_half": float(d.mean()),
            "delta_amplitude_deg_first_quarter": float(
                0.5 * np.ptp(np.degrees(h["delta"][h["t"] <= 0.25 * h["t"][-1]]))
            ),
            "subiterations_mean": float(h["subiterations"].mean()),
            "residual_drop_mean": float(h["residual_drop"][1:].mean()),
        }
        print(mach, summary["cases"][f"{mach:.2f}"], flush=True)
        ax.plot(h["t"], np.degrees(h["delta"]))
        ax.set_ylabel("delta [deg]")
        ax.set_title(f"M {mach:.2f}, delta_start {d0:g} deg", fontsize=9)
        ax.grid(True)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(
        f"Free aileron, Euler, {args.grid} grid, {args.time_scheme.upper()}, I_H = 0.554, k = 0"
    )
    fig.tight_layout()
    fig.savefig(HERE / f"free_aileron{suffix}.png", dpi=120)
    (HERE / f"free_aileron{suffix}.json").write_text(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
