"""Turbulent flat plate with SA: skin friction against the NASA TMR reference solutions.

Case (NASA Turbulence Modeling Resource, "2D Zero Pressure Gradient Flat Plate Verification
Case", https://turbmodels.larc.nasa.gov/flatplate.html): M = 0.2, Re = 5e6 per unit length,
T_inf = 300 K (540 R), adiabatic plate 0 <= x <= 2, symmetry plane ahead of it from
x = -1/3, far field at y = 1. TMR's SA results (CFL3D and FUN3D, SA with ft2, finest grid
545 x 385, https://turbmodels.larc.nasa.gov/flatplate_sa.html) give cf(x = 0.97) = 0.00271
(value read from that page; the stored copies reachable from here do not repeat the tables).

Our grid is our own Cartesian grid of the same domain (geometric clustering at the leading
edge and the wall, first cell 5e-6 so the cell-centre y+ ~ 0.5), plus a symmetry-plane
extension 2 < x <= 3 so that the characteristic outflow (which pulls boundary-layer velocity
toward the free stream at the boundary) sits behind the plate, not on it.
Also shown: the turbulent flat-plate correlation cf = 0.455 / ln^2(0.06 Re_x)
(White, Viscous Fluid Flow, 3rd ed., 2006, eq. 6-78).

Run from the repository root (about 3 min per level on one shared core):

    python docs/validation/rans/flat_plate_sa.py [--levels 1,2] [--iters 3000]

Writes flat_plate_sa.md (table), flat_plate_sa.png (cf(x) and residual history) and
flat_plate_sa.h5 (cf, y+, history per level, with provenance) next to this script.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import h5py
import numpy as np

from solver.fvgeometry import WALL, FvGeometry
from solver.grid import geometric_distribution
from solver.integrators import LuSgs, PseudoTimeSettings, density_rms
from solver.state import Nondim
from solver.viscous import ViscousResidual

HERE = Path(__file__).resolve().parent
MACH, REYNOLDS, T_INF = 0.2, 5e6, 300.0
TMR_CF_097 = 0.00271
X_UP, LENGTH, X_DOWN, HEIGHT = 1.0 / 3.0, 2.0, 1.0, 1.0


def white_cf(re_x: np.ndarray) -> np.ndarray:
    """Turbulent flat-plate correlation cf = 0.455 / ln^2(0.06 Re_x) (White 2006, eq. 6-78)."""
    return 0.455 / np.log(0.06 * re_x) ** 2


def plate_nodes(level: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodes (x, y) of level 1, 2, ... (cells double per direction per level) and the no-slip
    mask of the j = 0 faces (the plate)."""
    n_up, n_plate, n_down, nj = (8 * level, 48 * level, 8 * level, 48 * level)
    dx_le = 4e-3 / level
    xp = geometric_distribution(n_plate, dx_le, LENGTH)
    xu = -geometric_distribution(n_up, dx_le, X_UP)[::-1]
    dx_te = min(xp[-1] - xp[-2], 0.5 * X_DOWN / n_down)
    xd = LENGTH + geometric_distribution(n_down, dx_te, X_DOWN)
    xs = np.concatenate((xu[:-1], xp, xd[1:]))
    ys = geometric_distribution(nj, 5e-6, HEIGHT)
    x, y = np.meshgrid(xs, ys, indexing="ij")
    noslip = np.zeros(xs.size - 1, dtype=bool)
    noslip[n_up : n_up + n_plate] = True
    return np.ascontiguousarray(x), np.ascontiguousarray(y), noslip


def solve_plate(level: int, iters: int, cfl: float = 20.0) -> dict:
    """Steady SA solution of the plate on `level` by the line-implicit pseudo-time scheme."""
    x, y, noslip = plate_nodes(level)
    geo = FvGeometry.from_nodes(x, y, np.full(x.shape[0] - 1, WALL, dtype=np.int8))
    fs = Nondim(MACH, 0.0)
    op = ViscousResidual(
        geo.shape, fs.primitive(), mach=MACH, reynolds=REYNOLDS, t_inf=T_INF,
        turbulence="sa", noslip=noslip,
    )  # fmt: skip
    q = op.uniform_state(fs.conserved())
    lu = LuSgs(geo.shape, q.shape[2], omega=1.0, parallel=False, scheme="line")
    ramp = PseudoTimeSettings(cfl_start=1.0, cfl_max=cfl, cfl_growth=1.05)
    zero = np.zeros(geo.shape)
    res = np.zeros_like(q)
    history, history_plate = [], []
    end = int(np.nonzero(noslip)[0][-1]) + 1  # cells over the plate and ahead of it
    t0 = time.perf_counter()
    for it in range(iters):
        op(q, geo, res)
        history.append(density_rms(res, geo.vol))
        history_plate.append(density_rms(res[:end], geo.vol[:end]))
        lu.update(q, res, op.w, geo, ramp.cfl(it), zero, op.implicit_terms)
    seconds = time.perf_counter() - t0
    cf, yplus = op.wall_friction(geo, q)
    xc = geo.metrics.centre[:, 0, 0]
    i97 = int(np.argmin(np.abs(np.where(noslip, xc, np.inf) - 0.97)))
    # linear interpolation of cf to x = 0.97 between the two nearest plate faces
    j = i97 if xc[i97] <= 0.97 else i97 - 1
    cf97 = float(np.interp(0.97, xc[j : j + 2], cf[j : j + 2]))
    h = np.asarray(history)
    hp = np.asarray(history_plate)
    peak = int(np.argmax(h))
    return {
        "level": level, "cells": geo.shape, "x": xc[noslip], "cf": cf[noslip],
        "yplus": yplus[noslip], "history": h, "history_plate": hp, "cf097": cf97,
        "seconds": seconds, "drop_from_peak": math.log10(h[peak] / h[-1]),
        "drop_plate": math.log10(hp[int(np.argmax(hp))] / hp[-1]), "q": q, "geo": geo, "op": op,
    }  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", default="1,2")
    parser.add_argument("--iters", type=int, default=3000)
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from solver.provenance import write_provenance

    results = [solve_plate(int(v), args.iters) for v in args.levels.split(",")]
    rows = [
        "| level | cells | iterations | residual drop from peak: all / x <= 2 | cf(0.97) "
        "| vs TMR SA 0.00271 | max y+ | time s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        rows.append(
            f"| {r['level']} | {r['cells'][0]} x {r['cells'][1]} | {args.iters} | "
            f"{r['drop_from_peak']:.2f} / {r['drop_plate']:.2f} | {r['cf097']:.5f} | "
            f"{100 * (r['cf097'] / TMR_CF_097 - 1):+.1f} % | {np.max(r['yplus']):.2f} | "
            f"{r['seconds']:.0f} |"
        )
    re97 = REYNOLDS * 0.97
    text = "\n".join(
        [
            "# Turbulent flat plate, SA (NASA TMR ZPG flat plate, M 0.2, Re 5e6/m)",
            "",
            f"Command: `python {' '.join(sys.argv)}` (one shared core; see the docstring)",
            "",
            *rows,
            "",
            f"TMR SA reference cf(0.97) = {TMR_CF_097} (CFL3D/FUN3D, finest grid); White's "
            f"correlation gives {white_cf(np.array(re97)):.5f}.",
            "",
        ]
    )
    (HERE / "flat_plate_sa.md").write_text(text)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    for r in results:
        a1.plot(r["x"], r["cf"], label=f"SA, level {r['level']} {r['cells']}")
        a2.semilogy(r["history"], label=f"level {r['level']}, all cells")
        a2.semilogy(r["history_plate"], "--", label=f"level {r['level']}, x <= 2")
    xs = np.linspace(0.05, 2.0, 100)
    a1.plot(xs, white_cf(REYNOLDS * xs), "k--", label="White (2006) eq. 6-78")
    a1.plot([0.97], [TMR_CF_097], "ko", label="TMR SA, x = 0.97")
    a1.set(xlabel="x", ylabel="cf", ylim=(0.0, 0.006))
    a1.legend()
    a2.set(xlabel="iteration", ylabel="density residual RMS")
    a2.legend()
    fig.tight_layout()
    fig.savefig(HERE / "flat_plate_sa.png", dpi=120)
    with h5py.File(HERE / "flat_plate_sa.h5", "w") as f:
        write_provenance(f, {"mach": MACH, "reynolds": REYNOLDS, "t_inf": T_INF,
                             "iters": args.iters, "levels": args.levels})  # fmt: skip
        for r in results:
            g = f.create_group(f"level{r['level']}")
            for k in ("x", "cf", "yplus", "history", "history_plate"):
                g.create_dataset(k, data=r[k])
            g.attrs["cf097"] = r["cf097"]
    print(text)


if __name__ == "__main__":
    main()
