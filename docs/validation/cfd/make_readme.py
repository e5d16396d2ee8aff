"""Collect the JSON outputs of the CFD validation scripts into README.md (tables + commands).

python docs/validation/cfd/make_readme.py
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))

from common import HERE, LEVELS, free_run_file, scheme_suffix

from solver.runs import dominant_reduced_frequency, read_history


def load(name: str) -> dict | None:
    path = HERE / name
    return json.loads(path.read_text()) if path.exists() else None


def fmt(x: float | None, spec: str = ".5f") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return format(x, spec)


def naca0012_section() -> list[str]:
    lines = [
        "## NACA 0012, inviscid (Euler)",
        "",
        "Reference: Vassberg & Jameson, *In pursuit of grid convergence for two-dimensional "
        "Euler solutions*, J. Aircraft 47(4), 2010 (grid-converged values). CM about c/4, "
        "nose-up > 0. Far field at 20 chords with the compressible point-vortex correction; "
        "grid sequencing coarse -> medium -> fine (injection).",
        "",
        "| case | level | cells | CL | CD | CM | iterations | residual drop (orders) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for mach in ("0.80", "0.50"):
        data = load(f"naca0012_euler_M{mach}.json")
        if data is None:
            lines.append(f"| M {mach} | (not run) | | | | | | |")
            continue
        entry = data[mach]
        for level in LEVELS:
            row = entry["levels"].get(level)
            if row is None:
                continue
            cells = row["cells"][0] * row["cells"][1]
            lines.append(
                f"| M {mach}, a 1.25 | {level} | {cells} | {fmt(row['CL'], '.4f')} | "
                f"{fmt(row['CD'], '.5f')} | {fmt(row['CM'], '.4f')} | {row['iterations']} | "
                f"{row['drop_orders']:.1f} |"
            )
        ref = entry["reference"]
        lines.append(
            f"| M {mach}, a 1.25 | Richardson extrapolation | | "
            f"{fmt(entry.get('extrapolated_CL'), '.4f')} | "
            f"{fmt(entry.get('extrapolated_CD'), '.5f')} | "
            f"{fmt(entry.get('extrapolated_CM'), '.4f')} | | |"
        )
        lines.append(
            f"| M {mach}, a 1.25 | observed order p | | {fmt(entry.get('order_CL'), '.2f')} | "
            f"{fmt(entry.get('order_CD'), '.2f')} | {fmt(entry.get('order_CM'), '.2f')} | | |"
        )
        lines.append(
            f"| M {mach}, a 1.25 | **Vassberg & Jameson 2010** | | {ref.get('CL', '-')} | "
            f"{ref.get('CD', '-')} | {ref.get('CM', '-')} | | |"
        )
    lines += [
        "",
        "Commands: `python docs/validation/cfd/naca0012_euler.py --mach 0.8` and "
        "`... --mach 0.5` (outputs `naca0012_M*_<level>.h5`, `naca0012_euler_M*.json`).",
        "",
    ]
    return lines


def cmh_section() -> list[str]:
    data = load("naca651213_cmh_grids.json")
    lines = ["## NACA 65(1)-213, M 0.80, alpha 0, delta 0: C_MH on three grids", ""]
    if data is None:
        return [*lines, "(not run)", ""]
    lines += ["| level | cells | C_MH | CL | iterations | drop |", "|---|---|---|---|---|---|"]
    for level in LEVELS:
        row = data["levels"].get(level)
        if row is None:
            continue
        cells = row["cells"][0] * row["cells"][1]
        lines.append(
            f"| {level} | {cells} | {row['CMH']:.6f} | {row['CL']:.4f} | {row['iterations']} | "
            f"{row['drop_orders']:.1f} |"
        )
    lines += [
        "",
        f"Observed order {fmt(data.get('order_CMH'), '.2f')}, extrapolated C_MH "
        f"{fmt(data.get('extrapolated_CMH'), '.6f')}; relative change medium -> fine "
        f"{100 * data['relative_change_medium_fine']:.2f} % (the paper's URANS study: 0.65 % "
        "between its two finest grids).",
        "",
        "Command: `python docs/validation/cfd/naca651213_cmh_grids.py`.",
        "",
    ]
    return lines


def cycle_work(k: float) -> float:
    """Closed integral of C_MH d(delta) over the last period of forced_k<k>.h5 (trapezoids)."""
    h = read_history(HERE / f"forced_k{k:.2f}.h5")
    period = 2.0 * math.pi / (k * 270.0)
    sel = h["t"] >= h["t"][-1] - period - 1e-12
    d, c = h["delta"][sel], h["CMH"][sel]
    return float(np.sum(0.5 * (c[1:] + c[:-1]) * np.diff(d)))


def forced_section() -> list[str]:
    data = load("forced_harmonic.json")
    lines = [
        "## Forced harmonic motion, NACA 65(1)-213, M 0.82, alpha -1, delta -12 / +9 deg",
        "",
    ]
    if data is None:
        return [*lines, "(not run)", ""]
    lines += [
        f"Grid {data['grid']}, {data['periods']:g} periods, values of the last period. "
        "![loops](forced_loops.png) ![dt](forced_dt.png)",
        "",
        "Work per cycle W = closed integral of C_MH d(delta) (delta in rad) over the last "
        "period: W > 0 means the flow feeds the aileron motion (negative aerodynamic damping, "
        "the buzz mechanism).",
        "",
        "| k | C_MH mean | C_MH amplitude | W per cycle | sub-iterations (mean) |"
        " residual drop (mean, orders) |",
        "|---|---|---|---|---|---|",
    ]
    for k, row in data["loops"].items():
        lines.append(
            f"| {k} | {row['CMH_mean']:.5f} | {row['CMH_amplitude']:.5f} | "
            f"{cycle_work(float(k)):+.5f} | {row['subiterations_mean']:.1f} | "
            f"{row['residual_drop_mean']:.2f} |"
        )
    lines += ["", "| dt (s) | Delta tau | C_MH amplitude (k = 0.76) |", "|---|---|---|"]
    for dt, row in data["dt_study"].items():
        lines.append(f"| {dt} | {row['dtau']:.4f} | {row['CMH_amplitude']:.5f} |")
    if "dt_observed_order" in data:
        lines.append(f"\nObserved temporal order of the amplitude: {data['dt_observed_order']:.2f}")
    lines += ["", "Command: `python docs/validation/cfd/forced_harmonic.py --periods 2`.", ""]
    return lines


def free_section(scheme: str = "bdf2") -> list[str]:
    """The free-aileron table of free_aileron.py's runs with this time scheme."""
    suffix = scheme_suffix(scheme)
    data = load(f"free_aileron{suffix}.json")
    lines = [
        "## Free aileron (eq. 4), NACA 65(1)-213, alpha -1, I_H = 0.554 kg m^2/m, k = 0"
        + ("" if scheme == "bdf2" else f", {scheme.upper()} (the paper's time scheme)"),
        "",
    ]
    if data is None:
        return [] if scheme != "bdf2" else [*lines, "(not run)", ""]
    lines += [
        f"Grid {data['grid']}, t_end {data['t_end']} s. ![free](free_aileron{suffix}.png)",
        "",
        "| M | delta_start | k (paper, URANS-SA) | k (Euler) | amplitude first quarter (deg) |"
        " amplitude last half (deg) | t reached (s) | stopped |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for mach, row in data["cases"].items():
        stop = (row.get("stopped") or "-").replace("|", "")
        path = free_run_file(float(mach), data["grid"], scheme)
        if path.exists():  # recompute with the current crossing rule of solver.runs
            h = read_history(path)
            row["k_euler"] = dominant_reduced_frequency(h["t"], h["delta"], 270.0)
        lines.append(
            f"| {mach} | {row['delta_start_deg']:g} | {row['k_paper']} | "
            f"{fmt(row['k_euler'], '.3f')} | {row['delta_amplitude_deg_first_quarter']:.2f} | "
            f"{row['delta_amplitude_deg_last_half']:.2f} | {row.get('t_reached', '-')} | "
            f"{stop[:90]} |"
        )
    option = "" if scheme == "bdf2" else f" --time-scheme {scheme}"
    lines += ["", f"Command: `python docs/validation/cfd/free_aileron.py --t-end 0.3{option}`.", ""]
    return lines


FINDINGS = [
    "## Findings (read with the tables below)",
    "",
    "* NACA 0012 Euler, medium/fine grids: M 0.80 CL 0.3526 (+0.4 % vs 0.3513), CD 0.02269 "
    "(+0.6 % vs 0.02256), CM -0.0382 (3.5 % smaller in magnitude than -0.0396); M 0.50 "
    "CL 0.1786 (-1.2 % vs 0.1808) and the spurious drag falls from 0.00133 (coarse) to "
    "0.00011 (fine). The medium and fine levels started from the injected coarser solution and "
    "ran 3000 / 2000 LU-SGS iterations: their residual drops (2.3-5 orders relative to the "
    "sequenced start) are smaller than a 10-order target, so the last digits of the fine values "
    "(and the observed orders) carry iteration error; CL at M 0.80 is not monotone in the grid.",
    "* NACA 65(1)-213, M 0.80, alpha 0: Euler C_MH changes 1.9 % from medium to fine (first "
    "order in the grid: the shock sits on the aileron); the paper's URANS grids changed 0.65 %.",
    "* Forced motion at M 0.82 (coarse): the closed integral of C_MH over delta is positive for "
    "k = 0.5-0.8, i.e. the Euler flow does work on the aileron (negative aerodynamic damping), "
    "most at low k. The C_MH amplitude changes 0.8 % from Delta tau 0.27 to 0.135 and 0.4 % "
    "from 0.135 to 0.0675 (not monotone: with 30 sub-iterations the sub-iteration residual "
    "drops only ~1 order per step, which is the accuracy limit here).",
    "* Free aileron (coarse, Euler): M 0.80 is stable (the aileron settles, damped, at about "
    "1.3 deg, k = 0.51). M 0.82 and M 0.83 are unstable: the oscillation more than doubles "
    "its amplitude per cycle (M 0.82) until it leaves the +-15 deg range of the mesh "
    "deformation (M 0.82 at "
    "t = 0.08 s; M 0.83 reaches 12.6 deg at 0.3 s and is still growing). No limit cycle "
    "within +-15 deg; the frequency k = 0.50-0.51 is 25-35 % below the paper's URANS-SA values "
    "0.67 / 0.76 / 0.79. Euler gets the onset Mach number range right but neither the "
    "amplitude limitation nor the frequency: the viscous shock / boundary-layer interaction is "
    "missing, which makes RANS-SA (issue 8) necessary for the paper's buzz.",
    "",
]


def main() -> None:
    lines = [
        "# CFD validation (2D Euler, `solver/`)",
        "",
        "Outputs of the scripts in this folder (HDF5 results with provenance, PNG, JSON). "
        "The cores were shared with other jobs while these ran; wall times are not "
        "representative (see `benchmarks/results/`).",
        "",
    ]
    lines += FINDINGS
    lines += naca0012_section() + cmh_section() + forced_section()
    lines += free_section() + free_section("bdf1")
    (HERE / "README.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
