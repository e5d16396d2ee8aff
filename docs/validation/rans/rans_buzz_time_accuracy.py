"""Is the URANS-SA buzz time-accurate? Time-step and sub-iteration study (issue 8, item 3).

The dual-time sub-iterations of the buzz runs reduce the density residual by only 0.1-0.4
orders per step (docs/validation/rans/README.md, items 5 and 7). What matters to a user is
whether the aileron motion and the hinge moment change when the step is solved better or made
smaller. This script runs the free aileron at M 0.82, alpha -1 deg, delta_start 4 deg (I_H =
0.554 kg m^2 per m, k = 0; Zahn & Breitsamter, Aerospace 2020, 7, 162, Table 1) on the coarse
RANS grid with
  - the campaign's setting (dt = 5e-4 s, 20 sub-iterations),
  - twice the sub-iterations (40) at the same dt,
  - half the time step (2.5e-4 s, 20 sub-iterations),
  - four times the sub-iterations (80) at dt = 5e-4 s,
over the first three half-periods (t_end 0.125 s, the motion grows from 4 to ~12 deg), and
compares each with the first: the reduced frequency from the mean half-period between the
extrema of delta (`half_period_k`; the record is too short for the zero crossings of
`solver.runs.dominant_reduced_frequency`), the extrema, and the RMS difference of delta(t) and
C_MH(t) (interpolated onto the first run's times) relative to the first run's RMS. BDF2 is
second order in time: if the sub-iterations converge, the dt / dt/2 difference is three
quarters of the dt run's time-step error (Richardson).

    python docs/validation/rans/rans_buzz_time_accuracy.py [--t-end 0.125] [--wake-growth 1.3]

writes rans_buzz_time_<label>.h5 per run (resumable checkpoints), rans_buzz_time_accuracy.md
and .png next to this file.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from tables import write_table

from solver.errors import DivergenceError
from solver.runs import read_history, run_free
from solver.stepper import CfdConfig

HERE = Path(__file__).resolve().parent
INERTIA = 0.554
RUNS = (("dt5e-4_sub20", 5e-4, 20), ("dt5e-4_sub40", 5e-4, 40), ("dt2.5e-4_sub20", 2.5e-4, 20),
        ("dt5e-4_sub80", 5e-4, 80))  # fmt: skip


def run(label: str, dt: float, subiter: int, args: argparse.Namespace) -> tuple[Path, str]:
    """Run (or resume) one setting; returns the output path and the stop reason."""
    cfg = CfdConfig(
        airfoil="naca651213", mach=0.82, alpha_deg=-1.0, grid="coarse", model="rans-sa",
        delta_start=math.radians(4.0), deflection_limit_deg=30.0, dt=dt, subiter_max=subiter,
        steady_max_iter=1500, wake_spacing_growth=args.wake_growth,
    )  # fmt: skip
    out = HERE / f"rans_buzz_time_{label}_q{args.wake_growth:g}.h5"
    ckpt = out.with_suffix(".checkpoint.h5")
    stopped = ""
    try:
        run_free(
            cfg, inertia=INERTIA, stiffness=0.0, t_end=args.t_end, output=out,
            checkpoint_every=50, resume=ckpt if ckpt.is_file() else None, overwrite=True,
        )  # fmt: skip
    except DivergenceError as exc:
        stopped = str(exc).split(";")[0]
    return out, stopped


def extrema(t: np.ndarray, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and values (deg) of the local extrema of delta(t) after t = 0."""
    d = np.degrees(delta)
    idx = np.array([i for i in range(1, len(d) - 1) if (d[i] - d[i - 1]) * (d[i + 1] - d[i]) < 0])
    return t[idx], d[idx]


def half_period_k(t_ext: np.ndarray, u_inf: float) -> float:
    """k = 2 pi f c_ref / U_inf = pi c_ref / (T_half U_inf) from the mean time between
    successive extrema, the first half-period counted from the release at t = 0 (c_ref = 1 m)."""
    return math.pi / float(np.mean(np.diff(np.concatenate(([0.0], t_ext))))) / u_inf


def rel_rms(t_ref: np.ndarray, y_ref: np.ndarray, t: np.ndarray, y: np.ndarray) -> float:
    """RMS of y - y_ref on the common time span of both records, over the RMS of y_ref."""
    span = t_ref <= min(t_ref[-1], t[-1])
    diff = np.interp(t_ref[span], t, y) - y_ref[span]
    return float(np.sqrt(np.mean(diff**2)) / np.sqrt(np.mean(y_ref[span] ** 2)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=0.125)
    parser.add_argument("--wake-growth", type=float, default=1.3)
    args = parser.parse_args()
    u_inf = CfdConfig(model="rans-sa").u_inf
    rows = [
        "| run | dt s | sub-it. max | k | extrema deg | rms diff delta | rms diff C_MH | "
        "sub-it. drop mean | t reached s | stopped |",
        "|" + "---|" * 10,
    ]
    ref = None
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for label, dt, subiter in RUNS:
        out, stopped = run(label, dt, subiter, args)
        h = read_history(out)
        if ref is None:
            ref = h
        t_ext, d_ext = extrema(h["t"], h["delta"])
        k = half_period_k(t_ext, u_inf)
        pk = ", ".join(f"{p:.2f}" for p in d_ext)
        dd = rel_rms(ref["t"], ref["delta"], h["t"], h["delta"])
        dc = rel_rms(ref["t"], ref["CMH"], h["t"], h["CMH"])
        rows.append(
            f"| {label} | {dt:g} | {subiter} | {k:.4f} | {pk} | {dd:.4f} | {dc:.4f} | "
            f"{h['residual_drop'][1:].mean():.2f} | {h['t'][-1]:.4f} | {stopped or '-'} |"
        )
        print(rows[-1], flush=True)
        axes[0].plot(h["t"], np.degrees(h["delta"]), label=label)
        axes[1].plot(h["t"], h["CMH"], label=label)
    axes[0].set_ylabel("delta [deg]")
    axes[1].set_ylabel("C_MH")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True)
        ax.legend(fontsize=8)
    fig.suptitle(
        f"URANS-SA free aileron M 0.82, coarse grid, q = {args.wake_growth:g}: dt, sub-iterations"
    )
    fig.tight_layout()
    fig.savefig(HERE / "rans_buzz_time_accuracy.png", dpi=120)
    text = write_table(
        HERE / "rans_buzz_time_accuracy.md",
        "URANS-SA buzz, M 0.82, coarse grid: time-step and sub-iteration sensitivity",
        rows,
        "rms diff: RMS of (run - first run) over the first run's RMS, on the common time span.",
    )
    print(text)


if __name__ == "__main__":
    main()
