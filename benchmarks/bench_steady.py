"""Steady NACA 0012, M 0.80, alpha 1.25 deg (Euler): wall time and iterations to a 10-order
density-residual drop (LU-SGS, van Albada MUSCL), on one grid level.

    python benchmarks/bench_steady.py [--grid medium] [--max-iter 20000] [--implicit lusgs]
    python benchmarks/bench_steady.py --compare [--grid medium] [--repeats 3]

Prints and writes benchmarks/results/bench_steady_<grid>.json (iterations, wall and CPU time,
orders reached, iterations to 4/6/8/10 orders, final coefficients). The cores are shared with
other jobs: wall time is noisy, CPU time less so.

--compare (issue 16): today's LU-SGS (--max-iter iterations, default 600) and the FAS
multigrid of `solver.multigrid` (--mg-levels levels, --mg-cycles V cycles, default 4 / 300)
on the same case in one run, each --repeats times; medians of wall and CPU time, orders
reached, CL and its error against the fine-grid reference 0.3513, or the divergence; writes
benchmarks/results/bench_steady_multigrid.json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time
from pathlib import Path

from solver.errors import DivergenceError
from solver.stepper import CfdConfig, CfdStepper

RESULTS = Path(__file__).resolve().parent / "results"
CL_FINE = 0.3513  # fine-grid reference (README CFD table, Vassberg & Jameson 2010)


def _one(cfg: CfdConfig) -> dict:
    """Wall/CPU time, orders, CL of one steady solve (or where it diverged), and the first
    iteration from which CL stays within 0.5 % of CL_FINE, with the wall time to it."""
    t0, c0 = time.perf_counter(), time.process_time()
    st = CfdStepper(cfg, steady=False)
    hist: list[float] = []
    cls: list[float] = []
    times: list[float] = []

    def record(_it: int, r: float) -> None:
        hist.append(r)
        cls.append(st._loads().CL)
        times.append(time.perf_counter() - t0)

    try:
        st.solve_steady(callback=record)
        diverged = None
    except DivergenceError as exc:
        diverged = str(exc)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    cl = st.loads.CL if diverged is None else float("nan")
    reached = {
        str(o): next((k for k, r in enumerate(hist) if r <= hist[0] * 10.0**-o), None)
        for o in (2, 4, 6, 8)
    }
    within = [abs(c / CL_FINE - 1.0) <= 0.005 for c in cls]
    stays = next((k for k in range(len(within)) if all(within[k:])), None)
    return {
        "iterations": len(hist), "wall_s": wall, "cpu_s": cpu,
        "drop_orders": math.log10(hist[0] / min(hist)) if hist else 0.0,
        "final_drop_orders": math.log10(hist[0] / hist[-1]) if hist else 0.0,
        "iterations_to_orders": reached, "CL": cl, "CL_error_vs_fine": cl / CL_FINE - 1.0,
        "CL_within_0.5pct_from_iteration": stays,
        "wall_s_to_CL_within_0.5pct": None if stays is None else times[stays],
        "CL_every_50": cls[::50], "diverged": diverged,
    }  # fmt: skip


def compare(args: argparse.Namespace) -> None:
    """Today's LU-SGS and the FAS multigrid side by side (module docstring)."""
    base = {"airfoil": "naca0012", "mach": 0.8, "alpha_deg": 1.25, "grid": args.grid,
            "steady_drop": 8.0}  # fmt: skip
    cases = {
        "lusgs": CfdConfig(**base, steady_max_iter=args.max_iter or 600),
        "multigrid": CfdConfig(
            **base, steady_max_iter=args.mg_cycles, multigrid_levels=args.mg_levels
        ),
    }
    CfdStepper(CfdConfig(airfoil="naca0012", grid="coarse", steady_max_iter=2))  # compile
    CfdStepper(CfdConfig(airfoil="naca0012", grid="coarse", steady_max_iter=2, multigrid_levels=2))
    out: dict = {"grid": args.grid, "repeats": args.repeats, "load_average_before": os.getloadavg()}
    for name, cfg in cases.items():
        runs = [_one(cfg) for _ in range(args.repeats)]
        out[name] = {
            "settings": {"iterations_or_cycles": cfg.steady_max_iter,
                         "multigrid_levels": cfg.multigrid_levels},
            "median_wall_s": statistics.median(r["wall_s"] for r in runs),
            "median_cpu_s": statistics.median(r["cpu_s"] for r in runs),
            "runs": runs,
        }  # fmt: skip
    out["cpu_ratio_multigrid_over_lusgs"] = (
        out["multigrid"]["median_cpu_s"] / out["lusgs"]["median_cpu_s"]
    )
    out["load_average_after"] = os.getloadavg()
    out["note"] = (
        "2 cores shared with three other engineers' jobs (one long CFD campaign); this run at "
        "nice 10, NUMBA_NUM_THREADS=1: wall times are not idle-machine figures, CPU time less noisy"
    )
    print(json.dumps(out, indent=2))
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "bench_steady_multigrid.json").write_text(json.dumps(out, indent=2))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--grid", default="medium")
    parser.add_argument("--max-iter", type=int, default=None)
    parser.add_argument("--implicit", default="lusgs")
    parser.add_argument("--compare", action="store_true")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--mg-levels", type=int, default=4)
    parser.add_argument("--mg-cycles", type=int, default=300)
    args = parser.parse_args()
    if args.compare:
        compare(args)
        return
    args.max_iter = args.max_iter or 20000
    cfg = CfdConfig(
        airfoil="naca0012", mach=0.8, alpha_deg=1.25, grid=args.grid,
        steady_max_iter=args.max_iter, steady_drop=10.0, implicit=args.implicit,
    )  # fmt: skip
    CfdStepper(CfdConfig(airfoil="naca0012", grid="coarse", steady_max_iter=2))  # compile
    t0, c0 = time.perf_counter(), time.process_time()
    st = CfdStepper(cfg)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    hist = st.steady_result.history
    reached = {}
    for orders in (4, 6, 8, 10):
        it = next((k for k, r in enumerate(hist) if r <= hist[0] * 10.0**-orders), None)
        reached[str(orders)] = it
    out = {
        "grid": args.grid,
        "cells": st.geo.vol.size,
        "implicit": args.implicit,
        "iterations": len(hist),
        "drop_orders": math.log10(hist[0] / hist[-1]),
        "iterations_to_orders": reached,
        "wall_s": wall,
        "cpu_s": cpu,
        "loads": {"CL": st.loads.CL, "CD": st.loads.CD, "CM": st.loads.CM},
        "load_average_1min": os.getloadavg()[0],
        "note": "cores shared with other jobs during the run (wall time noisy)",
    }
    print(json.dumps(out, indent=2))
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / f"bench_steady_{args.grid}.json").write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
