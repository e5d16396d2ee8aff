"""RAE 2822 case 9 (transonic, attached), RANS-SA against experiment and published SA results.

Experiment: Cook, McDonald & Firmin, "Aerofoil RAE 2822 - Pressure Distributions, and Boundary
Layer and Wake Measurements", AGARD AR-138, 1979, case 9: measured M 0.730, alpha 3.19 deg,
Re 6.5e6, transition tripped at x/c = 0.03; CN 0.803, CM -0.099, CD 0.0168; surface Cp from
the digitised tape (AFOSR-HTTM/Stanford flow 8621, hosted by the NASA Turbulence Modeling
Resource), the tables in `rae2822_case9_cp.dat` next to this script (source in its header).
Wind-tunnel corrected conditions: M 0.734, alpha 2.54 deg (the pair of the issue and of the
NPARC archive's case 9 set-up); the tape itself carries a different corrected incidence,
2.79 deg (used with M 0.734 by the high-order CFD workshops' case C2.2): `--alphas 2.54,2.79`
solves both.

Here: `solver.runs.run_steady` with CfdConfig(airfoil="rae2822", model="rans-sa",
implicit="line"), fully turbulent, on the requested levels. Writes
rae2822_sa_a<alpha>_<level><tag>.h5 (results with provenance, `steady/residual` history, plus
`residual_field`: the final density residual per volume of every cell and the cell centres),
rae2822_sa_<levels><tag>.md (the table) and rae2822_sa_cp_<levels><tag>.png (surface Cp beside
the experiment). `--wake-growth q` runs on CfdConfig(wake_spacing_growth=q), tag _q<q>
(`steady_runs.wake_tag`; without it q = 1, the grids of the committed untagged files, not the
rans-sa default 1.3); `--piece N` runs in resumable pieces (`steady_runs`).

    python docs/validation/rans/rae2822_sa.py [--levels coarse] [--alphas 2.54] [--iters 3000]
        [--prolong-from medium]   (start each run from that level's checkpoint, grid sequencing)
        [--wake-growth 1.3] [--piece 500]
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path

import h5py
import numpy as np
from steady_runs import steady_in_pieces, wake_tag

from solver.runs import prolong
from solver.stepper import CfdConfig, CfdStepper
from solver.viscous import friction_loads

HERE = Path(__file__).resolve().parent
MACH, REYNOLDS = 0.734, 6.5e6
EXPERIMENT = {"CL": 0.803, "CD": 0.0168, "CM": -0.099}  # AR-138 case 9 (CN stored as CL)
GAMMA = 1.4


def critical_cp(mach: float) -> float:
    """Cp* = 2 / (gamma M^2) (((2 + (gamma - 1) M^2) / (gamma + 1))^(gamma / (gamma - 1)) - 1),
    the pressure coefficient of sonic flow (isentropic relations)."""
    ratio = (2.0 + (GAMMA - 1.0) * mach**2) / (GAMMA + 1.0)
    return 2.0 / (GAMMA * mach**2) * (ratio ** (GAMMA / (GAMMA - 1.0)) - 1.0)


def shock_position(x: np.ndarray, cp: np.ndarray, cp_star: float) -> float:
    """Upper-surface shock foot: the first x > 0.2 where Cp rises through Cp* (linear between
    samples), the same measure for computed and measured Cp."""
    order = np.argsort(x)
    x, cp = x[order], cp[order]
    for k in np.nonzero((x[:-1] > 0.2) & (cp[:-1] < cp_star) & (cp[1:] >= cp_star))[0]:
        return float(x[k] + (cp_star - cp[k]) * (x[k + 1] - x[k]) / (cp[k + 1] - cp[k]))
    return float("nan")


def steepest_rise(x: np.ndarray, cp: np.ndarray) -> float:
    """Mid point of the sample interval with the largest dCp/dx on 0.2 < x < 0.9 (the shock)."""
    order = np.argsort(x)
    x, cp = x[order], cp[order]
    slope = np.diff(cp) / np.diff(x)
    mid = 0.5 * (x[1:] + x[:-1])
    slope[(mid < 0.2) | (mid > 0.9)] = -np.inf
    return float(mid[np.argmax(slope)])


def read_experiment_cp() -> dict[str, np.ndarray]:
    """The measured case 9 Cp, arrays (x/c, Cp) per side ('upper', 'lower')."""
    data = np.loadtxt(HERE / "rae2822_case9_cp.dat", comments="#")
    return {
        "upper": data[data[:, 0] > 0][:, 1:],
        "lower": data[data[:, 0] < 0][:, 1:],
    }


def solver_digest() -> str:
    """First 12 hex digits of the SHA-256 of solver/*.py (sorted by name): names the code a
    run used when the working tree differs from the commit in the provenance."""
    h = hashlib.sha256()
    for path in sorted((HERE.parents[2] / "solver").glob("*.py")):
        h.update(path.read_bytes())
    return h.hexdigest()[:12]


def residual_field(st: CfdStepper) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """|R_rho| / V of every cell for the final state, and the cell centres (x, y)."""
    res = np.zeros_like(st.q)
    st.op(st.q, st.geo, res)
    xn, yn = st.mesh.x_n, st.mesh.y_n
    xc = 0.25 * (xn[:-1, :-1] + xn[1:, :-1] + xn[1:, 1:] + xn[:-1, 1:])
    yc = 0.25 * (yn[:-1, :-1] + yn[1:, :-1] + yn[1:, 1:] + yn[:-1, 1:])
    return np.abs(res[..., 0]) / st.geo.vol, xc, yc


def solve(level: str, alpha: float, args: argparse.Namespace) -> dict[str, object]:
    """One steady solution of the command line's settings; returns its table row values.
    `args.prolong_from`: start from the final state of that (next coarser) level at the same
    alpha (its checkpoint, injected by `solver.runs.prolong`) instead of the free stream."""
    cfg = CfdConfig(
        airfoil="rae2822", mach=MACH, alpha_deg=alpha, reynolds=REYNOLDS, grid=level,
        model="rans-sa", implicit="line", cfl_start=1.0, cfl_max=20.0, cfl_growth=1.05,
        steady_max_iter=args.iters, steady_drop=8.0,
        wake_spacing_growth=1.0 if args.wake_growth is None else args.wake_growth,
    )  # fmt: skip
    tag = wake_tag(args.wake_growth)
    out = HERE / f"rae2822_sa_a{alpha:.2f}_{level}{tag}.h5"
    digest = solver_digest()
    start = None
    if args.prolong_from is not None:
        coarse = HERE / f"rae2822_sa_a{alpha:.2f}_{args.prolong_from}{tag}.checkpoint.h5"
        start = prolong(CfdStepper.load_checkpoint(coarse)[0].q)
    st, rec = steady_in_pieces(cfg, out, initial_state=start, piece=args.piece)
    g = st.grid
    cf = st.op.wall_friction(st.geo, st.q)[0][g.i_te_lower : g.i_te_upper]
    wall = slice(g.i_te_lower, g.i_te_upper + 1)
    _, cd_friction, _ = friction_loads(st.mesh.x_n[wall, 0], st.mesh.y_n[wall, 0], cf, alpha)
    r, xc, yc = residual_field(st)
    i, j = np.unravel_index(int(np.argmax(r)), r.shape)
    with h5py.File(out, "a") as f:
        f.attrs["solver_sha256"] = digest
        if "residual_field" in f:
            del f["residual_field"]
        grp = f.create_group("residual_field")
        grp.attrs["meaning"] = "final |R_rho| / V per cell (the steady history's quantity)"
        for name, value in (("residual", r), ("x", xc), ("y", yc)):
            grp.create_dataset(name, data=value)
        xw, cp, side = f["surface/x"][...], f["surface/cp"][...], f["surface/side"][...]
        yplus_max = float(f.attrs["yplus_max"])
    up = side > 0
    ni, nj = st.geo.shape
    return {
        "level": level, "alpha": alpha, "cells": f"{ni} x {nj}", "CL": st.loads.CL,
        "CD": st.loads.CD, "CD_f": cd_friction, "CM": st.loads.CM,
        "drop": rec.drop, "rate": rec.drop_last_1000, "iters": rec.iterations,
        "yplus": yplus_max, "seconds": rec.wall_s,
        "x_shock": shock_position(xw[up], cp[up], critical_cp(MACH)),
        "x_steep": steepest_rise(xw[up], cp[up]),
        "peak": f"cell ({i}, {j}) at x={xc[i, j]:.3f}, y={yc[i, j]:.2e}",
        "xw": xw, "cp": cp, "side": side,
    }  # fmt: skip


def plot(results: list[dict[str, object]], path: Path) -> None:
    """Surface Cp of every solution beside the measured taps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    exp = read_experiment_cp()
    fig, ax = plt.subplots(figsize=(7, 5))
    for r in results:
        xw, cp, side = r["xw"], r["cp"], r["side"]
        for s, style in ((1, "-"), (-1, "--")):
            m = side == s
            o = np.argsort(xw[m])
            ax.plot(xw[m][o], cp[m][o], style, lw=1.2,
                    label=f"RANS-SA {r['level']}, alpha {r['alpha']:.2f} "
                    f"({'upper' if s > 0 else 'lower'})")  # fmt: skip
    ax.plot(*exp["upper"].T, "ko", ms=4, mfc="none", label="AGARD AR-138 case 9, upper")
    ax.plot(*exp["lower"].T, "ks", ms=4, mfc="none", label="AGARD AR-138 case 9, lower")
    ax.axhline(critical_cp(MACH), color="0.6", lw=0.8, ls=":", label="Cp* (M 0.734)")
    ax.invert_yaxis()
    ax.set_xlabel("x/c")
    ax.set_ylabel("Cp")
    ax.set_title("RAE 2822 case 9: M 0.734, Re 6.5e6, fully turbulent SA")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", default="coarse")
    parser.add_argument("--alphas", default="2.54")
    parser.add_argument("--iters", type=int, default=3000)
    parser.add_argument("--prolong-from", default=None, help="start from this level's state")
    parser.add_argument("--wake-growth", type=float, default=None, help="wake_spacing_growth")
    parser.add_argument("--piece", type=int, default=0, help="iterations per resumable piece")
    args = parser.parse_args()
    digest = solver_digest()
    exp = read_experiment_cp()
    x_shock_exp = shock_position(*exp["upper"].T, critical_cp(MACH))
    x_steep_exp = steepest_rise(*exp["upper"].T)
    rows = [
        "| level | cells | alpha deg | CL | CD | CD friction | CM | x_shock (Cp = Cp*) "
        "| steepest rise | drop (orders) | drop in last 1000 | iterations | max y+ | time s "
        "| largest final residual |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        f"| experiment (AR-138 case 9) | - | 2.54 (corr.) | {EXPERIMENT['CL']:.3f} | "
        f"{EXPERIMENT['CD']:.4f} | | {EXPERIMENT['CM']:.3f} | {x_shock_exp:.3f} | "
        f"{x_steep_exp:.3f} | | | | | | |",
    ]
    results = []
    for level in args.levels.split(","):
        for alpha in (float(a) for a in args.alphas.split(",")):
            r = solve(level, alpha, args)
            results.append(r)
            rows.append(
                f"| {level} | {r['cells']} | {alpha:.2f} | {r['CL']:.4f} | {r['CD']:.5f} | "
                f"{r['CD_f']:.5f} | {r['CM']:.4f} | {r['x_shock']:.3f} | {r['x_steep']:.3f} | "
                f"{r['drop']:.2f} | {r['rate']:.2f} | {r['iters']} | {r['yplus']:.2f} | "
                f"{r['seconds']:.0f} | {r['peak']} |"
            )
            print(rows[-1], flush=True)
    tag = "_".join(args.levels.split(",")) + wake_tag(args.wake_growth)
    plot(results, HERE / f"rae2822_sa_cp_{tag}.png")
    text = "\n".join(
        [
            "# RAE 2822 case 9 (M 0.734, Re 6.5e6, fully turbulent): RANS-SA vs experiment",
            "",
            f"Command: `python {' '.join(sys.argv)}` (one core of the shared 2-core machine); "
            f"solver/*.py SHA-256 {digest} at the start (`solver_digest`)"
            + (f"; started from the {args.prolong_from} solution" if args.prolong_from else "")
            + f"; wake_spacing_growth {args.wake_growth or 1.0:g}",
            "",
            *rows,
            "",
            "CL, CD, CM include skin friction ('CD friction' is its part of CD); CM about c/4, "
            "nose up > 0. Experiment: Cook, McDonald & Firmin, AGARD AR-138 (1979), case 9, "
            "via the AFOSR-HTTM flow 8621 tape "
            "(its CN is listed as CL); x_shock is the first x > 0.2 where the upper-surface Cp "
            f"rises through Cp* = {critical_cp(MACH):.4f}, the same measure on the taps and on "
            "the solution; 'steepest rise' the mid point of the sample interval of largest "
            "dCp/dx on 0.2 < x < 0.9. 'drop' is log10 of the first over the last "
            "density-residual RMS, 'drop in last 1000' the same over the last 1000 "
            "iterations (near 0: a plateau).",
            "",
        ]
    )
    (HERE / f"rae2822_sa_{tag}.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
