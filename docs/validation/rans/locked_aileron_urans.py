"""Is the NACA 65(1)-213 M 0.80, alpha 0 RANS-SA flow steady? A time-accurate check (item 4).

The steady iteration on the medium RANS grid wobbles at 3.1-3.4 orders (README item 4), as a
buffeting flow would. Here the aileron is held at delta = 0 (`solver.motion.Step(0, 0)`) and the
flow is advanced in physical time (BDF2, Delta t = 5e-4 s, 20 sub-iterations) from the steady
iterate: a steady flow keeps CL and C_MH constant, a buffeting one oscillates at its own
frequency (transonic buffet: k ~ 0.4-0.6 on the full chord for such sections).

    python docs/validation/rans/locked_aileron_urans.py [--grid medium] [--t-end 0.2]
        [--wake-growth q]

writes locked_aileron_urans_<grid>[_q<q>].h5 / .png / .md next to this file (resumes its
checkpoint); without --wake-growth the grid takes the solver's default wake-cut spacing (the
committed medium run of the second session predates that default: q = 1).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from tables import write_table

from solver.motion import Step
from solver.runs import dominant_reduced_frequency, read_history, run_forced
from solver.stepper import CfdConfig

HERE = Path(__file__).resolve().parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", default="medium")
    parser.add_argument("--t-end", type=float, default=0.2)
    parser.add_argument("--steady-iter", type=int, default=1500)
    parser.add_argument("--wake-growth", type=float, default=None, help="wake_spacing_growth")
    args = parser.parse_args()
    name = f"{args.grid}" + ("" if args.wake_growth is None else f"_q{args.wake_growth:g}")
    cfg = CfdConfig(
        airfoil="naca651213", mach=0.80, alpha_deg=0.0, grid=args.grid, model="rans-sa",
        subiter_max=20, steady_max_iter=args.steady_iter, wake_spacing_growth=args.wake_growth,
    )  # fmt: skip
    out = HERE / f"locked_aileron_urans_{name}.h5"
    ckpt = out.with_suffix(".checkpoint.h5")
    run_forced(
        cfg, Step(0.0, 0.0), args.t_end, out, checkpoint_every=50,
        resume=ckpt if ckpt.is_file() else None, overwrite=True,
    )  # fmt: skip
    h = read_history(out)
    late = h["t"] >= 0.5 * h["t"][-1]
    rows = [
        "| quantity | first step | mean, last half | peak-to-peak, last half | k (crossings) |",
        "|---|---|---|---|---|",
    ]
    for quantity in ("CL", "CMH"):
        y = h[quantity]
        k = dominant_reduced_frequency(h["t"][late], y[late], cfg.u_inf)
        rows.append(
            f"| {quantity} | {y[1]:.5f} | {y[late].mean():.5f} | {np.ptp(y[late]):.5f} | {k:.3f} |"
        )
    rows.append(f"| sub-iteration drop, mean | {h['residual_drop'][1:].mean():.2f} | | | |")
    text = write_table(
        HERE / f"locked_aileron_urans_{name}.md",
        f"NACA 65(1)-213, M 0.80, alpha 0, delta held at 0, URANS-SA, {args.grid} grid, "
        f"wake_spacing_growth {cfg.wake_growth:g}",
        rows,
    )
    print(text)
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for ax, quantity in zip(axes, ("CL", "CMH"), strict=True):
        ax.plot(h["t"], h[quantity])
        ax.set_ylabel(quantity)
        ax.grid(True)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"Locked aileron, M 0.80, alpha 0, URANS-SA, {name} grid, q {cfg.wake_growth:g}")
    fig.tight_layout()
    fig.savefig(HERE / f"locked_aileron_urans_{name}.png", dpi=120)


if __name__ == "__main__":
    main()
