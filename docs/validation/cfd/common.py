"""Shared helpers of the CFD validation scripts (run from the repository root)."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterable
from pathlib import Path

import h5py

from solver.runs import prolong, run_steady
from solver.stepper import CfdConfig

HERE = Path(__file__).resolve().parent
LEVELS = ("coarse", "medium", "fine")
MAX_ITER = {"coarse": 6000, "medium": 3000, "fine": 2000}  # grid sequencing from level to level


def scheme_suffix(scheme: str) -> str:
    """The file-name suffix of free_aileron.py's outputs for a time scheme: '' for bdf2."""
    return "" if scheme == "bdf2" else f"_{scheme}"


def free_run_file(mach: float, grid: str, scheme: str = "bdf2") -> Path:
    """free_aileron.py's result file of one Mach number."""
    return HERE / f"free_M{mach:.2f}_{grid}{scheme_suffix(scheme)}.h5"


def sequenced_steady(
    airfoil: str, mach: float, alpha_deg: float, levels: Iterable[str],
    output: Callable[[str], Path],
) -> dict[str, dict[str, float]]:  # fmt: skip
    """Steady Euler solutions on `levels` (coarsest first), each level started from the previous
    one's solution prolonged (grid sequencing), MAX_ITER[level] iterations or 10 orders, written
    to output(level): level -> `final_coefficients` plus the wall time wall_s."""
    rows: dict[str, dict[str, float]] = {}
    start = None
    for level in levels:
        out = output(level)
        cfg = CfdConfig(
            airfoil=airfoil, mach=mach, alpha_deg=alpha_deg, grid=level,
            steady_max_iter=MAX_ITER[level], steady_drop=10.0,
        )  # fmt: skip
        t0 = time.perf_counter()
        st = run_steady(cfg, out, initial_state=start, overwrite=True)
        start = prolong(st.q)
        rows[level] = final_coefficients(out) | {"wall_s": time.perf_counter() - t0}
        print(airfoil, mach, level, rows[level], flush=True)
    return rows


def final_coefficients(path: Path) -> dict[str, float]:
    """Root attributes CL, CD, CM, CMH of a results file, plus the steady residual drop."""
    with h5py.File(path, "r") as f:
        out = {k: float(f.attrs[k]) for k in ("CL", "CD", "CM", "CMH")}
        if "steady" in f:
            r = f["steady"]["residual"][...]
            out["iterations"] = len(r)
            out["drop_orders"] = math.log10(r[0] / r[-1])
        out["cells"] = json.loads(f.attrs["settings"])["grid_cells"]
    return out


def observed_order(coarse: float, medium: float, fine: float) -> tuple[float, float]:
    """Observed order p = log2((f_c - f_m) / (f_m - f_f)) and the Richardson extrapolation
    f_f + (f_f - f_m) / (2^p - 1) of three levels with refinement ratio 2 (NaN if not
    monotone)."""
    d1, d2 = coarse - medium, medium - fine
    if d1 == 0.0 or d2 == 0.0 or d1 * d2 < 0.0:
        return math.nan, math.nan
    p = math.log2(d1 / d2)
    return p, fine + (fine - medium) / (2.0**p - 1.0)
