"""Validation of the co-simulation (issue 5). Outputs beside this script.

    python3 docs/validation/cosim/run_validation.py coupling   # ~30 s
    python3 docs/validation/cosim/run_validation.py cfd        # minutes (CFD, coarse grid)

coupling: hinge FMU + linear aerodynamics (C_MH = -a delta - b delta_dot, a = 0.05 /rad,
  b = 1e-4 s/rad, q = 47.5 kPa, I_H = 0.554) against the closed-form damped oscillator, max
  |delta error| on 0 <= t <= 0.2 s for h = 8e-4 .. 1e-4 s: Gauss-Seidel, Jacobi, iterated,
  each with the latest C_MH held over a step and with C_MH predicted at mid-step
  -> coupling_order.md, coupling_order.png.
cfd: the buzz loop at M 0.82, alpha -1 deg, delta_start 4 deg, h = 5e-4 s with the CFD FMU
  (Gauss-Seidel co-simulation, hinge exact for the held moment; latest and midpoint C_MH)
  against the solver's own monolithic free-aileron run (`CfdStepper.advance_free`: eq. 4 in
  BDF2, strongly coupled in the sub-iterations)
  -> cfd_vs_monolithic.md, cfd_vs_monolithic.png, cfd_vs_monolithic.h5.
"""

from __future__ import annotations

import math
import shlex
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from cosim.coupling.hinge_dynamics import damped_free_response

HERE = Path(__file__).resolve().parent
I_H, Q, A, B, D0 = 0.554, 47.5e3, 0.05, 1e-4, 0.07
COMMAND = shlex.join(["python3", *sys.argv])


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def coupling() -> None:
    from cosim.export.fmu_build import build_fmu
    from cosim.coupling.master import Connection, FmuSpec, MasterOptions, cosimulate

    steps = [8e-4, 4e-4, 2e-4, 1e-4]
    cases = {  # label: (scheme, iterate, hold of C_MH)
        "GS": ("gauss-seidel", False, "value"),
        "Jacobi": ("jacobi", False, "value"),
        "iterated": ("jacobi", True, "value"),
        "GS midpoint": ("gauss-seidel", False, "midpoint"),
        "Jacobi midpoint": ("jacobi", False, "midpoint"),
        "iterated midpoint": ("jacobi", True, "midpoint"),
    }
    errors: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        hinge = build_fmu("hinge", Path(tmp) / "h.fmu")
        aero = build_fmu("linear-aero", Path(tmp) / "a.fmu")
        fmus = [
            FmuSpec("hinge", hinge, {"delta_start": D0, "q_inf": Q, "I_H": I_H}),
            FmuSpec("aero", aero, {"a": A, "b": B}),
        ]
        for label, (scheme, iterate, hold) in cases.items():
            links = [
                Connection("hinge.delta", "aero.delta"),
                Connection("hinge.delta_dot", "aero.delta_dot"),
                Connection("aero.C_MH", "hinge.C_MH", hold=hold),
            ]
            errors[label] = []
            for h in steps:
                options = MasterOptions(t_end=0.2, step=h, scheme=scheme, iterate=iterate,
                                        tolerance=1e-13, max_iterations=50)
                r = cosimulate(fmus, links, options)
                exact = damped_free_response(r.time, D0, I_H, B * Q, A * Q)
                errors[label].append(float(np.max(np.abs(r["hinge.delta"] - exact))))
    lines = [
        "# Coupling error of the master: hinge FMU + linear aerodynamics vs closed form",
        "",
        f"Command: `{COMMAND}`",
        "",
        "Max |delta - delta_exact| (rad) on 0 <= t <= 0.2 s (delta_0 = 0.07 rad; damped "
        "oscillator f_d = 10.40 Hz, zeta = 0.065). Observed order p = log2(e(2h) / e(h)). "
        "GS = Gauss-Seidel [hinge, aero]; iterated = Jacobi sweeps to a 1e-13 change; "
        "midpoint = the hinge holds C_MH predicted at t_n + h/2 (`hold = \"midpoint\"`).",
        "",
        "| h (s) | " + " | ".join(cases) + " |",
        "| --- |" + " --- |" * len(cases),
    ]
    for i, h in enumerate(steps):
        cells = []
        for label in cases:
            e = errors[label]
            order = f" (p = {math.log2(e[i - 1] / e[i]):.2f})" if i else ""
            cells.append(f"{e[i]:.2e}{order}")
        lines.append(f"| {h:g} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "The hinge integrates eq. 4 exactly for the moment held over a step, so the whole "
        "error is the coupling's. Holding the latest C_MH (the default) is first order for "
        "every scheme; Jacobi lags one more step; iterating to convergence removes that lag "
        "(the converged fixed point does not depend on the sweep order). Holding C_MH "
        "predicted at mid-step is second order for Gauss-Seidel and the iterated coupling; "
        "it cannot mend the Jacobi lag.",
    ]
    (HERE / "coupling_order.md").write_text("\n".join(lines) + "\n")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.8), constrained_layout=True)
    for label, e in errors.items():
        ax.loglog(steps, e, "o-" if "midpoint" in label else "s--", label=label)
    for order, ref in ((1, errors["GS"][-1]), (2, errors["GS midpoint"][-1])):
        ax.loglog(steps, [ref * (h / steps[-1]) ** order for h in steps], "k:", lw=0.8)
    ax.set(xlabel="communication step h [s]", ylabel="max |delta error| [rad]",
           title="hinge + linear aero vs closed form (dotted: slopes 1, 2)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.savefig(HERE / "coupling_order.png", dpi=120)
    print((HERE / "coupling_order.md").read_text())


def cfd(t_end: float = 0.1) -> None:
    import h5py

    from cosim.coupling.buzz import run_buzz
    from cosim.export.fmu_build import build_fmu
    from solver.provenance import write_provenance
    from solver.aeroelastic import FreeAileron
    from solver.freestream import FreeStream
    from solver.stepper import CfdConfig, CfdStepper

    d0 = math.radians(4.0)
    runs, walls = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        cfd_fmu = build_fmu("cfd", Path(tmp) / "cfd.fmu")
        hinge = build_fmu("hinge", Path(tmp) / "hinge.fmu")
        for hold in ("value", "midpoint"):
            start = time.perf_counter()
            runs[hold] = run_buzz(cfd_fmu, mach=0.82, delta_start_deg=4.0, t_end=t_end,
                                  hinge_fmu=hinge, moment_hold=hold)
            walls[hold] = time.perf_counter() - start
    n = min(len(r.time) for r in runs.values())
    start = time.perf_counter()
    st = CfdStepper(CfdConfig(delta_start=d0))
    aileron = FreeAileron(inertia=I_H, stiffness=0.0, delta_start=d0,
                          q_inf=FreeStream(0.82).q_inf)
    mono_d, mono_c = [st.delta], [st.loads.CMH]
    for _ in range(n - 1):
        mono_c.append(st.advance_free(aileron).CMH)
        mono_d.append(st.delta)
    walls["monolithic"] = time.perf_counter() - start
    mono_d, mono_c = np.array(mono_d), np.array(mono_c)
    t = runs["value"].time[:n]
    swing = np.degrees(np.ptp(mono_d))
    with h5py.File(HERE / "cfd_vs_monolithic.h5", "w") as f:
        write_provenance(f, {"case": "M 0.82, alpha -1, delta_start 4 deg, coarse, Euler",
                             "t_end": t_end, "step": 5e-4,
                             "cosim": runs["value"].settings})
        f["time"] = t
        f["monolithic/delta"], f["monolithic/C_MH"] = mono_d, mono_c
        for hold, r in runs.items():
            f[f"cosim_{hold}/delta"] = r["hinge.delta"][:n]
            f[f"cosim_{hold}/C_MH"] = r["aero.C_MH"][:n]
    lines = [
        "# CFD FMU co-simulation vs the solver's monolithic free-aileron run",
        "",
        f"Command: `{COMMAND}`",
        "",
        "M 0.82, alpha -1 deg, delta_start 4 deg released at rest, I_H = 0.554, k = 0, "
        f"h = 5e-4 s, coarse grid, Euler, asked for t = 0 .. {t_end} s.",
        "",
    ]
    for hold, r in runs.items():
        lines.append(f"- co-simulation, C_MH hold {hold!r}: {r.status} after "
                     f"{len(r.time) - 1} steps (t = {r.time[-1]:.4g} s)"
                     f"{': ' + r.message if r.message else ''}")
    lines += [
        f"- the monolithic run is compared over the first {n - 1} steps; its delta swings "
        f"over {swing:.2f} deg.",
        "",
        "| co-simulation | max abs delta difference | max abs C_MH difference | wall |",
        "| --- | --- | --- | --- |",
    ]
    for hold, r in runs.items():
        dd = np.degrees(np.abs(r["hinge.delta"][:n] - mono_d)).max()
        dc = np.abs(r["aero.C_MH"][:n] - mono_c).max()
        lines.append(f"| hold {hold} | {dd:.3f} deg ({100 * dd / swing:.1f} % of the swing) "
                     f"| {dc:.2e} (range {np.ptp(mono_c):.2e}) | {walls[hold]:.0f} s |")
    lines += [
        f"| (monolithic run) | | | {walls['monolithic']:.0f} s |",
        "",
        "The co-simulation holds the moment over a step (exactly integrated), the monolithic "
        "run solves eq. 4 with BDF2 from a static past inside the sub-iterations; both "
        "converge to the same motion as h -> 0 (slow test `tests/test_fmu_cfd.py`). Holding "
        "the latest C_MH lags the moment by up to a step, which feeds energy into the "
        "oscillation; the midpoint hold is second order in the coupling.",
    ]
    (HERE / "cfd_vs_monolithic.md").write_text("\n".join(lines) + "\n")
    plt = _pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
    for hold, style in (("value", "-"), ("midpoint", ":")):
        r = runs[hold]
        axes[0].plot(t, np.degrees(r["hinge.delta"][:n]), style, label=f"CFD FMU, hold {hold}")
        axes[1].plot(t, r["aero.C_MH"][:n], style, label=f"CFD FMU, hold {hold}")
    axes[0].plot(t, np.degrees(mono_d), "--", label="monolithic free run")
    axes[1].plot(t, mono_c, "--", label="monolithic free run")
    axes[0].set(ylabel="delta [deg]")
    axes[1].set(xlabel="t [s]", ylabel="C_MH [-]")
    for ax in axes:
        ax.legend()
        ax.grid(alpha=0.3)
    fig.savefig(HERE / "cfd_vs_monolithic.png", dpi=120)
    print((HERE / "cfd_vs_monolithic.md").read_text())


if __name__ == "__main__":
    {"coupling": coupling, "cfd": cfd}[sys.argv[1]]()
