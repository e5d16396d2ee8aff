"""Forced-motion Euler CFD with training signals designed for the buzz case (issue 19).

Same setup as the harmonic reference (`harmonic_cfd.py`: NACA 65(1)-213, M 0.82, alpha -1 deg,
coarse grid, dt 5e-4 s), every signal about the free-aileron equilibrium delta_0 (read from
``harmonic/equilibrium.h5``), starting with ``START_HOLD`` steps at delta_0 (the steady start):

* ``aprbs_d0``: APRBS (`rom.aprbs`) with levels delta_0 +- 6 deg and holds 26..206 steps
  (T_B/4 .. 2 T_B of the period T_B = 103 steps at k = 0.45, our Euler buzz), rate limited to
  1 deg per step;
* ``chirp``: four linear chirps in k from 0.2 to 1.0 (phase continuous), each
  ``n / 4`` steps, amplitudes 0.5, 1, 3, 6 deg (the amplitude ramped linearly between them over
  the first 10 % of each chirp, so delta is continuous);
* ``chirp6``: the same with six chirps of amplitudes 0.5, 1, 2, 3, 4, 6 deg (run with
  ``--steps 6000``: 1000 steps per chirp, as ``chirp`` at 4000);
* ``chirp8p``: eight chirps of amplitudes 0.5, 1, 2, 2.5, 3, 3.5, 4, 6 deg with the period
  linear in time (`rom.signals.chirp_signal`, ``sweep="period"``: as many cycles in k 0.2-0.4
  as in 0.4-0.8, where the linear sweep starves the slow end) and more amplitudes beside the
  W = 0 line at 3 deg (run with ``--steps 8000``); ``chirp8l`` the same with k exponential in
  time (``sweep="log"``: as many cycles per unit of k at both ends); ``chirp10l`` the log
  sweep with two more large-amplitude parts (5 and 6 deg; run with ``--steps 10000``);
* ``holds10``: steady holds at ten offsets from delta_0 (+-0.75, +-1.5, +-2.5, +-3.25, +-4 deg,
  in the order of ``HOLD_LEVELS``), ``(n - START_HOLD) / 10`` steps each, reached at 1 deg
  per step: the static C_MH away from delta_0, which the chirps never hold (a release from
  4 deg starts there; run with ``--steps 4060``: 400 steps per level;
  `rom.signals.holds_signal`, ``buzzsim signal holds``); ``holds6`` the six large offsets only
  (+-2.5, +-4, +-3.25 deg; ``--steps 2460``);
* ``aprbs_chirp``: the sum of an APRBS of levels +-2 deg (holds 26..206) and a chirp of 2 deg
  in k 0.2..1.0 repeated four times.

Each run is `solver.runs.run_forced` with a `solver.motion.Table` (linear) of the signal:
results file ``train_<name>.h5`` (history, provenance; written through a temporary file), a
checkpoint every 100 steps, resumed by the same command; a finished file is skipped.

    NUMBA_NUM_THREADS=1 python docs/validation/rom_stability/training_cfd.py chirp aprbs_d0 \
        [--steps 4000] [--folder FOLDER] [--limiter van_albada] [--subiter 30] \
        [--subiter-drop 3]

``--folder``: the campaign folder whose ``harmonic/equilibrium.h5`` gives delta_0 and whose
``training/`` gets the runs (default: this folder; the converged-sub-iteration campaign of
converged/README.md uses ``converged`` with ``--limiter van_albada_smooth --subiter 100``).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import h5py
import numpy as np

from rom import aprbs
from rom.signals import chirp_signal, holds_signal, rate_limited
from solver.motion import Table
from solver.runs import run_forced
from solver.stepper import CfdConfig

HERE = Path(__file__).resolve().parent
BASE = {"airfoil": "naca651213", "mach": 0.82, "alpha_deg": -1.0, "grid": "coarse", "dt": 5e-4}
START_HOLD = 60
HOLDS = (26, 206)
U_INF, DT = 270.0, 5e-4
HOLD_LEVELS = {
    "holds10": (2.5, -2.5, 1.5, -1.5, 4.0, -4.0, 0.75, -0.75, 3.25, -3.25),
    "holds6": (2.5, -2.5, 4.0, -4.0, 3.25, -3.25),
}
CHIRP_AMPLITUDES = {"chirp": (0.5, 1.0, 3.0, 6.0), "chirp6": (0.5, 1.0, 2.0, 3.0, 4.0, 6.0)}


def _chirp(n: int, k0: float, k1: float, repeats: int) -> np.ndarray:
    """sin(phase) of `repeats` linear sweeps of k from k0 to k1 over n samples, phase
    continuous (phase = cumulative sum of omega dt)."""
    seg = np.linspace(0.0, 1.0, n // repeats, endpoint=False)
    k = np.tile(k0 + (k1 - k0) * seg, repeats)
    k = np.concatenate((k, np.full(n - k.size, k1)))
    phase = np.concatenate(([0.0], np.cumsum(k * U_INF * DT)[:-1]))
    return np.sin(phase)


def signal(name: str, n_steps: int, seed: int = 19) -> np.ndarray:
    """The deflection offsets from delta_0 in degrees at t_i = i dt, i = 0..n_steps."""
    n = n_steps + 1 - START_HOLD
    if name == "aprbs_d0":
        body = rate_limited(aprbs(n, -6.0, 6.0, *HOLDS, seed=seed), 1.0)
    elif name in CHIRP_AMPLITUDES:
        amps = CHIRP_AMPLITUDES[name]
        part = n // len(amps)
        env = np.empty(n)
        for j, a in enumerate(amps):
            stop = n if j == len(amps) - 1 else (j + 1) * part
            env[j * part : stop] = a
            ramp = part // 10
            if j:
                env[j * part : j * part + ramp] = np.linspace(amps[j - 1], a, ramp)
        body = env * _chirp(n, 0.2, 1.0, len(amps))
    elif name in ("chirp8p", "chirp8l", "chirp10l"):
        amps = (0.5, 1.0, 2.0, 2.5, 3.0, 3.5, 4.0, 6.0)
        if name == "chirp10l":  # more of the large amplitudes (W > 0 there)
            amps = (0.5, 1.0, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 6.0)
        sweep = "period" if name == "chirp8p" else "log"
        rad = chirp_signal(n_steps, amplitudes_deg=amps, start_hold=START_HOLD, sweep=sweep)
        return np.degrees(rad)
    elif name in HOLD_LEVELS:
        rad = holds_signal(n_steps, offsets_deg=HOLD_LEVELS[name], start_hold=START_HOLD)
        return np.degrees(rad)
    elif name == "aprbs_chirp":
        steps = rate_limited(aprbs(n, -2.0, 2.0, *HOLDS, seed=seed), 1.0)
        body = steps + 2.0 * _chirp(n, 0.2, 1.0, 4)
    else:
        raise SystemExit(
            f"unknown signal {name!r}: aprbs_d0, chirp, chirp6, chirp8p, chirp8l, chirp10l, "
            "holds10, holds6, aprbs_chirp"
        )
    return np.concatenate((np.zeros(START_HOLD), body))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="+")
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--folder", type=Path, default=HERE)
    parser.add_argument("--limiter", default="van_albada", help="MUSCL limiter")
    parser.add_argument("--subiter", type=int, default=30, help="sub-iterations per step, max")
    parser.add_argument("--subiter-drop", type=float, default=3.0,
                        help="orders of drop that end the sub-iterations")  # fmt: skip
    args = parser.parse_args()
    numerics = {"limiter": args.limiter, "subiter_max": args.subiter,
                "subiter_drop": args.subiter_drop}  # fmt: skip
    with h5py.File(args.folder / "harmonic" / "equilibrium.h5", "r") as f:
        d0 = float(f.attrs["delta_0"])
    out_dir = args.folder / "training"
    out_dir.mkdir(exist_ok=True)
    for name in args.names:
        out = out_dir / f"train_{name}.h5"
        if out.is_file():
            print(f"{out.name}: done", flush=True)
            continue
        delta = d0 + np.radians(signal(name, args.steps))
        t = DT * np.arange(delta.size)
        ckpt = out.with_suffix(".checkpoint.h5")
        print(f"{out.name}: delta {math.degrees(delta.min()):.2f}..{math.degrees(delta.max()):.2f}"
              f" deg, {args.steps} steps", flush=True)  # fmt: skip
        run_forced(
            CfdConfig(**BASE, **numerics), Table(t, delta), args.steps * DT, out, checkpoint=ckpt,
            resume=ckpt if ckpt.is_file() else None,
        )  # fmt: skip
        ckpt.unlink(missing_ok=True)
        print(f"{out.name}: written", flush=True)


if __name__ == "__main__":
    main()
