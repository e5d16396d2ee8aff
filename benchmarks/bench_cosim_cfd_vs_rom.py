"""Wall time per physical step of the buzz co-simulation with CFD vs ROM aerodynamics (the
paper's speed-up, Section 5; issue 5 goal: >= 10^4).

    python3 benchmarks/bench_cosim_cfd_vs_rom.py [--model rom.h5] [--cfd-steps 6]
                                                 [--rom-steps 4000] [--repeats 3]
                                                 [--cfd-grid coarse|medium|fine]
                                                 [--cfd-models euler,rans-sa]

Same case for all: hinge FMU (I_H = 0.554, k = 0) + aero FMU at M 0.82, alpha -1 deg,
delta_start = 4 deg, h = 5e-4 s, Gauss-Seidel (`cosim.coupling.buzz.run_buzz`). Time per step is
taken between the first and the last step (the CFD FMU's grid and steady solution, and the FMU
loading, are reported apart as set-up). The ROM: --model, else the shipped default ROM,
else a synthetic stand-in trained here (10 members, m = n = 30; it says so in the output).
ROM loops: the pythonfmu hinge with the pythonfmu ROM FMU (`buzzsim cosim --aero rom`), with
the native C ROM FMU (`buzzsim cosim --rom-native`), and the C hinge with the C ROM FMU
(`cosim.export.native_hinge`, `cosim.export.native_rom`), when a C compiler builds them. CFD: each
flow model of --cfd-models on --cfd-grid (Euler; URANS-SA, the paper's fidelity, with its
line-implicit pseudo-time defaults), 30 sub-iterations at most, a few steps (one run each).
ROM: median of the repeats, interleaved. The 2 cores are shared with other work: noisy (load
averages recorded).
Writes benchmarks/results/bench_cosim_cfd_vs_rom.json (bench_cosim_cfd_vs_rom_<grid>.json for
--cfd-grid medium / fine).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

RESULTS_DIR = Path(__file__).resolve().parent / "results"


def timed_run(aero_fmu: Path, hinge_fmu: Path, steps: int) -> dict[str, float]:
    from cosim.coupling.buzz import run_buzz

    stamps: dict[int, float] = {}

    def on_step(done: int, total: int) -> None:
        if done in (1, total):
            stamps[done] = time.perf_counter()

    start = time.perf_counter()
    result = run_buzz(aero_fmu, t_end=steps * 5e-4, step=5e-4, hinge_fmu=hinge_fmu, on_step=on_step)
    if result.status != "completed":
        raise RuntimeError(result.message)
    per_step = (stamps[steps] - stamps[1]) / (steps - 1)
    setup = stamps[1] - start - per_step
    return {"s_per_step": per_step, "setup_s": setup}


def rom_model(folder: Path, given: Path | None) -> tuple[Path, str]:
    if given is not None:
        return given, f"given: {given}"
    from rom.data import default_model_path
    from rom.errors import RomFileError

    try:
        return default_model_path(), "the shipped default ROM"
    except RomFileError:
        import sys

        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from rom_cases import synthetic_rom

        return (
            synthetic_rom(folder, "ensemble", 30, 10, 10),
            "synthetic stand-in (no shipped ROM yet): 10 members, m = n = 30",
        )


def native_fmus(folder: Path, model: Path) -> tuple[Path, Path] | None:
    """The C hinge and ROM FMUs of issue 7 (None without a C compiler)."""
    from cosim.export.native_build import NativeBuildError
    from cosim.export.native_hinge import build_native_hinge_fmu
    from cosim.export.native_rom import build_native_rom_fmu

    try:
        hinge = build_native_hinge_fmu(folder / "hinge_native.fmu")
        rom_fmu = build_native_rom_fmu(model, folder / "rom_native.fmu")
    except NativeBuildError as exc:
        print(f"native FMUs not built: {exc}")
        return None
    return hinge, rom_fmu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", type=Path, default=None)
    parser.add_argument("--cfd-steps", type=int, default=6)
    parser.add_argument("--rom-steps", type=int, default=4000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cfd-grid", default="coarse", help="CFD grid level")
    parser.add_argument("--cfd-models", default="euler,rans-sa", help="comma-separated")
    args = parser.parse_args()

    from cosim.export.fmu_build import build_fmu

    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        model, model_note = rom_model(folder, args.model)
        hinge = build_fmu("hinge", folder / "hinge.fmu")
        rom_fmu = build_fmu("rom", folder / "rom.fmu", resources={"rom_model.h5": model})
        loops = {"pythonfmu hinge + pythonfmu ROM": (rom_fmu, hinge)}
        native = native_fmus(folder, model)
        if native is not None:
            c_hinge, c_rom = native
            loops["pythonfmu hinge + C ROM (--rom-native)"] = (c_rom, hinge)
            loops["C hinge + C ROM"] = (c_rom, c_hinge)
        rom_runs: dict[str, list[dict[str, float]]] = {key: [] for key in loops}
        for _ in range(args.repeats):  # interleaved: every loop once per round
            for key, (aero, hinge_fmu) in loops.items():
                rom_runs[key].append(timed_run(aero, hinge_fmu, args.rom_steps))
        rom = {
            key: {k: statistics.median(r[k] for r in runs) for k in runs[0]}
            for key, runs in rom_runs.items()
        }
        cfd = {}
        for flow_model in args.cfd_models.split(","):
            parameters = {"grid": args.cfd_grid, "model": flow_model}
            cfd_fmu = build_fmu("cfd", folder / f"cfd_{flow_model}.fmu", parameters=parameters)
            cfd[f"{flow_model} {args.cfd_grid}"] = timed_run(cfd_fmu, hinge, args.cfd_steps)

    speedup = {c: {r: cfd[c]["s_per_step"] / rom[r]["s_per_step"] for r in rom} for c in cfd}
    report = {
        "load_average_1_5_15min_before": load_before,
        "load_average_1_5_15min_after": os.getloadavg(),
        "what": "wall s per physical step (5e-4 s) of the buzz co-simulation, same case",
        "rom_model": model_note,
        "cfd": {k: {**v, "steps": args.cfd_steps} for k, v in cfd.items()},
        "rom": {k: {**v, "steps": args.rom_steps, "repeats": args.repeats} for k, v in rom.items()},
        "speedup_per_step": speedup,
        "goal": 1e4,
        "meets_goal": [f"{c} vs {r}" for c in cfd for r in rom if speedup[c][r] >= 1e4],
        "paper": "ROM vs CFD: ~2 orders of magnitude (Zahn & Breitsamter 2020, Section 5)",
        "note": "2 shared cores: noisy; CFD set-up = grid + steady solution (+ numba load)",
    }
    print(f"load average before {load_before}, after {report['load_average_1_5_15min_after']}")
    print(f"ROM: {model_note}")
    for key, value in rom.items():
        print(
            f"  ROM loop {key:40s} {value['s_per_step'] * 1e6:8.1f} us/step, "
            f"set-up {value['setup_s']:.2f} s"
        )
    for key, value in cfd.items():
        print(f"  CFD {key:45s} {value['s_per_step']:8.3f} s/step, set-up {value['setup_s']:.1f} s")
    print("speed-up per physical step (goal 1e4):")
    for c, row in speedup.items():
        for r, ratio in row.items():
            print(f"  {c:15s} / {r:40s} {ratio:9.0f}{'  meets 1e4' if ratio >= 1e4 else ''}")
    suffix = "" if args.cfd_grid == "coarse" else f"_{args.cfd_grid}"
    results = RESULTS_DIR / f"bench_cosim_cfd_vs_rom{suffix}.json"
    results.parent.mkdir(parents=True, exist_ok=True)
    results.write_text(json.dumps(report, indent=2))
    print(f"wrote {results}")


if __name__ == "__main__":
    main()
