"""The README tutorial at full size, command by command, timed: docs/validation/own_case.md.

    nice -n 5 python3 docs/validation/own_case/run_tutorial.py chirp   # ~30 min on one core
    nice -n 5 python3 docs/validation/own_case/run_tutorial.py aprbs   # the earlier recipe

Runs every command of the tutorial (M 0.81, I_H 0.8 kg m^2/m, delta_start 2 deg) with the
training signal of the recipe (``chirp``: the tutorial's chirps about the equilibrium and
m = n = 15; ``aprbs``: the paper's APRBS of +-12 deg with holds from the spring's k and the
Lipschitz orders) in this folder's ``run_<recipe>/`` (a rerun skips the commands whose
outputs exist, so it resumes after a stop), keeps each command's output in
``run_<recipe>/<step>.log`` and writes the markdown table of commands, wall times and the
lines that carry the results, one section per recipe run so far.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import subprocess
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPORT = HERE.parent / "own_case.md"
#: recipe -> (training-signal step, ROM training step)
RECIPES = {
    "aprbs": (
        ("aprbs", "buzzsim signal aprbs --buzz-k {k} --steps 6000 -o train.csv", "train.csv"),
        ("rom_train", "buzzsim rom train train_m081.h5 -o rom_m081.h5 --input-delays {m} "
         "--output-delays {n}", "rom_m081.h5"),
    ),
    "chirp": (
        ("chirp", "buzzsim signal chirp --center {eq} --steps 6000 --amplitudes 0.5,1,2,3,4,6 "
         "-o train.csv", "train.csv"),
        ("rom_train", "buzzsim rom train train_m081.h5 -o rom_m081.h5 --input-delays 15 "
         "--output-delays 15", "rom_m081.h5"),
    ),
}  # fmt: skip

#: (step, command, output it makes): the README tutorial, steps 2-7 ("SIGNAL" and "TRAIN":
#: the recipe's)
STEPS = [
    ("spring", "buzzsim signal spring --mach {mach} --inertia {inertia}", None),
    "SIGNAL",
    ("cfd_training", "buzzsim cfd forced --signal train.csv --t-end 3.0 --mach {mach} --alpha -1 "
     "--grid coarse -o train_m081.h5", "train_m081.h5"),
    ("orders", "buzzsim rom orders train_m081.h5", None),
    "TRAIN",
    ("rom_info", "buzzsim rom info rom_m081.h5", None),
    ("rom_evaluate", "buzzsim rom evaluate rom_m081.h5 train_m081.h5", None),
    ("harmonic_A1", "buzzsim cfd forced --signal harmonic --k {k} --delta-min {eq_m1} "
     "--delta-max {eq_p1} --periods 4 --mach {mach} -o harm_A1.h5", "harm_A1.h5"),
    ("harmonic_A3", "buzzsim cfd forced --signal harmonic --k {k} --delta-min {eq_m3} "
     "--delta-max {eq_p3} --periods 4 --mach {mach} -o harm_A3.h5", "harm_A3.h5"),
    ("stability", "buzzsim rom stability rom_m081.h5 harm_A1.h5 harm_A3.h5 --markdown "
     "stability.md", "stability.md"),
    ("fmu_build", "buzzsim fmu build rom --model rom_m081.h5 -o rom_m081.fmu", "rom_m081.fmu"),
    ("cosim_rom", "buzzsim cosim --aero rom --rom rom_m081.fmu --mach {mach} --inertia {inertia} "
     "--delta-start {dstart} --t-end 0.5 -o buzz_rom.h5 --no-progress", "buzz_rom.h5"),
    ("cosim_cfd", "buzzsim cosim --aero cfd --grid coarse --mach {mach} --inertia {inertia} "
     "--delta-start {dstart} --t-end 0.5 -o buzz_cfd.h5 --no-progress", "buzz_cfd.h5"),
    ("cfd_free", "buzzsim cfd free --mach {mach} --inertia {inertia} --delta-start {dstart} "
     "--t-end 0.5 -o buzz_mono.h5", "buzz_mono.h5"),
]  # fmt: skip

#: lines of a command's output that carry its results
RESULT_LINE = re.compile(
    r"(spring|quasi-steady|Lipschitz|wrote|fit factor|Mach:|delta:|trained on|free-run|"
    r"buzz frequency|reduced freq|amplitude|behaviour|INVALID|failed|stopped|warning|error|"
    r"within|verdict|goal|W_)",
    re.IGNORECASE,
)


def run_step(run: Path, step: str, command: str) -> tuple[float, int, str]:
    log = run / f"{step}.log"
    start = time.perf_counter()
    env = {**os.environ, "COLUMNS": "200", "NUMBA_NUM_THREADS": "1"}
    proc = subprocess.run(shlex.split(command), cwd=run, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    text = re.sub(r"\x1b\[[0-9;]*m", "", proc.stdout + proc.stderr)
    log.write_text(f"$ {command}\n# rc {proc.returncode}, {wall:.1f} s\n{text}")
    return wall, proc.returncode, text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("recipe", choices=sorted(RECIPES))
    parser.add_argument("--mach", default="0.81", help="another case than the tutorial's")
    parser.add_argument("--inertia", default="0.8")
    parser.add_argument("--delta-start", default="2")
    parser.add_argument("--folder", type=Path, help="default: run_<recipe> here")
    args = parser.parse_args()
    recipe = args.recipe
    run = args.folder or HERE / f"run_{recipe}"
    run.mkdir(parents=True, exist_ok=True)
    values: dict[str, str] = {"k": "0.45", "m": "1", "n": "7", "eq": "1.34", "mach": args.mach,
                              "inertia": args.inertia, "dstart": args.delta_start}  # fmt: skip
    signal_step, train_step = RECIPES[recipe]
    steps = [signal_step if s == "SIGNAL" else train_step if s == "TRAIN" else s for s in STEPS]
    rows = []
    for step, template, product in steps:
        eq = float(values["eq"])  # harmonic runs of +-1 and +-3 deg about the equilibrium
        values |= {f"eq_m{a}": f"{eq - a:.2f}" for a in (1, 3)}
        values |= {f"eq_p{a}": f"{eq + a:.2f}" for a in (1, 3)}
        command = template.format(**values)
        log = run / f"{step}.log"
        if (product is None or (run / product).exists()) and log.is_file():
            text = log.read_text()
            command = text.splitlines()[0].removeprefix("$ ")  # as it was run
            wall = float(re.search(r"# rc -?\d+, ([0-9.]+) s", text).group(1))
            rc = int(re.search(r"# rc (-?\d+)", text).group(1))
        else:
            wall, rc, text = run_step(run, step, command)
        if step == "spring" and (m := re.search(r"k = ([0-9.]+) \(I_H", text)):
            values["k"] = m.group(1)
        if step == "spring" and (m := re.search(r"delta = ([-+0-9.]+) deg\n", text)):
            values["eq"] = f"{float(m.group(1)):.2f}"
        if step == "orders" and (m := re.search(r"m = (\d+) \(input\), n = (\d+)", text)):
            values["m"], values["n"] = m.groups()
        lines = [ln.strip() for ln in text.splitlines()
                 if RESULT_LINE.search(ln) and not ln.startswith(("$ ", "# rc"))]  # fmt: skip
        rows.append((step, command, wall, rc, lines[:8]))
        print(f"{step}: rc {rc}, {wall:.1f} s", flush=True)
    load = os.getloadavg()
    (run / "report.md").write_text(section(recipe, rows, load))
    if args.folder is None:
        write_report()


def section(recipe: str, rows, load) -> str:
    """The markdown section of one recipe's run."""
    out = [
        f"## Recipe `{recipe}`",
        "",
        f"`nice -n 5 python3 docs/validation/own_case/run_tutorial.py {recipe}`; every "
        f"command's whole output is in `docs/validation/own_case/run_{recipe}/<step>.log`. Load "
        f"average at the end {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} on 2 shared cores.",
        "",
        "| step | command | wall s | rc | results |",
        "|---|---|---:|---:|---|",
    ]
    for step, command, wall, rc, lines in rows:
        results = "<br>".join(ln.replace("|", "\\|") for ln in lines)
        out.append(f"| {step} | `{command}` | {wall:.1f} | {rc} | {results} |")
    return "\n".join(out) + "\n"


def write_report() -> None:
    """own_case.md: the case, then the section of every recipe run so far."""
    parts = [
        "# Your own case, end to end: the README tutorial at full size",
        "",
        "Case: NACA 65(1)-213, M 0.81, alpha -1 deg, I_H 0.8 kg m^2/m, delta_start 2 deg, "
        "Euler, coarse grid; the wall times are those of a shared, loaded machine.",
        "",
    ]
    for recipe in sorted(RECIPES, reverse=True):  # chirp (the tutorial's) first
        report = HERE / f"run_{recipe}" / "report.md"
        if report.is_file():
            parts.append(report.read_text())
    REPORT.write_text("\n".join(parts))
    print(f"wrote {REPORT}")


if __name__ == "__main__":
    main()
