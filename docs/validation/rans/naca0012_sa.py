"""NACA 0012, M 0.15, Re 6e6, alpha 0 / 10 / 15 deg, RANS-SA, against the NASA TMR SA results.

Reference: NASA Turbulence Modeling Resource, "2D NACA 0012 Airfoil Validation Case",
https://turbmodels.larc.nasa.gov/naca0012_val.html, SA results of CFL3D/FUN3D on the finest
(897 x 257) grid: alpha 0: CL 0, CD 0.0081; alpha 10: CL 1.0909, CD 0.01231; alpha 15:
CL 1.5461, CD 0.02124 (values as listed on that page; the copies of the page reachable from
this session do not repeat its tables, so they are quoted, not re-read). TMR's section is the
NACA 0012 scaled to close at c = 1 (t/c 11.894 %); ours closes by the -0.1036 coefficient
(t/c 12 %, `solver.airfoils`), a difference of the order of the grid error here.

Runs `solver.runs.run_steady` with CfdConfig(model="rans-sa", implicit="line") on one grid
level (default coarse, 176 x 64 cells, y+ ~ 1), with the far-field point vortex, and writes
naca0012_sa_a<alpha>_<level><tag>.h5 and naca0012_sa_<level><tag>.md (CL, CD with friction,
residual drop, y+) next to this script; `--wake-growth q` runs on
CfdConfig(wake_spacing_growth=q), tag _q<q> (`steady_runs.wake_tag`); without it q = 1 (the
grids of the committed untagged files, not the rans-sa default 1.3). One shared core: several
minutes per angle.

    python docs/validation/rans/naca0012_sa.py [--level coarse] [--alphas 0,10,15] [--iters 3000]
        [--wake-growth 1.3]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from steady_runs import steady_in_pieces, wake_tag
from tables import write_table

from solver.stepper import CfdConfig

HERE = Path(__file__).resolve().parent
TMR_SA = {0.0: (0.0, 0.0081), 10.0: (1.0909, 0.01231), 15.0: (1.5461, 0.02124)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--level", default="coarse")
    parser.add_argument("--alphas", default="0,10,15")
    parser.add_argument("--iters", type=int, default=3000)
    parser.add_argument("--wake-growth", type=float, default=None, help="wake_spacing_growth")
    args = parser.parse_args()
    tag = wake_tag(args.wake_growth)
    rows = [
        "| alpha | CL | TMR SA CL | CD | TMR SA CD | iterations | drop (orders) "
        "| drop in last 1000 | max y+ | time s | s per it. |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for a in (float(v) for v in args.alphas.split(",")):
        cfg = CfdConfig(
            airfoil="naca0012", mach=0.15, alpha_deg=a, reynolds=6e6, grid=args.level,
            model="rans-sa", implicit="line", cfl_start=1.0, cfl_max=20.0, cfl_growth=1.05,
            steady_max_iter=args.iters, steady_drop=8.0,
            wake_spacing_growth=1.0 if args.wake_growth is None else args.wake_growth,
        )  # fmt: skip
        st, rec = steady_in_pieces(cfg, HERE / f"naca0012_sa_a{a:g}_{args.level}{tag}.h5")
        _, yplus = st.op.wall_friction(st.geo, st.q)
        loads = st.loads
        cl_ref, cd_ref = TMR_SA.get(a, (math.nan, math.nan))
        rows.append(
            f"| {a:g} | {loads.CL:.4f} | {cl_ref:.4f} | {loads.CD:.5f} | {cd_ref:.5f} | "
            f"{rec.iterations} | {rec.drop:.2f} | {rec.drop_last_1000:.2f} | "
            f"{np.nanmax(yplus):.2f} | {rec.wall_s:.0f} | {rec.seconds_per_iteration:.3f} |"
        )
        print(rows[-1], flush=True)
    text = write_table(
        HERE / f"naca0012_sa_{args.level}{tag}.md",
        f"NACA 0012, M 0.15, Re 6e6, RANS-SA, grid {args.level}, wake_spacing_growth "
        f"{args.wake_growth or 1.0:g}",
        rows,
        "CD includes skin friction; CMH/CM follow DEVELOPERS.md. Reference: NASA TMR "
        "naca0012_val (see the script's docstring).",
    )
    print(text)


if __name__ == "__main__":
    main()
