"""Forced harmonic Euler CFD about the free-aileron equilibrium: the reference for the ROM's
aerodynamic work per cycle W (issue 19, `rom.stability`).

NACA 65(1)-213, M 0.82, alpha -1 deg, coarse grid, dt 5e-4 s (the shipped ROM's own CFD
setup, `rom/data/cfd_aprbs_m082.h5`). Steps:

1. Equilibrium delta_0 where the steady C_MH(delta_0) = 0: steady solutions at two
   deflections and one secant step, then the steady solution at delta_0, kept as the start of
   every run (``equilibrium.h5`` with the steady C_MH values, ``equilibrium.checkpoint.h5``).
2. For each (k, A): delta(t_i) = delta_0 + A sin(omega t_i), omega = k U_inf / c, t_i = i dt,
   from that steady state for ``--periods`` periods (`CfdStepper.advance`), written to
   ``harmonic_k<k>_A<A>[_s<subiter>].h5``: group ``history`` (t s, delta rad, CMH, CL, CD, CM,
   subiterations, drop_orders per step), attributes k, amplitude (rad), delta_0 (rad),
   periods, subiter_max and the provenance (`solver.provenance.write_provenance`).

Resumable: a finished run is skipped; a run in progress checkpoints every 100 steps
(``<run>.checkpoint.h5``, with its history) and continues from there bit-identically. Every
file is written to a temporary name and renamed (os.replace).

    NUMBA_NUM_THREADS=1 python docs/validation/rom_stability/harmonic_cfd.py \
        [--k 0.3 0.45 0.6 0.8] [--amp 0.5 1 2 3 6] [--periods 4] [--subiter 30] \
        [--subiter-drop 3] [--limiter van_albada] [--out FOLDER]

The converged-sub-iteration campaign (converged/README.md) runs it with ``--limiter
van_albada_smooth --subiter 100 --out docs/validation/rom_stability/converged/harmonic``.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

import h5py
import numpy as np

from solver.provenance import write_provenance
from solver.stepper import CfdConfig, CfdStepper

HERE = Path(__file__).resolve().parent
OUT = HERE / "harmonic"
BASE = {"airfoil": "naca651213", "mach": 0.82, "alpha_deg": -1.0, "grid": "coarse", "dt": 5e-4}
KEYS = ("t", "delta", "CMH", "CL", "CD", "CM", "subiterations", "drop_orders")
CHECKPOINT_EVERY = 100


def _replace_h5(path: Path, write) -> None:
    """Write an HDF5 file through a temporary name, then os.replace it into place."""
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
    with h5py.File(tmp, "w") as f:
        write(f)
    os.replace(tmp, path)


def _steady_cmh(delta: float, numerics: dict) -> tuple[float, CfdStepper]:
    st = CfdStepper(CfdConfig(**BASE, **numerics, delta_start=delta))
    return st.loads.CMH, st


def equilibrium(
    out: Path, guesses_deg: tuple[float, float], numerics: dict
) -> tuple[float, dict]:
    """delta_0 (rad) with C_MH(delta_0) = 0 by one secant step between two steady solutions,
    and the steady state there (CfdStepper.get_state); cached in ``out``."""
    ckpt = out / "equilibrium.checkpoint.h5"
    if (out / "equilibrium.h5").is_file() and ckpt.is_file():
        st, _ = CfdStepper.load_checkpoint(ckpt)
        return st.delta, st.get_state()
    d = [math.radians(g) for g in guesses_deg]
    c = [_steady_cmh(x, numerics)[0] for x in d]
    d0 = d[1] - c[1] * (d[1] - d[0]) / (c[1] - c[0])
    c0, st = _steady_cmh(d0, numerics)
    print(f"steady C_MH {c} at {guesses_deg} deg -> delta_0 = {math.degrees(d0):.4f} deg, "
          f"C_MH(delta_0) = {c0:.3e}", flush=True)  # fmt: skip

    def write(f: h5py.File) -> None:
        f["delta"] = np.array([*d, d0])
        f["delta"].attrs["unit"] = "rad"
        f["CMH"] = np.array([*c, c0])
        f.attrs["delta_0"] = d0
        f.attrs["CMH_at_delta_0"] = c0
        f.attrs["slope_per_rad"] = (c[1] - c[0]) / (d[1] - d[0])
        write_provenance(f, {"cfd": CfdConfig(**BASE, **numerics, delta_start=d0).as_dict()})

    tmp = ckpt.with_name(f"{ckpt.name}.tmp{os.getpid()}")
    st.save_checkpoint(tmp)
    os.replace(tmp, ckpt)
    _replace_h5(out / "equilibrium.h5", write)
    return d0, st.get_state()


def run_name(k: float, amp_deg: float, subiter: int) -> str:
    tag = "" if subiter == 30 else f"_s{subiter}"
    return f"harmonic_k{k:.2f}_A{amp_deg:g}{tag}.h5"


def harmonic_run(
    out: Path, k: float, amp_deg: float, periods: float, numerics: dict, d0: float, start: dict
) -> None:
    """One forced harmonic run (module docstring, step 2), resumable. `numerics`: the
    CfdConfig limiter / subiter_max / subiter_drop of the campaign."""
    subiter = numerics["subiter_max"]
    path = out / run_name(k, amp_deg, subiter)
    if path.is_file():
        print(f"{path.name}: done", flush=True)
        return
    cfg = CfdConfig(**BASE, **numerics, delta_start=d0)
    omega = k * cfg.u_inf / 1.0
    amp = math.radians(amp_deg)
    n = round(periods * 2.0 * math.pi / omega / cfg.dt)
    ckpt = path.with_suffix(".checkpoint.h5")
    hist = {key: np.full(n + 1, np.nan) for key in KEYS}
    if ckpt.is_file():
        st, extra = CfdStepper.load_checkpoint(ckpt)
        for key in KEYS:
            hist[key][: st.step_count + 1] = extra[key][: st.step_count + 1]
        wall = float(extra["wall_s"])
    else:
        st = CfdStepper(cfg, steady=False)
        st.set_state(start)
        hist["subiterations"][0] = hist["drop_orders"][0] = 0.0
        loads = st.loads
        first = (0.0, st.delta, loads.CMH, loads.CL, loads.CD, loads.CM)
        for key, v in zip(("t", "delta", "CMH", "CL", "CD", "CM"), first, strict=True):
            hist[key][0] = v
        wall = 0.0
    t0 = time.perf_counter()
    for i in range(st.step_count + 1, n + 1):
        st.advance(d0 + amp * math.sin(omega * i * cfg.dt))
        info = st.last_step
        row = (st.t, st.delta, st.loads.CMH, st.loads.CL, st.loads.CD, st.loads.CM,
               info.subiterations, info.drop_orders)  # fmt: skip
        for key, v in zip(KEYS, row, strict=True):
            hist[key][i] = v
        if i % CHECKPOINT_EVERY == 0 and i < n:
            tmp = ckpt.with_name(f"{ckpt.name}.tmp{os.getpid()}")
            st.save_checkpoint(tmp, {**hist, "wall_s": wall + time.perf_counter() - t0})
            os.replace(tmp, ckpt)
    wall += time.perf_counter() - t0

    def write(f: h5py.File) -> None:
        g = f.create_group("history")
        for key in KEYS:
            g[key] = hist[key]
        g["t"].attrs["unit"] = "s"
        g["delta"].attrs["unit"] = "rad"
        attrs = dict(k=k, amplitude=amp, delta_0=d0, periods=periods, subiter_max=subiter)
        attrs.update(wall_s=wall, u_inf=cfg.u_inf, c_ref=1.0)
        f.attrs.update(attrs)
        write_provenance(f, {"cfd": cfg.as_dict(), "motion": {"kind": "harmonic", **attrs}})

    _replace_h5(path, write)
    ckpt.unlink(missing_ok=True)
    print(f"{path.name}: {n} steps, {wall:.0f} s ({wall / n:.3f} s/step), median drop "
          f"{np.median(hist['drop_orders'][1:]):.2f} orders", flush=True)  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--k", type=float, nargs="+", default=[0.45, 0.6, 0.3, 0.8])
    parser.add_argument("--amp", type=float, nargs="+", default=[1.0, 3.0, 0.5, 6.0, 2.0],
                        help="amplitudes, deg")  # fmt: skip
    parser.add_argument("--periods", type=float, default=4.0)
    parser.add_argument("--subiter", type=int, default=30, help="sub-iterations per step, max")
    parser.add_argument("--subiter-drop", type=float, default=3.0,
                        help="orders of drop that end the sub-iterations")  # fmt: skip
    parser.add_argument("--limiter", default="van_albada", help="MUSCL limiter")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    numerics = {"limiter": args.limiter, "subiter_max": args.subiter,
                "subiter_drop": args.subiter_drop}  # fmt: skip
    d0, start = equilibrium(args.out, (1.3, 1.4), numerics)
    for amp in args.amp:
        for k in args.k:
            harmonic_run(args.out, k, amp, args.periods, numerics, d0, start)


if __name__ == "__main__":
    main()
