"""Exit codes of processes that load a pythonfmu FMU (issue 13, item 1). Output beside this script.

    python3 docs/validation/cosim/exit_codes.py                 # 50 x buzzsim demo, 50 x fmpy
    python3 docs/validation/cosim/exit_codes.py --runs 20 --label before

pythonfmu 0.7's unload hook corrupted the heap at process exit ("corrupted double-linked
list", exit code 134) after every result was written; `fmu_sources.slave_base.guard_library_exit`
prevents it. This runs `buzzsim demo` (ROM + hinge pythonfmu FMUs, buzzsim's master) and a plain
`fmpy simulate rom.fmu --input-file delta.csv` (a user's host, no buzzsim code in the loop but
the FMU's) `--runs` times each, one after the other, each in a fresh folder, and records the
exit codes under `--label` in exit_codes.json (with the commit, time and load average).
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "exit_codes.json"


def _tool(name: str) -> list[str]:
    """The console script `name` of this Python (not a pyenv shim), else its entry point."""
    script = Path(sys.executable).with_name(name)
    if script.is_file():
        return [sys.executable, str(script)]
    entry = {"fmpy": "from fmpy.cli import main", "buzzsim": "from cosim.cli.main import main"}
    return [sys.executable, "-c", f"{entry[name]}; main()"]


def _runs(command: list[str], runs: int, cwd: Path) -> dict[str, object]:
    codes: list[int] = []
    failures: list[str] = []
    for i in range(runs):
        folder = cwd / f"run{i}"
        folder.mkdir()
        done = subprocess.run(command, cwd=folder, capture_output=True, text=True, timeout=600)
        codes.append(done.returncode)
        if done.returncode != 0 and len(failures) < 3:
            failures.append(done.stderr.strip()[-300:])
        shutil.rmtree(folder)
    counts = collections.Counter(codes)
    return {
        "command": " ".join(command),
        "runs": runs,
        "exit_codes": {str(code): n for code, n in sorted(counts.items())},
        "failures": failures,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--label", default="after")
    args = parser.parse_args()
    buzzsim, fmpy = _tool("buzzsim"), _tool("fmpy")
    with tempfile.TemporaryDirectory(prefix="buzzsim_exit_") as tmp:
        tmp = Path(tmp)
        env_cache = {**os.environ, "BUZZSIM_CACHE": str(tmp / "cache")}
        subprocess.run([*buzzsim, "fmu", "build", "rom", "-o", str(tmp / "rom.fmu")],
                       check=True, capture_output=True, env=env_cache)
        t = np.arange(0.0, 0.2, 5e-4)
        delta = np.deg2rad(3.0) * np.sin(2.0 * np.pi * 20.0 * t)
        np.savetxt(tmp / "delta.csv", np.c_[t, delta], delimiter=",", header="time,delta",
                   comments="")
        started = time.time()
        record = {
            "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE,
                                     capture_output=True, text=True).stdout.strip(),
            "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
            "load_average_start": os.getloadavg()[0],
            "demo": _runs([*buzzsim, "demo", "-o", "out", "--no-progress"], args.runs, tmp),
            "fmpy_simulate": _runs(
                [*fmpy, "simulate", str(tmp / "rom.fmu"), "--input-file", str(tmp / "delta.csv"),
                 "--output-file", "out.csv"],
                args.runs,
                tmp,
            ),
            "wall_s": round(time.time() - started, 1),
        }
    results = json.loads(RESULTS.read_text()) if RESULTS.is_file() else {}
    results[args.label] = record
    RESULTS.write_text(json.dumps(results, indent=1) + "\n")
    for name in ("demo", "fmpy_simulate"):
        print(f"{args.label} {name}: exit codes {record[name]['exit_codes']}")


if __name__ == "__main__":
    main()
