"""Free-aileron buzz with URANS-SA (issue 8, item 5) beside the Euler result of the same cases.

NACA 65(1)-213, alpha -1 deg, Re 20.7e6, I_H = 0.554 kg m^2 per m, k = 0 (eq. 4 of Zahn &
Breitsamter, Aerospace 2020, 7, 162): M 0.80 / 0.82 / 0.83 from delta_start 0 / 4 / 0 deg,
the paper's Table 1 reduced frequencies 0.67 / 0.76 / 0.79 (URANS-SA, Fluent, 1.25e6 cells).
Runs `solver.runs.run_free` with CfdConfig(model="rans-sa") on the requested RANS level, the
deflection range widened to 30 deg (the mesh deformation's limit) so a growing motion can reach
a limit cycle. Each case checkpoints every 50 steps and resumes from its checkpoint when the
script is run again (an interrupted campaign loses at most 50 steps).

Besides the measured reduced frequency, the table gives the quasi-steady one: the frequency of
the undamped oscillator I_H delta'' = q c^2 (dC_MH/d delta) delta whose aerodynamic spring
dC_MH/d delta is the least-squares slope of C_MH over delta of the same run,
k_qs = sqrt(-q c^2 dC_MH/d delta / I_H) c / U_inf; and the slope the paper's k implies,
dC_MH/d delta = -(k U / c)^2 I_H / (q c^2).

    python docs/validation/rans/rans_buzz.py [--grid coarse] [--t-end 0.3] [--subiter 20]
        [--mach 0.80,0.82,0.83] [--wake-growth 1.0] [--time-scheme bdf1]

writes rans_buzz_M*_<grid>.h5, rans_buzz_<grid>.png and rans_buzz_<grid>.md next to this file.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from tables import write_table

from solver.errors import DivergenceError
from solver.runs import dominant_reduced_frequency, read_history, run_free
from solver.stepper import CfdConfig

HERE = Path(__file__).resolve().parent
EULER = HERE.parent / "cfd"
CASES = ((0.80, 0.0, 0.67), (0.82, 4.0, 0.76), (0.83, 0.0, 0.79))
INERTIA = 0.554


def quasi_steady_k(h: dict[str, np.ndarray], q_inf: float, u_inf: float) -> tuple[float, float]:
    """(dC_MH/d delta per rad, k_qs) from the least-squares line C_MH = a + b delta."""
    slope = float(np.polyfit(h["delta"], h["CMH"], 1)[0])
    if slope >= 0.0:
        return slope, math.nan
    return slope, math.sqrt(-q_inf * slope / INERTIA) / u_inf


def euler_case(mach: float, grid: str) -> dict[str, float]:
    """The Euler result of docs/validation/cfd/free_aileron.json for this Mach number."""
    path = EULER / "free_aileron.json"
    if not path.is_file():
        return {}
    summary = json.loads(path.read_text())
    return summary["cases"].get(f"{mach:.2f}", {}) if summary.get("grid") == grid else {}


def tag(wake_growth: float = 1.0, subiter: int = 20, time_scheme: str = "bdf2") -> str:
    """File-name suffix of a non-default wake spacing growth, sub-iteration count and time
    scheme."""
    q = "" if wake_growth == 1.0 else f"_q{wake_growth:g}"
    q += "" if subiter == 20 else f"_sub{subiter}"
    return q + ("" if time_scheme == "bdf2" else f"_{time_scheme}")


def run_file(
    mach: float, grid: str, wake_growth: float = 1.0, subiter: int = 20,
    time_scheme: str = "bdf2",
) -> Path:  # fmt: skip
    """The result file of one case."""
    return HERE / f"rans_buzz_M{mach:.2f}_{grid}{tag(wake_growth, subiter, time_scheme)}.h5"


def run_case(mach: float, d0: float, args: argparse.Namespace) -> tuple[Path, str, float]:
    """Run (or resume) one case; returns its output, the stop reason and the wall time."""
    cfg = CfdConfig(
        airfoil="naca651213", mach=mach, alpha_deg=-1.0, grid=args.grid, model="rans-sa",
        delta_start=math.radians(d0), deflection_limit_deg=30.0, subiter_max=args.subiter,
        steady_max_iter=args.steady_iter, wake_spacing_growth=args.wake_growth,
        time_scheme=args.time_scheme,
    )  # fmt: skip
    out = run_file(mach, args.grid, args.wake_growth, args.subiter, args.time_scheme)
    ckpt = out.with_suffix(".checkpoint.h5")
    resume = ckpt if ckpt.is_file() else None
    t0 = time.perf_counter()
    stopped = ""
    try:
        run_free(
            cfg, inertia=INERTIA, stiffness=0.0, t_end=args.t_end, output=out,
            checkpoint_every=50, resume=resume, overwrite=True,
        )  # fmt: skip
    except DivergenceError as exc:  # e.g. |delta| reached the 30 deg range
        stopped = str(exc).split(";")[0]
    return out, stopped, time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", default="coarse")
    parser.add_argument("--t-end", type=float, default=0.3)
    parser.add_argument("--subiter", type=int, default=20)
    parser.add_argument("--steady-iter", type=int, default=1500)
    parser.add_argument("--mach", default="0.80,0.82,0.83", help="cases to run, comma list")
    parser.add_argument("--wake-growth", type=float, default=1.0, help="wake_spacing_growth")
    parser.add_argument("--time-scheme", default="bdf2", help="bdf2 or bdf1 (the paper's)")
    args = parser.parse_args()
    wanted = {round(float(m), 2) for m in args.mach.split(",")}
    cases = [c for c in CASES if round(c[0], 2) in wanted]
    cfg0 = CfdConfig(model="rans-sa")
    q_inf, u_inf = cfg0.freestream().q_inf, cfg0.u_inf
    rows = [
        "| M | delta_start | k paper | k RANS-SA | k Euler | k quasi-steady RANS | "
        "dCMH/ddelta RANS /rad | implied by paper k /rad | amplitude last half deg | "
        "mean deg | t reached s | sub-it. mean | drop mean | stopped | wall s |",
        "|" + "---|" * 15,
    ]
    fig, axes = plt.subplots(len(cases), 1, figsize=(8, 2.7 * len(cases)), sharex=True,
                             squeeze=False)  # fmt: skip
    for ax, (mach, d0, k_paper) in zip(axes[:, 0], cases, strict=True):
        out, stopped, seconds = run_case(mach, d0, args)
        h = read_history(out)
        half = h["t"] >= 0.5 * h["t"][-1]
        d = np.degrees(h["delta"][half])
        k = dominant_reduced_frequency(h["t"], h["delta"], u_inf)
        slope, k_qs = quasi_steady_k(h, q_inf, u_inf)
        implied = -((k_paper * u_inf) ** 2) * INERTIA / q_inf
        euler = euler_case(mach, args.grid)
        rows.append(
            f"| {mach:.2f} | {d0:g} | {k_paper} | {k:.3f} | {euler.get('k_euler', math.nan):.3f} "
            f"| {k_qs:.3f} | {slope:.4f} | {implied:.3f} | {0.5 * np.ptp(d):.2f} | "
            f"{d.mean():.2f} | {h['t'][-1]:.4f} | {h['subiterations'][1:].mean():.1f} | "
            f"{h['residual_drop'][1:].mean():.2f} | {stopped or '-'} | {seconds:.0f} |"
        )
        print(rows[-1], flush=True)
        ax.plot(h["t"], np.degrees(h["delta"]), label="RANS-SA")
        e_path = EULER / f"free_M{mach:.2f}_{args.grid}.h5"
        if e_path.is_file():
            he = read_history(e_path)
            ax.plot(he["t"], np.degrees(he["delta"]), "--", label="Euler")
        ax.set_ylabel("delta [deg]")
        ax.set_title(f"M {mach:.2f}, delta_start {d0:g} deg (paper k = {k_paper})", fontsize=9)
        ax.grid(True)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    suffix = tag(args.wake_growth, args.subiter, args.time_scheme)
    fig.suptitle(f"Free aileron, {args.grid} grid{suffix}, alpha -1 deg, I_H = 0.554, k = 0")
    fig.tight_layout()
    fig.savefig(HERE / f"rans_buzz_{args.grid}{suffix}.png", dpi=120)
    text = write_table(
        HERE / f"rans_buzz_{args.grid}{suffix}.md",
        f"Free-aileron buzz, URANS-SA vs Euler, {args.grid} grid",
        rows,
    )
    print(text)


if __name__ == "__main__":
    main()
