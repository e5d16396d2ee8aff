"""Dual-time sub-iterations by FAS multigrid against today's single-grid LU-SGS (issue 16):
one forced buzz period of bench_buzz_period.py (NACA 65(1)-213, M 0.82, alpha -1 deg,
delta -12/+9 deg at k = 0.76, 61 steps of Delta tau = 0.135), on one grid level, one thread.

    python benchmarks/bench_multigrid_dual.py [--grid medium] [--mg-cycles 20] \
        [--limiter van_albada] [--reference-subiter 80] [--reference-drop 3]

All variants start from one steady state (multigrid, 300 cycles): single grid with 30
sub-iterations (today's default) and 80 (the converged-sub-iteration reference), and 4-level
multigrid with --mg-cycles cycles per step (stop at 3 orders as the others). Per variant: CPU
and wall time, residual drop per step (mean, least, share of steps with >= 2 orders), and the
hinge moment's response (first harmonic at the forcing frequency by least squares: amplitude
and phase; peak to peak) with its difference to the 80-sub-iteration reference. Writes
benchmarks/results/bench_multigrid_dual_<grid>.json (``_<grid>_<limiter>.json`` for another
limiter than van_albada; with van_albada_smooth the sub-iterations converge, so the reference
can take more: ``--reference-subiter 300 --reference-drop 6``). The cores are shared with
other jobs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

import numpy as np

from solver.motion import Harmonic
from solver.stepper import CfdConfig, CfdStepper

RESULTS = Path(__file__).resolve().parent / "results"


def harmonic(t: np.ndarray, y: np.ndarray, omega: float) -> tuple[float, float]:
    """Amplitude and phase (rad) of the first harmonic a cos(omega t) + b sin(omega t) of y
    (with a mean) by least squares."""
    a = np.column_stack((np.ones_like(t), np.cos(omega * t), np.sin(omega * t)))
    c = np.linalg.lstsq(a, y, rcond=None)[0]
    return float(math.hypot(c[1], c[2])), float(math.atan2(c[2], c[1]))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--grid", default="medium")
    parser.add_argument("--mg-cycles", type=int, default=20)
    parser.add_argument("--limiter", default="van_albada")
    parser.add_argument("--reference-subiter", type=int, default=80)
    parser.add_argument("--reference-drop", type=float, default=3.0)
    args = parser.parse_args()
    lim = {"limiter": args.limiter}
    base = CfdConfig(grid=args.grid, steady_max_iter=300, multigrid_levels=4, **lim)
    motion = Harmonic.from_min_max(math.radians(-12), math.radians(9), 0.76, base.u_inf)
    n_steps = round(motion.period / base.dt)
    start = CfdStepper(base)
    state0 = start.get_state()
    variants = {
        "lusgs_30": CfdConfig(grid=args.grid, steady_max_iter=300, subiter_max=30, **lim),
        "reference": CfdConfig(
            grid=args.grid, steady_max_iter=300, subiter_max=args.reference_subiter,
            subiter_drop=args.reference_drop, **lim,
        ),
        f"multigrid_{args.mg_cycles}": CfdConfig(
            grid=args.grid, steady_max_iter=300, multigrid_levels=4, subiter_max=args.mg_cycles,
            **lim,
        ),
    }  # fmt: skip
    out: dict = {
        "grid": args.grid, "limiter": args.limiter, "steps": n_steps,
        "reference_settings": f"{args.reference_subiter} LU-SGS sub-iterations, stop at "
                     f"{args.reference_drop:g} orders",
        "steady_start_drop": start.steady_result.drop_orders,
        "load_average_before": os.getloadavg(),
    }  # fmt: skip
    omega = 2.0 * math.pi / motion.period
    for name, cfg in variants.items():
        st = CfdStepper(cfg, steady=False)
        st.set_state(state0)
        t, cmh, drops, subs = [], [], [], []
        t0, c0 = time.perf_counter(), time.process_time()
        for n in range(1, n_steps + 1):
            st.advance(float(motion.delta(n * cfg.dt)))
            t.append(st.t)
            cmh.append(st.loads.CMH)
            drops.append(st.last_step.drop_orders)
            subs.append(st.last_step.subiterations)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        amp, phase = harmonic(np.array(t), np.array(cmh), omega)
        out[name] = {
            "wall_s": wall, "cpu_s": cpu, "subiterations_mean": float(np.mean(subs)),
            "drop_mean": float(np.mean(drops)), "drop_min": float(np.min(drops)),
            "share_steps_drop_ge_2": float(np.mean(np.array(drops) >= 2.0)),
            "cmh_first_harmonic_amplitude": amp, "cmh_first_harmonic_phase_rad": phase,
            "cmh_peak_to_peak": float(np.ptp(cmh)), "cmh": cmh,
        }  # fmt: skip
        print(name, {k: v for k, v in out[name].items() if k != "cmh"}, flush=True)
    ref = out["reference"]
    for name in variants:
        v = out[name]
        v["amplitude_vs_reference"] = (
            v["cmh_first_harmonic_amplitude"] / (ref["cmh_first_harmonic_amplitude"]) - 1.0
        )
        v["phase_vs_reference_rad"] = (
            v["cmh_first_harmonic_phase_rad"] - (ref["cmh_first_harmonic_phase_rad"])
        )
        v["peak_to_peak_vs_reference"] = v["cmh_peak_to_peak"] / ref["cmh_peak_to_peak"] - 1.0
        v["cmh_max_abs_difference_vs_reference"] = float(
            np.max(np.abs(np.array(v["cmh"]) - np.array(ref["cmh"])))
        )
    out["load_average_after"] = os.getloadavg()
    out["note"] = (
        "2 cores shared with three other engineers' jobs; nice 10, NUMBA_NUM_THREADS=1: wall "
        "times are not idle-machine figures"
    )
    summary = {
        k: {m: v for m, v in out[k].items() if m != "cmh"} if isinstance(out[k], dict) else out[k]
        for k in out
    }
    print(json.dumps(summary, indent=2))
    RESULTS.mkdir(exist_ok=True)
    tag = "" if args.limiter == "van_albada" else f"_{args.limiter}"
    path = RESULTS / f"bench_multigrid_dual_{args.grid}{tag}.json"
    path.write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
