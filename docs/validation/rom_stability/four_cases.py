"""The four cases of issue 19 side by side: ROM FMU loop, CFD FMU loop, monolithic CFD.

Each case's ROM is trained at its own Mach number on its chirps (the tutorial's recipe,
`docs/validation/own_case/run_tutorial.py`) and steady holds (`mach/run_holds.sh`; section 10
of rom_stability.md; at M 0.82 the shipped ROM); every loop couples with
the mid-step moment hold (the default since section 7; the ROM loops are run here if
missing, seconds each). Per loop, from `solver.buzz_analysis.analyze_buzz` of the run after its
first 30 %: behaviour, growth per period (ratio^(1 / (P - 1)) over P periods) and k.
Writes ``four_cases.md``.

    python docs/validation/rom_stability/four_cases.py
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import h5py
import numpy as np

from cosim.study.buzz_map import TRANSIENT, growth_per_period
from solver.buzz_analysis import analyze_buzz

HERE = Path(__file__).resolve().parent
VAL = HERE.parent
OUT = HERE / "four_cases"
#: case -> (ROM model, `buzzsim cosim` case options, CFD FMU loop run, monolithic run)
CASES = {
    "M 0.80, I_H 0.554, from 0 deg": (
        HERE / "mach" / "M0.80" / "rom_holds6.h5",
        "--mach 0.80 --inertia 0.554 --delta-start 0 --t-end 0.5",
        HERE / "mach" / "M0.80" / "buzz_cfd.h5",  # with the value hold (section 6): not rerun
        HERE / "mach" / "M0.80" / "buzz_mono.h5",
    ),
    "M 0.81, I_H 0.8, from 2 deg (tutorial)": (
        VAL / "own_case" / "run_chirp" / "rom_holds6.h5",
        "--mach 0.81 --inertia 0.8 --delta-start 2 --t-end 0.5",
        HERE / "coupling" / "m081_midpoint.h5",
        VAL / "own_case" / "run_chirp" / "buzz_mono.h5",
    ),
    "M 0.82, I_H 0.554, from 2 deg": (
        HERE / "models" / "chirp8l+holds6_15_15_mc10.h5",  # the shipped ROM since session 6
        "--mach 0.82 --inertia 0.554 --delta-start 2 --t-end 0.3",
        HERE / "coupling" / "m082_midpoint.h5",
        HERE / "buzz" / "mono_M0.82_d2.h5",
    ),
    "M 0.83, I_H 0.554, from 0 deg": (
        HERE / "mach" / "M0.83" / "rom_holds6.h5",
        "--mach 0.83 --inertia 0.554 --delta-start 0 --t-end 0.5",
        HERE / "mach" / "M0.83" / "buzz_cfd.h5",
        HERE / "mach" / "M0.83" / "buzz_mono.h5",
    ),
}
U_INF = 270.0


def describe(t: np.ndarray, delta: np.ndarray, cmh: np.ndarray) -> str:
    a = analyze_buzz(t, delta, cmh, u_inf=U_INF, transient=TRANSIENT)
    g = growth_per_period(a)
    return f"{a.behaviour.split(' (')[0]}, {g:.3f} per period, k {a.reduced_frequency:.4f}"


def loop(path: Path | None) -> str:
    if path is None or not path.is_file():
        return "-"
    with h5py.File(path, "r") as f:
        if "history" in f:  # a monolithic `buzzsim cfd free` run
            h = f["history"]
            return describe(h["t"][()], h["delta"][()], h["CMH"][()])
        t, delta, cmh = f["time"][()], f["values/hinge.delta"][()], f["values/aero.C_MH"][()]
        valid = f["valid"][()].astype(bool) if "valid" in f else np.ones(t.size, bool)
        stopped = f.attrs.get("status") == "failed"  # out of the ROM's range or the CFD's limit
    n = int(np.argmin(valid)) if not valid.all() else t.size
    text = describe(t[:n], delta[:n], cmh[:n])
    if n < t.size or stopped:
        text += f" (stopped at {t[n - 1]:.3f} s)"
    return text


def rom_loop(name: str, model: Path, options: str) -> Path | None:
    if not model.is_file():
        return None
    OUT.mkdir(exist_ok=True)
    out = OUT / f"rom_{name.split(',')[0].replace(' ', '')}.h5"
    if not out.is_file():  # exit code 1 and a result file where the run left the ROM's range
        run = subprocess.run(["buzzsim", "cosim", "--aero", "rom", "--rom", str(model),
                              *options.split(), "--no-progress", "--no-plot", "--no-csv",
                              "-o", str(out)], capture_output=True, text=True)  # fmt: skip
        if not out.is_file():
            raise RuntimeError(f"buzzsim cosim {model}: exit {run.returncode}: {run.stderr}")
    return out


def main() -> None:
    lines = [
        "| case | ROM FMU loop | CFD FMU loop | monolithic CFD |",
        "|---|---|---|---|",
    ]
    for name, (model, options, cfd_loop, mono) in CASES.items():
        rom = rom_loop(name, model, options)
        hold = " (value hold)" if cfd_loop is not None and cfd_loop.parent.name == "M0.80" else ""
        lines.append(f"| {name} | {loop(rom)} | {loop(cfd_loop)}{hold} | {loop(mono)} |")
    text = "\n".join(lines) + "\n"
    (HERE / "four_cases.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
