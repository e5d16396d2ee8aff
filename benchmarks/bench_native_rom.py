"""Native (C) ROM FMU steps per second: in a plain C host (goal >= 1e6 steps/s) and through
fmpy, beside the pythonfmu ROM FMU through fmpy and the numba stepper, for the same models.

    python3 benchmarks/bench_native_rom.py [--model rom.h5] [--steps 20000] [--repeats 5]

Without --model it trains synthetic ROMs here (2nd-order nonlinear response, APRBS input):
"small" (m = n = 3, <= 3 local models, 3 members), "ensemble" (m = n = 30, <= 10 local models,
10 members), and writes "paper_size" (m = n = 150, 20 local models, 10 members: the paper's
configuration, random weights, for timing only; see `paper_size_rom`), plus "shipped" (the
default ROM of rom/data, trained on CFD) when it exists.
One step = fmi2SetReal(delta) + fmi2DoStep(h = T_s) + fmi2GetReal(C_MH, C_MH_std) in the C
host (tests/c_host/fmu_host.c, `bench` mode, no Python in the process), and set_scalar +
do_step + get_scalar through `cosim.coupling.fmu_instance.FmuInstance` (fmpy's FMU2Slave, prepared
ctypes buffers) for both FMUs. Each model's native outputs are checked against
`rom.simulate` on the benchmark input (max |difference| / max |C_MH| reported).
Median of the repeats; the machine's 2 cores are shared with other work, so timings are noisy.
Writes benchmarks/results/bench_native_rom.json.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import subprocess
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np
from rom_cases import shipped_rom, synthetic_rom  # the same ROMs as the pythonfmu bench

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results" / "bench_native_rom.json"
HOST = ROOT / "tests" / "c_host" / "fmu_host.c"
DT = 5e-4


def paper_size_rom(folder: Path, small: Path) -> Path:
    """A model file of the paper's size (10 members x 20 local models, m = n = 150, MLP (5, 2),
    d = 2) with random weights of stable magnitude, for timing only: the trained `small` file
    with its datasets replaced (layout: rom.persistence). Timing does not depend on the values;
    training this size takes minutes."""
    import shutil

    import h5py

    j, m_lm, m, n, d, h1, h2 = 10, 20, 150, 150, 2, 5, 2
    rng = np.random.default_rng(0)
    path = folder / "paper_size.h5"
    shutil.copyfile(small, path)
    with h5py.File(path, "r+") as f:
        p = f["premise_signal"].shape[0]
        weights = rng.normal(scale=0.002, size=(j, m_lm, m + n + 2))
        weights[:, :, m + 2] = 0.5  # y(k-1): a stable first-order recurrence
        d_in = 2 * d + 2
        data = {
            "input_delays": np.int64(m),
            "output_delays": np.int64(n),
            "mlp_delays": np.int64(d),
            "n_local_models": np.full(j, m_lm, dtype=np.int64),
            "centers": rng.normal(size=(j, m_lm, p)),
            "sigmas": rng.uniform(0.5, 1.5, size=(j, m_lm, p)),
            "lm_weights": weights,
            "nfm_val_losses": np.full((j, m_lm), 0.1),
            "mlp_w1": rng.normal(scale=0.1, size=(j, h1, d_in)),
            "mlp_b1": rng.normal(scale=0.1, size=(j, h1)),
            "mlp_w2": rng.normal(scale=0.1, size=(j, h2, h1)),
            "mlp_b2": rng.normal(scale=0.1, size=(j, h2)),
            "mlp_w3": rng.normal(scale=0.1, size=(j, h2)),
            "mlp_b3": rng.normal(scale=0.1, size=j),
            "mlp_in_offset": np.zeros((j, d_in)),
            "mlp_in_scale": np.ones((j, d_in)),
            "mlp_out_offset": np.zeros(j),
            "mlp_out_scale": np.full(j, 0.1),
            "mlp_active": np.ones(j, dtype=np.int64),
        }
        for name, value in data.items():
            del f[name]
            f.create_dataset(name, data=value)
        f.attrs["mlp_hidden"] = np.array([h1, h2], dtype=np.int64)
    return path


def compile_host(folder: Path) -> Path:
    from cosim.export.native_build import fmi_headers_dir

    exe = folder / "fmu_host"
    subprocess.run(
        ["gcc", "-std=c99", "-O2", f"-I{fmi_headers_dir()}", "-o", str(exe), str(HOST), "-ldl"],
        check=True,
    )
    return exe


def host_steps_per_s(exe: Path, fmu: Path, folder: Path, steps: int) -> float:
    """Steps per second of the `bench` mode of the C host (staircase input)."""
    unzip = folder / fmu.stem
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unzip)
        guid = z.read("modelDescription.xml").decode().split('guid="')[1].split('"')[0]
    lib = next((unzip / "binaries" / "linux64").glob("*.so"))
    done = subprocess.run(
        [str(exe), "bench", str(lib), guid, repr(DT), str(steps)],
        capture_output=True, text=True, check=True, env={"PATH": "/usr/bin"},
    )  # fmt: skip
    assert "libpython: no" in done.stdout
    line = next(x for x in done.stdout.splitlines() if x.startswith("steps per second"))
    return float(line.split(":")[1])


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
    start = time.perf_counter()
    for x in u:
        stepper.step(x)
    return (time.perf_counter() - start) / u.size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", type=Path, action="append", help="trained ROM HDF5")
    parser.add_argument("--steps", type=int, default=20000, help="steps through fmpy")
    parser.add_argument("--host-steps", type=int, default=2_000_000, help="steps in the C host")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    import rom
    from cosim.export.fmu_build import build_fmu
    from cosim.export.native_rom import build_native_rom_fmu

    rows: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        models = {p.stem: p for p in (args.model or [])}
        if not models:
            models = {
                "small": synthetic_rom(folder, "small", 3, 3, 3),
                "ensemble": synthetic_rom(folder, "ensemble", 30, 10, 10),
            }
            models["paper_size"] = paper_size_rom(folder, models["small"])
            shipped = shipped_rom()
            if shipped is not None:
                models["shipped"] = shipped
        exe = compile_host(folder)
        u = rom.aprbs(args.steps, -0.2, 0.15, 2, 60, seed=3)
        for name, path in models.items():
            model = rom.NfmMlpRom.load(path)
            native = build_native_rom_fmu(path, folder / f"{name}_native.fmu")
            python = build_fmu("rom", folder / f"{name}.fmu", resources={"rom_model.h5": path})
            host = [host_steps_per_s(exe, native, folder, args.host_steps) for _ in range(3)]
            nat = [fmpy_run(native, u) for _ in range(args.repeats)]
            pyf = [fmpy_run(python, u)[0] for _ in range(args.repeats)]
            stp = [stepper_s_per_step(path, u) for _ in range(args.repeats)]
            ref = model.simulate(u)
            rel = np.max(np.abs(nat[0][1] - ref)) / np.max(np.abs(ref))
            rows[name] = {
                "members": int(model.n_local_models_.size),
                "local_models": [int(x) for x in model.n_local_models_],
                "delays_m_n": [int(model.input_delays), int(model.output_delays)],
                "native_C_host_steps_per_s": statistics.median(host),
                "native_fmpy_steps_per_s": 1.0 / statistics.median(t for t, _ in nat),
                "pythonfmu_fmpy_steps_per_s": 1.0 / statistics.median(pyf),
                "numba_stepper_steps_per_s": 1.0 / statistics.median(stp),
                "native_vs_rom_simulate_max_rel_diff": float(rel),
            }
    report = {
        "what": "ROM steps per second (median of repeats): native C FMU in a C host and via "
        "fmpy, pythonfmu FMU via fmpy, numba stepper; max |native - rom.simulate| / max |rom|",
        "steps_fmpy": args.steps,
        "steps_c_host": args.host_steps,
        "repeats": args.repeats,
        "machine": f"{platform.processor() or platform.machine()}, shared 2-core box: noisy",
        "goal_c_host_steps_per_s": 1e6,
        "results": rows,
    }
    header = (
        f"{'model':10s} {'C host':>12s} {'native/fmpy':>12s} {'pythonfmu':>12s} {'stepper':>12s}"
    )
    print(header + "   max rel diff   (steps/s)")
    for name, r in rows.items():
        figures = [
            r["native_C_host_steps_per_s"],
            r["native_fmpy_steps_per_s"],
            r["pythonfmu_fmpy_steps_per_s"],
            r["numba_stepper_steps_per_s"],
        ]
        cells = " ".join(f"{x:12.0f}" for x in figures)
        print(f"{name:10s} {cells}   {r['native_vs_rom_simulate_max_rel_diff']:.1e}")
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(report, indent=2))
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
