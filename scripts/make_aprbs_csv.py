"""Write the APRBS training signal of the reproduce pipeline as a CSV for `buzzsim cfd forced`.

    python3 scripts/make_aprbs_csv.py --steps 6000 -o aprbs.csv
    buzzsim cfd forced --signal aprbs.csv --t-end 3.0 -o train.h5

Columns ``t,delta_deg`` (s, deg) at t_k = k dt; the signal is
`cosim.study.reproduce_stages.training_signal` (levels within +-delta_max, holds of
min_hold..max_hold steps, ramps of at most max_rate deg per step, a first hold at 0 deg); see its
docstring for how the time scales follow from the buzz period.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cosim.study.reproduce_stages import training_signal


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6000, help="time steps after t = 0")
    parser.add_argument("--dt", type=float, default=5e-4, help="time step, s")
    parser.add_argument("--delta-max", type=float, default=12.0, help="amplitude, deg")
    parser.add_argument("--min-hold", type=int, default=15, help="shortest hold, steps")
    parser.add_argument("--max-hold", type=int, default=120, help="longest hold, steps")
    parser.add_argument("--max-rate", type=float, default=2.0, help="ramp limit, deg per step")
    parser.add_argument("--seed", type=int, default=2020)
    parser.add_argument("-o", "--output", type=Path, default=Path("aprbs.csv"))
    args = parser.parse_args()
    delta = training_signal(
        args.steps, delta_max_deg=args.delta_max, min_hold=args.min_hold,
        max_hold=args.max_hold, max_rate_deg=args.max_rate, seed=args.seed,
    )  # fmt: skip
    t = np.arange(delta.size) * args.dt
    np.savetxt(args.output, np.column_stack([t, np.degrees(delta)]), delimiter=",",
               header="t,delta_deg", comments="", fmt="%.10g")  # fmt: skip
    print(f"wrote {args.output}: {delta.size} samples, t_end = {t[-1]:g} s")


if __name__ == "__main__":
    main()
