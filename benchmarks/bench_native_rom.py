"""Speed of the shipped ROM FMUs (issue 17.4), before and after, against the goals: the native
(C) FMU >= 1e6 steps/s in a plain C host and >= 2e5 through fmpy, the pythonfmu FMU >= 1e5
through fmpy, all within 1e-12 (relative to the output scale) of `rom.simulate`.

    python3 benchmarks/bench_native_rom.py [--before REV] [--synthetic] [--repeats 5]

The measured case is the default ROM shipped in rom/data (10 members with 4-17 local models, 92
in all, m = n = 15, a premise of u(k) and y(k-1), MLP (5, 2) on d = 2; trained on chirps and
holds), driven by a chirp of --steps samples about its equilibrium (1.18 deg, 0.5-6 deg: its
training range); the C host's own input is a staircase of 0.05 rad steps (tests/c_host).
--synthetic adds the synthetic ROMs of `rom_cases` ("small": m = n = 3, 3 members;
"ensemble": m = n = 30, 10 members) on an APRBS.

One step = fmi2SetReal(delta) + fmi2DoStep(h = T_s) + fmi2GetReal(C_MH) + fmi2GetReal(C_MH_std):
in the C host (tests/c_host/fmu_host.c, `bench` mode, no Python in the process) and through
`cosim.coupling.fmu_instance.FmuInstance` (fmpy's FMU2Slave, prepared ctypes buffers). The
floor of each path is measured on FMUs with the same variables whose step does nothing: a
native one (this file's EMPTY_MODEL in the native FMU frame) and a pythonfmu one (EMPTY_SLAVE
behind the same status layer). `numba stepper` is `rom.RomStepper.step` alone.

--before REV (default: the commit before this work) measures the code of that revision in the
same run: a process that imports the tree of REV (git archive) builds its FMUs and times its
pythonfmu FMU and stepper (they run the `rom` that process imports), alternating with a process
of this checkout doing the same, one repeat each; the native FMUs of both are then timed here,
alternating. Timings are medians of the repeats; the machine's 2 cores are
shared with other work, so the load average (before and after each case) is recorded with
every figure, and old/new ratios from one run are the comparison to trust.
Writes benchmarks/results/bench_native_rom.json and .md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np
from rom_cases import shipped_rom, synthetic_rom

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results" / "bench_native_rom.json"
HOST = ROOT / "tests" / "c_host" / "fmu_host.c"
DT = 5e-4
BEFORE = "0c7f708"  # the last commit before the speed work of issue 17.4
GOALS = {"native_C_host": 1e6, "native_fmpy": 2e5, "pythonfmu_fmpy": 1e5, "max_rel_diff": 1e-12}
#: what the first profile of this work measured (the code of BEFORE, the shipped ROM, this
#: benchmark's protocol with 20,000 chirp steps, 5 repeats), load 2.3-3.2
BEFORE_MEASURED = {
    "load_average": [2.3, 3.2],
    "native_C_host_steps_per_s": 169793.0,
    "native_fmpy_steps_per_s": 87304.0,
    "pythonfmu_fmpy_steps_per_s": 28227.0,
    "numba_stepper_steps_per_s": 71021.0,
    "native_vs_rom_simulate_max_rel_diff": 5.4e-14,
}

#: where the time went before (perf record of the C host, 1e6 steps of the shipped ROM; py-spy
#: of the pythonfmu FMU through fmpy), the instruction counts per step (valgrind callgrind:
#: the C host's whole step, set + doStep + 2 get, the difference of 40,000 and 20,000 steps)
#: and, for the code of 6e00446 and after, the share of the CPU time per step of each part
#: (the C host with that part left out of the step, best of 5 alternating runs)
PROFILE = """\
- native FMU, code of 0c7f708 (38,100 instructions per step): libm tanh 34 % (expm1 23 %, 70
  tanh per step), libm exp 19 % (94 per step, 4-5 % of it in the underflow path), the
  local-model dot products 17 %, the rest of the step 24 %, formatting the step's time into a
  message that is only used on an error 3 %;
- native FMU, code of 6e00446 (7,690 instructions per step, AVX2 build, no libm call, no text;
  1.6 us of CPU per step): not bound by the number of instructions (about 1.5 per cycle) but
  by chains of dependent operations: each block of four local models summed its 31 regressors
  into one accumulator (a chain of 31 additions, blocks one after the other), each exp
  evaluated its degree-13 polynomial by Horner's rule (12 dependent multiply-adds; 25 vector
  exp for the validity functions, 21 vector tanh in the MLP, whose layers wait on each other),
  and each member's validity functions waited on its largest exponent before their exp;
- native FMU, this code (8,170 instructions per step, 0.92-0.98 us of CPU per step, about 2.8
  instructions per cycle at the about 3 GHz this machine runs): four blocks of local models run
  side by side (one load of each u_{k-l} for all four, four independent chains; the sums
  unchanged, bit for bit), the validity functions of all members in one pass before the local
  models, exp's polynomial by Estrin's scheme (4 dependent multiply-adds instead of 12, the
  same Taylor coefficients; 1-2 ulp, as before), and the validity functions normalised without
  subtracting the member's largest exponent unless the sum of mu is below 2^-200 (a proven
  round-off-level difference; tests/test_native_rom_speed.py covers the shifted path). Time
  per step now: local models 0.30 us, validity functions 0.21 us (their exp about 0.1), MLP
  0.27 us (its 21 vector tanh 0.22), the rest (delay lines, ensemble mean and std, the FMI
  calls) about 0.1 us. Tried and dropped (no gain): 2, 3, 5, 6 or 8 blocks side by side,
  unrolled regressor loops, the validity passes as one loop over blocks, the members' NFM and
  MLP four members at a time, the local models traversed forwards and backwards on alternate
  steps (the weights, 25.6 kB, and the rest do not fit the 32 kB L1 cache together: 40 % fewer
  simulated L1 misses, the same time). Fused multiply-add would give about 14 % more (a test
  build with -ffp-contract=fast and an x86-64-v3 clone) but is not used: with
  -ffp-contract=off every CPU computes the same numbers, and the baseline build (CPUs without
  AVX2) equals the AVX2 one bit for bit. The C host is at the edge of the goal on this loaded
  machine: two runs of this command two minutes apart (load 4.4-5.0) gave 9.83e5 and 1.06e6
  steps/s (1.02e6 and 1.08e6 per CPU second; the code of 6e00446 6.01e5 and 6.14e5), the table
  is the second;
- pythonfmu FMU through fmpy: the numba step about 40 % of the wall time, the rest is
  pythonfmu's call path (fmi2SetReal, fmi2DoStep, 2 fmi2GetReal into Python) and fmpy's
  ctypes calls (the floors above: FMUs whose step is empty).
"""

EMPTY_CONFIG = """#ifndef MODEL_CONFIG_H
#define MODEL_CONFIG_H
#define MODEL_IDENTIFIER "BuzzsimEmpty"
#define MODEL_GUID "{%s}"
#define N_REALS 3
#define N_BOOLEANS 0
typedef struct {
    double r[N_REALS];
} ModelData;
#endif
"""
EMPTY_MODEL = """/* the call-overhead floor: delta in, C_MH, C_MH_std out, an empty step */
#include "buzz_model.h"
const int model_causality[N_REALS] = {CAUSALITY_INPUT, CAUSALITY_OUTPUT, CAUSALITY_OUTPUT};
void model_start(ModelData *m) { m->r[0] = m->r[1] = m->r[2] = 0.0; }
void model_update(ModelData *m, int initializing) { (void)m; (void)initializing; }
int model_initialize(ModelData *m, char *message, size_t size) {
    (void)m; (void)message; (void)size;
    return 0;
}
int model_do_step(ModelData *m, double t, double h, char *message, size_t size) {
    (void)t; (void)h; (void)message; (void)size;
    m->r[1] = m->r[0];
    return MODEL_OK;
}
int model_check_state(const ModelData *m, char *message, size_t size) {
    (void)m; (void)message; (void)size;
    return 0;
}
"""
EMPTY_SLAVE = '''from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class BuzzsimEmptyPy(Fmi2Slave):
    """delta in, C_MH and C_MH_std out, a step that does nothing (the call-overhead floor)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.delta, self.C_MH, self.C_MH_std = 0.0, 0.0, 0.0
        self.register_variable(
            Real("delta", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous)
        )
        for name in ("C_MH", "C_MH_std"):
            self.register_variable(
                Real(name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous)
            )

    def do_step(self, current_time, step_size):
        return True
'''


def revision() -> str:
    """The checkout's commit (with -dirty when it has uncommitted changes)."""
    git = ["git", "-C", str(ROOT), "describe", "--always", "--dirty"]
    return subprocess.run(git, capture_output=True, text=True).stdout.strip()


def load() -> float:
    return round(os.getloadavg()[0], 2)


def empty_native_fmu(folder: Path) -> Path:
    from cosim.export.native_build import TEMPLATES_DIR, build_native_fmu
    from cosim.export.native_rom import VARIABLES

    guid = "00000000-0000-4000-8000-000000000017"
    sources = {
        name: (TEMPLATES_DIR / name).read_text() for name in ("fmi2_slave.c", "buzz_model.h")
    }
    sources |= {"model_config.h": EMPTY_CONFIG % guid, "empty_model.c": EMPTY_MODEL}
    return build_native_fmu(
        folder / "empty_native.fmu",
        model_identifier="BuzzsimEmpty",
        guid=guid,
        description="empty FMU: the call-overhead floor",
        variables=VARIABLES[:3],
        step_size=DT,
        sources=sources,
        c_files=("fmi2_slave.c", "empty_model.c"),
        compiler=None,
        check=True,
    )


def empty_python_fmu(folder: Path) -> Path:
    from pythonfmu import FmuBuilder

    from cosim.export.pythonfmu_shim import add_status_layer

    script = folder / "buzzsim_empty_py.py"
    script.write_text(EMPTY_SLAVE)
    fmu = Path(FmuBuilder.build_FMU(script, dest=folder))
    add_status_layer(fmu)
    return fmu


def compile_host(folder: Path) -> Path:
    from cosim.export.native_build import fmi_headers_dir

    exe = folder / "fmu_host"
    subprocess.run(
        ["gcc", "-std=c99", "-O2", f"-I{fmi_headers_dir()}", "-o", str(exe), str(HOST), "-ldl"],
        check=True,
    )
    return exe


def host_steps_per_s(exe: Path, fmu: Path, folder: Path, steps: int) -> tuple[float, float]:
    """Steps per second of the `bench` mode of the C host (staircase input): per second of wall
    time (the host's own clock) and per second of the host's CPU time (less sensitive to the
    load of the machine)."""
    unzip = folder / f"{fmu.stem}_unzipped"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unzip)
        guid = z.read("modelDescription.xml").decode().split('guid="')[1].split('"')[0]
    lib = next((unzip / "binaries" / "linux64").glob("*.so"))
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(
        [str(exe), "bench", str(lib), guid, repr(DT), str(steps)],
        capture_output=True, text=True, check=True, env={"PATH": "/usr/bin"},
    )  # fmt: skip
    assert "libpython: no" in done.stdout
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    seconds = after.ru_utime + after.ru_stime - cpu.ru_utime - cpu.ru_stime
    line = next(x for x in done.stdout.splitlines() if x.startswith("steps per second"))
    return float(line.split(":")[1]), steps / seconds


def fmpy_run(fmu: Path, u: np.ndarray) -> tuple[float, np.ndarray]:
    """Seconds per step through fmpy (scalar path) and the C_MH outputs."""
    from cosim.coupling.fmu_instance import FmuInstance

    out = np.empty(u.size)
    with FmuInstance(fmu, "bench") as inst:
        inst.set_real([0], [u[0]])
        inst.initialize(0.0)
        out[0] = inst.get_scalar(1)
        start = time.perf_counter()
        for n in range(1, u.size):
            inst.set_scalar(0, u[n])
            inst.do_step((n - 1) * DT, DT)
            out[n] = inst.get_scalar(1)
            inst.get_scalar(2)
        return (time.perf_counter() - start) / (u.size - 1), out


def stepper_s_per_step(model_path: Path, u: np.ndarray) -> float:
    import rom

    stepper = rom.NfmMlpRom.load(model_path).stepper()
    stepper.step(u[0])
    start = time.perf_counter()
    for x in u:
        stepper.step(x)
    return (time.perf_counter() - start) / u.size


def bench_input(name: str, steps: int) -> np.ndarray:
    import rom
    from rom.signals import chirp_signal

    if name == "shipped":
        return chirp_signal(steps - 1, center_deg=1.18)
    return rom.aprbs(steps, -0.2, 0.15, 2, 60, seed=3)


def python_side(model: Path, name: str, folder: Path, steps: int, repeats: int) -> dict:
    """The pythonfmu FMU through fmpy and the stepper alone, with the `rom` this process
    imports; the FMUs built here (their paths in the result)."""
    import rom
    from cosim.export.fmu_build import build_fmu
    from cosim.export.native_rom import build_native_rom_fmu

    u = bench_input(name, steps)
    ref = rom.NfmMlpRom.load(model).simulate(u)
    scale = np.max(np.abs(ref))
    native = build_native_rom_fmu(model, folder / f"{name}_native.fmu")
    python = build_fmu("rom", folder / f"{name}.fmu", resources={"rom_model.h5": model})
    first = load()
    runs = [fmpy_run(python, u) for _ in range(repeats)]
    stepper = [stepper_s_per_step(model, u) for _ in range(repeats)]
    return {
        "native_fmu": str(native),
        "pythonfmu_fmpy_steps_per_s": 1.0 / statistics.median(t for t, _ in runs),
        "numba_stepper_steps_per_s": 1.0 / statistics.median(stepper),
        "pythonfmu_vs_rom_simulate_max_rel_diff": float(np.max(np.abs(runs[0][1] - ref)) / scale),
        "load_average": [first, load()],
    }


def before_tree(rev: str, folder: Path) -> Path:
    tree = folder / f"tree_{rev}"
    tree.mkdir()
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", rev], capture_output=True, check=True
    )
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive.stdout, check=True)
    return tree


def run_worker(tree: Path | None, model: Path, name: str, folder: Path, steps: int) -> dict:
    """One repeat of `python_side` in a process of its own that imports the tree of the old
    revision (`tree`) or this checkout (None)."""
    folder.mkdir(parents=True)
    out = folder / "result.json"
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = f"{tree}{os.pathsep}{Path(__file__).parent}"
    subprocess.run(
        [sys.executable, __file__, "--worker", str(out), "--model", str(model), "--name", name,
         "--folder", str(folder), "--steps", str(steps), "--repeats", "1"],
        check=True, env=env, cwd=tree or ROOT,
    )  # fmt: skip
    return json.loads(out.read_text())


def measure(name: str, model: Path, exe: Path, folder: Path, tree: Path | None, args) -> dict:
    import rom

    u = bench_input(name, args.steps)
    ref = rom.NfmMlpRom.load(model).simulate(u)
    scale = np.max(np.abs(ref))
    row: dict = {"load_average_start": load()}
    trees = {"after": None} if tree is None else {"before": tree, "after": None}
    runs: dict[str, list[dict]] = {v: [] for v in trees}
    for k in range(args.repeats):  # old and new alternate, so both see the same load
        for v, t in trees.items():
            runs[v].append(run_worker(t, model, name, folder / f"{name}_{v}_{k}", args.steps))
    versions = {}
    for v, rs in runs.items():
        versions[v] = {
            key: statistics.median(r[key] for r in rs)
            for key in ("pythonfmu_fmpy_steps_per_s", "numba_stepper_steps_per_s")
        }
        versions[v]["pythonfmu_vs_rom_simulate_max_rel_diff"] = max(
            r["pythonfmu_vs_rom_simulate_max_rel_diff"] for r in rs
        )
        versions[v]["load_average"] = [rs[0]["load_average"][0], rs[-1]["load_average"][1]]
        versions[v]["native_fmu"] = rs[0]["native_fmu"]
    host = {v: [] for v in versions}
    fmpy = {v: [] for v in versions}
    for _ in range(args.repeats):  # old and new alternate here too
        for v, r in versions.items():
            fmu = Path(r["native_fmu"])
            host[v].append(host_steps_per_s(exe, fmu, folder / f"{name}_{v}", args.host_steps))
            fmpy[v].append(fmpy_run(fmu, u))
    for v, r in versions.items():
        r["native_C_host_steps_per_s"] = statistics.median(h for h, _ in host[v])
        r["native_C_host_steps_per_cpu_s"] = statistics.median(c for _, c in host[v])
        r["native_fmpy_steps_per_s"] = 1.0 / statistics.median(t for t, _ in fmpy[v])
        r["native_vs_rom_simulate_max_rel_diff"] = float(
            np.max(np.abs(fmpy[v][0][1] - ref)) / scale
        )
        del r["native_fmu"]
    row |= versions
    model_ = rom.NfmMlpRom.load(model)
    row["members"] = int(model_.n_local_models_.size)
    row["local_models"] = [int(x) for x in model_.n_local_models_]
    row["delays_m_n"] = [int(model_.input_delays), int(model_.output_delays)]
    if "before" in row:
        keys = [k for k in row["after"] if "steps_per" in k]
        row["after_over_before"] = {k: row["after"][k] / row["before"][k] for k in keys}
    row["load_average_end"] = load()
    return row


def floors(exe: Path, folder: Path, args) -> dict:
    u = np.zeros(args.steps)
    native, python = empty_native_fmu(folder), empty_python_fmu(folder)
    first = load()
    host = [host_steps_per_s(exe, native, folder, args.host_steps)[0] for _ in range(args.repeats)]
    nat = [fmpy_run(native, u)[0] for _ in range(args.repeats)]
    pyf = [fmpy_run(python, u)[0] for _ in range(args.repeats)]
    return {
        "empty_native_C_host_steps_per_s": statistics.median(host),
        "empty_native_fmpy_steps_per_s": 1.0 / statistics.median(nat),
        "empty_pythonfmu_fmpy_steps_per_s": 1.0 / statistics.median(pyf),
        "load_average": [first, load()],
    }


def goals(row: dict) -> dict:
    after = row["after"]
    checks = {
        "native_C_host_steps_per_s >= 1e6": after["native_C_host_steps_per_s"]
        >= GOALS["native_C_host"],
        "native_fmpy_steps_per_s >= 2e5": after["native_fmpy_steps_per_s"] >= GOALS["native_fmpy"],
        "pythonfmu_fmpy_steps_per_s >= 1e5": after["pythonfmu_fmpy_steps_per_s"]
        >= GOALS["pythonfmu_fmpy"],
        "native and pythonfmu within 1e-12 of rom.simulate": max(
            after["native_vs_rom_simulate_max_rel_diff"],
            after["pythonfmu_vs_rom_simulate_max_rel_diff"],
        )
        <= GOALS["max_rel_diff"],
    }
    return {k: "met" if ok else "not met" for k, ok in checks.items()}


def markdown(report: dict) -> str:
    def f(x: float) -> str:
        return f"{x:.3g}"

    lines = [
        "# Speed of the shipped ROM FMUs (issue 17.4)",
        "",
        f"Command: `{report['command']}`  ",
        f"Machine: {report['machine']}  ",
        f"Date: {report['date']}; load average (1 min) {report['load_average_start']} at the "
        f"start, {report['load_average_end']} at the end.",
        "",
        "Steps per second (median of the repeats; one step = set delta, doStep, get C_MH and "
        "C_MH_std). `before` is the code of "
        f"{report['before_revision'] or '-'} measured in the same run, alternating with `after`.",
        "",
        "| case | code | C host (native) | C host, per CPU s | fmpy (native) | fmpy (pythonfmu) | "
        "numba stepper | native vs simulate | pythonfmu vs simulate |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for name, row in report["results"].items():
        for v in ("before", "after"):
            if v not in row:
                continue
            r = row[v]
            cells = [
                f(r["native_C_host_steps_per_s"]),
                f(r["native_C_host_steps_per_cpu_s"]),
                f(r["native_fmpy_steps_per_s"]),
                f(r["pythonfmu_fmpy_steps_per_s"]),
                f(r["numba_stepper_steps_per_s"]),
                f"{r['native_vs_rom_simulate_max_rel_diff']:.1e}",
                f"{r['pythonfmu_vs_rom_simulate_max_rel_diff']:.1e}",
            ]
            lines.append(f"| {name} | {v} | " + " | ".join(cells) + " |")
        if "after_over_before" in row:
            q = row["after_over_before"]
            keys = (
                "native_C_host_steps_per_s",
                "native_C_host_steps_per_cpu_s",
                "native_fmpy_steps_per_s",
                "pythonfmu_fmpy_steps_per_s",
                "numba_stepper_steps_per_s",
            )
            ratios = " | ".join(f"{q[k]:.2f}" for k in keys)
            lines.append(f"| {name} | after / before | {ratios} | | |")
    fl = report["floors"]
    m = report["before_measured_at_start"]
    lines += [
        "",
        f"Floors (empty FMUs, same variables, a step that does nothing; load {fl['load_average']}):"
        f" native in the C host {f(fl['empty_native_C_host_steps_per_s'])}, native through fmpy "
        f"{f(fl['empty_native_fmpy_steps_per_s'])}, pythonfmu through fmpy "
        f"{f(fl['empty_pythonfmu_fmpy_steps_per_s'])} steps/s.",
        "",
        f"Before, as first profiled (load {m['load_average']}): C host "
        f"{f(m['native_C_host_steps_per_s'])}, native through fmpy "
        f"{f(m['native_fmpy_steps_per_s'])}, pythonfmu through fmpy "
        f"{f(m['pythonfmu_fmpy_steps_per_s'])}, stepper {f(m['numba_stepper_steps_per_s'])} "
        "steps/s.",
        "",
        "Profile:",
        "",
        PROFILE,
        "Goals (shipped ROM, after):",
        "",
    ]
    lines += [f"- {k}: **{v}**" for k, v in report["goals"].items()]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", type=Path, help="a trained ROM HDF5 instead of the shipped")
    parser.add_argument("--synthetic", action="store_true", help="also the synthetic ROMs")
    parser.add_argument("--before", default=BEFORE, help="old revision to compare ('': none)")
    parser.add_argument("--steps", type=int, default=20000, help="steps through fmpy")
    parser.add_argument("--host-steps", type=int, default=2_000_000, help="steps in the C host")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--name", help=argparse.SUPPRESS)
    parser.add_argument("--folder", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:  # the old revision's python side, in its own process
        args.folder.mkdir(parents=True, exist_ok=True)
        result = python_side(args.model, args.name, args.folder, args.steps, args.repeats)
        args.worker.write_text(json.dumps(result))
        return

    report = {
        "what": "ROM FMU steps per second (median of repeats), before and after, against the "
        "goals of issue 17.4; max |FMU - rom.simulate| / max |rom.simulate|",
        "command": "python3 " + " ".join(["benchmarks/bench_native_rom.py", *sys.argv[1:]]),
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} shared "
        "cores (other work running): noisy",
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "load_average_start": load(),
        "steps_fmpy": args.steps,
        "steps_c_host": args.host_steps,
        "repeats": args.repeats,
        "before_revision": args.before or None,
        "after_revision": revision(),
        "before_measured_at_start": BEFORE_MEASURED,
        "goals_steps_per_s": GOALS,
    }
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        models = {"shipped": args.model or shipped_rom()}
        if args.synthetic:
            models["small"] = synthetic_rom(folder, "small", 3, 3, 3)
            models["ensemble"] = synthetic_rom(folder, "ensemble", 30, 10, 10)
        exe = compile_host(folder)
        tree = before_tree(args.before, folder) if args.before else None
        report["floors"] = floors(exe, folder, args)
        report["results"] = {
            name: measure(name, Path(path), exe, folder, tree, args)
            for name, path in models.items()
        }
    report["goals"] = goals(report["results"]["shipped"])
    report["load_average_end"] = load()
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(report, indent=2) + "\n")
    RESULTS.with_suffix(".md").write_text(markdown(report))
    print(markdown(report))
    print(f"wrote {RESULTS} and {RESULTS.with_suffix('.md')}")


if __name__ == "__main__":
    main()
