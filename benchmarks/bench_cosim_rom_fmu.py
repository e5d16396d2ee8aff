"""ROM FMU steps per second through fmpy (issue 5 goal: >= 50,000): the pythonfmu ROM FMU and
the native C ROM FMU (`buzzsim fmu build rom --native`), beside the ROM stepper alone in
Python and a trivial pythonfmu FMU (C_MH = -a delta: the ceiling of the pythonfmu + fmpy call
path, whatever the model costs).

    python3 benchmarks/bench_cosim_rom_fmu.py [--model rom.h5] [--steps 20000] [--repeats 5]

Without --model it uses the shipped default ROM (rom/data, trained on CFD: 10 members x 20
local models, m = 1, n = 7) when the checkout has it, and trains two synthetic ROMs here (a
2nd-order nonlinear response, APRBS input): "small" (m = n = 3, 3 members) and "ensemble"
(m = n = 30, <= 10 local models, 10 members). One step = fmi2SetReal(delta) +
fmi2DoStep(h = T_s) + fmi2GetReal(C_MH), through `cosim.coupling.fmu_instance.FmuInstance`'s scalar
path (prepared ctypes buffers: what `cosim.coupling.master` uses) and, for the pythonfmu FMUs,
through fmpy's list API (setReal/doStep/getReal). The repeats are interleaved (each round times
every row once), so the ratios within a run compare like with like under the same load. Median and
best of the repeats; the 2 cores are shared with other work: noisy (load averages recorded).
Writes benchmarks/results/bench_cosim_rom_fmu.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time
from functools import partial
from pathlib import Path

import numpy as np
from rom_cases import shipped_rom, synthetic_rom

RESULTS = Path(__file__).resolve().parent / "results" / "bench_cosim_rom_fmu.json"


def time_stepper(model_path: Path, u: np.ndarray) -> float:
    import rom

    stepper = rom.NfmMlpRom.load(model_path).stepper()
    stepper.step(u[0])  # compiled code loaded before the clock starts
    stepper.reset()
    start = time.perf_counter()
    for x in u:
        stepper.step(x)
    return (time.perf_counter() - start) / len(u)


def time_fmu(fmu: Path, u: np.ndarray, api: str) -> float:
    """Seconds per step of delta -> C_MH through fmpy, `api` "scalar" or "fmpy-list"."""
    from cosim.coupling.fmu_instance import FmuInstance

    with FmuInstance(fmu, "bench") as inst:
        inst.initialize(0.0)
        vi, vo = inst.vr("delta"), inst.vr("C_MH")
        h = 5e-4
        raw = inst._fmu
        start = time.perf_counter()
        if api == "scalar":
            for n, x in enumerate(u):
                inst.set_scalar(vi, x)
                inst.do_step(n * h, h)
                inst.get_scalar(vo)
        else:
            for n, x in enumerate(u):
                raw.setReal([vi], [x])
                raw.doStep(n * h, h)
                raw.getReal([vo])
        return (time.perf_counter() - start) / len(u)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", type=Path, action="append", help="trained ROM HDF5")
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()


    from cosim.export.fmu_build import build_fmu
    from cosim.export.native_rom import build_native_rom_fmu

    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        models = {p.stem: p for p in (args.model or [])}
        if not models:
            shipped = shipped_rom()
            if shipped is not None:
                models["shipped"] = shipped
            models["small"] = synthetic_rom(folder, "small", 3, 3, 3)
            models["ensemble"] = synthetic_rom(folder, "ensemble", 30, 10, 10)
        u = 0.1 * np.sin(np.arange(args.steps) * 0.05)
        trivial = build_fmu("linear-aero", folder / "trivial.fmu")
        timers = {
            "trivial pythonfmu FMU (scalar)": partial(time_fmu, trivial, u, "scalar"),
            "trivial pythonfmu FMU (fmpy-list)": partial(time_fmu, trivial, u, "fmpy-list"),
        }
        for name, path in models.items():
            fmu = build_fmu("rom", folder / f"{name}.fmu", resources={"rom_model.h5": path})
            native = build_native_rom_fmu(path, folder / f"{name}_native.fmu")
            timers |= {
                f"ROM {name}: RomStepper.step in Python": partial(time_stepper, path, u),
                f"ROM {name}: pythonfmu FMU (scalar)": partial(time_fmu, fmu, u, "scalar"),
                f"ROM {name}: pythonfmu FMU (fmpy-list)": partial(time_fmu, fmu, u, "fmpy-list"),
                f"ROM {name}: native C FMU (scalar)": partial(time_fmu, native, u, "scalar"),
            }
        rows: dict[str, list[float]] = {key: [] for key in timers}
        for _ in range(args.repeats):  # interleaved: every row once per round
            for key, timer in timers.items():
                rows[key].append(timer())

    report = {
        "load_average_1_5_15min_before": load_before,
        "load_average_1_5_15min_after": os.getloadavg(),
        "what": "seconds per step and steps per second: median and best of the repeats",
        "steps": args.steps,
        "repeats": args.repeats,
        "machine": f"{platform.processor() or platform.machine()}, shared 2-core box: noisy",
        "goal_steps_per_s": 50000,
        "results": {
            k: {
                "s_per_step_median": statistics.median(v),
                "steps_per_s_median": 1.0 / statistics.median(v),
                "steps_per_s_best": 1.0 / min(v),
            }
            for k, v in rows.items()
        },
    }
    print(f"load average before {load_before}, after {report['load_average_1_5_15min_after']}")
    for key, value in rows.items():
        med = statistics.median(value)
        print(
            f"{key:52s} {med * 1e6:7.2f} us/step {1.0 / med:8.0f} steps/s "
            f"(best {1.0 / min(value):8.0f})"
        )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(report, indent=2))
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
