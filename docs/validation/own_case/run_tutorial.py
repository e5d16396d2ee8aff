"""The README tutorial at full size, command by command, timed: docs/validation/own_case.md.

    nice -n 5 python3 docs/validation/own_case/run_tutorial.py      # ~30 min on one core

Runs every command of the tutorial (M 0.81, I_H 0.8 kg m^2/m, delta_start 2 deg) in this
folder's ``run/`` (a rerun skips the commands whose outputs exist, so it resumes after a
stop), keeps each command's output in ``run/<step>.log`` and writes the markdown table of
commands, wall times and the lines that carry the results, with the verdict.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RUN = HERE / "run"
REPORT = HERE.parent / "own_case.md"

#: (step, command, output it makes): the README tutorial, steps 2-7
STEPS = [
    ("spring", "buzzsim signal spring --mach 0.81 --inertia 0.8", None),
    ("aprbs", "buzzsim signal aprbs --buzz-k {k} --steps 6000 -o aprbs.csv", "aprbs.csv"),
    ("cfd_training", "buzzsim cfd forced --signal aprbs.csv --t-end 3.0 --mach 0.81 --alpha -1 "
     "--grid coarse -o train_m081.h5", "train_m081.h5"),
    ("orders", "buzzsim rom orders train_m081.h5", None),
    ("rom_train", "buzzsim rom train train_m081.h5 -o rom_m081.h5 --input-delays {m} "
     "--output-delays {n}", "rom_m081.h5"),
    ("rom_info", "buzzsim rom info rom_m081.h5", None),
    ("rom_evaluate", "buzzsim rom evaluate rom_m081.h5 train_m081.h5", None),
    ("harmonic_A1", "buzzsim cfd forced --signal harmonic --k {k} --delta-min 0 --delta-max 2 "
     "--periods 4 --mach 0.81 -o harm_A1.h5", "harm_A1.h5"),
    ("harmonic_A3", "buzzsim cfd forced --signal harmonic --k {k} --delta-min -2 --delta-max 4 "
     "--periods 4 --mach 0.81 -o harm_A3.h5", "harm_A3.h5"),
    ("stability", "buzzsim rom stability rom_m081.h5 harm_A1.h5 harm_A3.h5 --markdown "
     "stability.md", "stability.md"),
    ("fmu_build", "buzzsim fmu build rom --model rom_m081.h5 -o rom_m081.fmu", "rom_m081.fmu"),
    ("cosim_rom", "buzzsim cosim --aero rom --rom rom_m081.fmu --mach 0.81 --inertia 0.8 "
     "--delta-start 2 --t-end 0.5 -o buzz_rom.h5 --no-progress", "buzz_rom.h5"),
    ("cosim_cfd", "buzzsim cosim --aero cfd --grid coarse --mach 0.81 --inertia 0.8 "
     "--delta-start 2 --t-end 0.5 -o buzz_cfd.h5 --no-progress", "buzz_cfd.h5"),
    ("cfd_free", "buzzsim cfd free --mach 0.81 --inertia 0.8 --delta-start 2 --t-end 0.5 "
     "-o buzz_mono.h5", "buzz_mono.h5"),
]  # fmt: skip

#: lines of a command's output that carry its results
RESULT_LINE = re.compile(
    r"(spring|quasi-steady|Lipschitz|wrote|fit factor|Mach:|delta:|trained on|free-run|"
    r"buzz frequency|reduced freq|amplitude|behaviour|INVALID|failed|stopped|warning|error|"
    r"within|verdict|goal|W_)",
    re.IGNORECASE,
)


def run_step(step: str, command: str) -> tuple[float, int, str]:
    log = RUN / f"{step}.log"
    start = time.perf_counter()
    env = {**os.environ, "COLUMNS": "200", "NUMBA_NUM_THREADS": "1"}
    proc = subprocess.run(shlex.split(command), cwd=RUN, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    text = re.sub(r"\x1b\[[0-9;]*m", "", proc.stdout + proc.stderr)
    log.write_text(f"$ {command}\n# rc {proc.returncode}, {wall:.1f} s\n{text}")
    return wall, proc.returncode, text


def main() -> None:
    RUN.mkdir(parents=True, exist_ok=True)
    values: dict[str, str] = {"k": "0.45", "m": "1", "n": "7"}
    rows = []
    for step, template, product in STEPS:
        command = template.format(**values)
        log = RUN / f"{step}.log"
        if (product is None or (RUN / product).exists()) and log.is_file():
            text = log.read_text()
            wall = float(re.search(r"# rc -?\d+, ([0-9.]+) s", text).group(1))
            rc = int(re.search(r"# rc (-?\d+)", text).group(1))
        else:
            wall, rc, text = run_step(step, command)
        if step == "spring" and (m := re.search(r"k = ([0-9.]+) \(I_H", text)):
            values["k"] = m.group(1)
        if step == "orders" and (m := re.search(r"m = (\d+) \(input\), n = (\d+)", text)):
            values["m"], values["n"] = m.groups()
        lines = [ln.strip() for ln in text.splitlines() if RESULT_LINE.search(ln)]
        rows.append((step, command, wall, rc, lines[:8]))
        print(f"{step}: rc {rc}, {wall:.1f} s", flush=True)
    write_report(rows)


def write_report(rows) -> None:
    load = os.getloadavg()
    out = [
        "# Your own case, end to end: the README tutorial at full size",
        "",
        "Made by `nice -n 5 python3 docs/validation/own_case/run_tutorial.py` (every command's "
        "whole output is in `docs/validation/own_case/run/<step>.log`). Case: NACA 65(1)-213, "
        "M 0.81, alpha -1 deg, I_H 0.8 kg m^2/m, delta_start 2 deg, Euler, coarse grid. "
        f"Load average at the end {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} on 2 shared "
        "cores: the wall times are those of a loaded machine.",
        "",
        "| step | command | wall s | rc | results |",
        "|---|---|---:|---:|---|",
    ]
    for step, command, wall, rc, lines in rows:
        results = "<br>".join(ln.replace("|", "\\|") for ln in lines)
        out.append(f"| {step} | `{command}` | {wall:.1f} | {rc} | {results} |")
    out.append("")
    REPORT.write_text("\n".join(out) + "\n")
    print(f"wrote {REPORT}")


if __name__ == "__main__":
    main()
