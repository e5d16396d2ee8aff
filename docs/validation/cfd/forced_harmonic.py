"""Forced harmonic aileron motion, NACA 65(1)-213, M 0.82, alpha -1 deg, delta -12/+9 deg:
C_MH loops for k = 0.5, 0.6, 0.7, 0.8 (coarse grid) and the time-step convergence of the C_MH
amplitude at k = 0.76 (dt = 1e-3, 5e-4, 2.5e-4 s).

    python docs/validation/cfd/forced_harmonic.py [--grid coarse] [--periods 3]

writes forced_k*.h5, forced_dt*.h5, forced_loops.png, forced_dt.png and forced_harmonic.json.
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
from common import HERE

from solver.motion import Harmonic
from solver.runs import read_history, run_forced
from solver.stepper import CfdConfig

D_MIN, D_MAX = math.radians(-12.0), math.radians(9.0)


def last_period(h: dict, period: float) -> dict:
    sel = h["t"] >= h["t"][-1] - period - 1e-12
    return {k: v[sel] for k, v in h.items()}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--grid", default="coarse")
    parser.add_argument("--periods", type=float, default=3.0)
    args = parser.parse_args()
    base = CfdConfig(airfoil="naca651213", mach=0.82, alpha_deg=-1.0, grid=args.grid)
    summary: dict = {"grid": args.grid, "periods": args.periods, "loops": {}, "dt_study": {}}
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k in (0.5, 0.6, 0.7, 0.8):
        motion = Harmonic.from_min_max(D_MIN, D_MAX, k, base.u_inf)
        out = HERE / f"forced_k{k:.2f}.h5"
        run_forced(base, motion, args.periods * motion.period, out, overwrite=True)
        h = last_period(read_history(out), motion.period)
        amp = 0.5 * (h["CMH"].max() - h["CMH"].min())
        summary["loops"][f"{k:.2f}"] = {
            "CMH_mean": float(h["CMH"].mean()), "CMH_amplitude": float(amp),
            "subiterations_mean": float(h["subiterations"].mean()),
            "residual_drop_mean": float(h["residual_drop"].mean()),
        }  # fmt: skip
        ax.plot(np.degrees(h["delta"]), h["CMH"], label=f"k = {k:.1f}")
        print(k, summary["loops"][f"{k:.2f}"], flush=True)
    ax.set_xlabel("delta [deg]")
    ax.set_ylabel("C_MH")
    ax.set_title(f"NACA 65(1)-213 Euler, M 0.82, alpha -1, {args.grid} grid (last period)")
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    fig.savefig(HERE / "forced_loops.png", dpi=120)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    motion = Harmonic.from_min_max(D_MIN, D_MAX, 0.76, base.u_inf)
    for dt in (1e-3, 5e-4, 2.5e-4):
        cfg = CfdConfig(airfoil="naca651213", mach=0.82, alpha_deg=-1.0, grid=args.grid, dt=dt)
        out = HERE / f"forced_dt{dt:.1e}.h5"
        run_forced(cfg, motion, args.periods * motion.period, out, overwrite=True)
        h = last_period(read_history(out), motion.period)
        amp = 0.5 * (h["CMH"].max() - h["CMH"].min())
        summary["dt_study"][f"{dt:.1e}"] = {
            "dtau": dt * base.u_inf, "CMH_amplitude": float(amp),
            "CMH_mean": float(h["CMH"].mean()),
        }  # fmt: skip
        ax.plot(np.degrees(h["delta"]), h["CMH"], label=f"dtau = {dt * base.u_inf:.4g}")
        print(dt, summary["dt_study"][f"{dt:.1e}"], flush=True)
    amps = [summary["dt_study"][f"{dt:.1e}"]["CMH_amplitude"] for dt in (1e-3, 5e-4, 2.5e-4)]
    if (amps[0] - amps[1]) * (amps[1] - amps[2]) > 0:
        summary["dt_observed_order"] = math.log2((amps[0] - amps[1]) / (amps[1] - amps[2]))
    ax.set_xlabel("delta [deg]")
    ax.set_ylabel("C_MH")
    ax.set_title("k = 0.76: time-step study (last period)")
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    fig.savefig(HERE / "forced_dt.png", dpi=120)
    (HERE / "forced_harmonic.json").write_text(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
