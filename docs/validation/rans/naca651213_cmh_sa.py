"""NACA 65(1)-213, M 0.80, alpha 0, delta 0, Re 20.7e6: RANS-SA hinge moment beside Euler.

The paper's grid study (Zahn & Breitsamter, Aerospace 2020, 7, 162, Fig. 6; URANS-SA) changes
C_MH by 0.65 % between its two finest grids. Here: `solver.runs.run_steady` with
CfdConfig(model="rans-sa", implicit="line") on the requested levels (default: coarse only,
176 x 64 cells, y+ ~ 1; medium and fine cost 4x and 16x), and the Euler result of the same
level from docs/validation/cfd if present. `--wake-growth q` runs on
CfdConfig(wake_spacing_growth=q) with outputs tagged _q<q>; without it the runs take q = 1
(the grids of the committed untagged files, not the rans-sa default 1.3). Grid sequencing
(`solver.runs.prolong`): each level after the first of one command starts from the previous
level's final state; `--prolong-from LEVEL` starts the first one from that level's checkpoint
(same tag), else it starts from the free stream; `--piece N` runs in resumable pieces of N
iterations (`steady_runs.steady_in_pieces`: rerun the same command after a kill);
`--table-only` writes the table from the results files already there. Writes
naca651213_cmh_sa_<level><tag>.h5 and naca651213_cmh_sa_<levels><tag>.md next to this script.

    python docs/validation/rans/naca651213_cmh_sa.py [--levels coarse] [--iters 3000]
        [--wake-growth 1.3] [--prolong-from medium] [--piece 250] [--cfl-max 20] [--table-only]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import h5py
import numpy as np
from steady_runs import read_record, steady_in_pieces, wake_tag
from tables import write_table

from solver.runs import prolong
from solver.stepper import CfdConfig, CfdStepper

HERE = Path(__file__).resolve().parent
EULER = HERE.parent / "cfd"


def output(level: str, tag: str) -> Path:
    return HERE / f"naca651213_cmh_sa_{level}{tag}.h5"


def table_row(level: str, tag: str) -> tuple[str, float]:
    """The table row of one level's results file, and its C_MH."""
    path = output(level, tag)
    with h5py.File(path, "r") as f:
        a = f.attrs
        cl, cd, cmh, yplus = (float(a[k]) for k in ("CL", "CD", "CMH", "yplus_max"))
        ni, nj = json.loads(a["settings"])["grid_cells"]
        history = f["steady/residual"][...]
    record = read_record(path)
    wall = f"{record.wall_s:.0f}" if record else "-"
    rate = f"{record.seconds_per_iteration:.3f}" if record else "-"
    last = float(np.log10(history[-min(1001, len(history))] / history[-1]))
    euler = EULER / f"naca651213_M0.80_{level}.h5"
    cmh_e = cl_e = float("nan")
    if euler.is_file():
        with h5py.File(euler, "r") as f:
            cmh_e, cl_e = float(f.attrs["CMH"]), float(f.attrs["CL"])
    row = (
        f"| {level} | {ni} x {nj} | {cmh:.5f} | {cmh_e:.5f} | {cl:.4f} | {cl_e:.4f} | "
        f"{cd:.5f} | {np.log10(history[0] / history[-1]):.2f} | {last:.2f} | {len(history)} | "
        f"{yplus:.2f} | {wall} | {rate} |"
    )
    return row, cmh


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", default="coarse")
    parser.add_argument("--iters", type=int, default=3000)
    parser.add_argument("--wake-growth", type=float, default=None, help="wake_spacing_growth")
    parser.add_argument("--prolong-from", default=None, help="start from this level's state")
    parser.add_argument("--piece", type=int, default=0, help="iterations per resumable piece")
    parser.add_argument("--cfl-max", type=float, default=20.0, help="end of the CFL ramp")
    parser.add_argument("--table-only", action="store_true", help="tabulate existing results")
    args = parser.parse_args()
    tag = wake_tag(args.wake_growth)
    levels = args.levels.split(",")
    start = None
    if args.prolong_from is not None and not args.table_only:
        ckpt = output(args.prolong_from, tag).with_suffix(".checkpoint.h5")
        start = prolong(CfdStepper.load_checkpoint(ckpt)[0].q)
    for level in [] if args.table_only else levels:
        cfg = CfdConfig(
            airfoil="naca651213", mach=0.80, alpha_deg=0.0, grid=level, model="rans-sa",
            implicit="line", cfl_start=1.0, cfl_max=args.cfl_max, cfl_growth=1.05,
            steady_max_iter=args.iters, steady_drop=8.0,
            wake_spacing_growth=1.0 if args.wake_growth is None else args.wake_growth,
        )  # fmt: skip
        st, _ = steady_in_pieces(cfg, output(level, tag), initial_state=start, piece=args.piece)
        start = prolong(st.q)
    rows = [
        "| level | cells | C_MH RANS-SA | C_MH Euler | CL RANS | CL Euler | CD RANS | drop "
        "| drop in last 1000 | iterations | max y+ | time s | s per it. |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    cmh = []
    for level in levels:
        row, value = table_row(level, tag)
        rows.append(row)
        cmh.append(value)
    changes = "; ".join(
        f"{b} vs {a}: {100.0 * (cb - ca) / ca:+.2f} %"
        for a, b, ca, cb in zip(levels, levels[1:], cmh, cmh[1:], strict=False)
    )
    text = write_table(
        HERE / f"naca651213_cmh_sa_{'_'.join(levels)}{tag}.md",
        "NACA 65(1)-213, M 0.80, alpha 0, delta 0, Re 20.7e6: C_MH, RANS-SA vs Euler",
        rows,
        f"wake_spacing_growth {args.wake_growth or 1.0:g}. 'drop' is log10(first / last "
        "density-residual RMS), 'drop in last 1000' the same over the last 1000 iterations; "
        "time: wall time of the run (shared 2-core machine), '-' where the file predates its "
        "record." + (f" C_MH change {changes}." if changes else ""),
    )
    print(text)


if __name__ == "__main__":
    main()
