"""Master overhead per communication step, without the FMUs' own work.

    python3 benchmarks/bench_cosim_master.py [--steps 20000] [--repeats 5]

The loop hinge FMU + linear-aero FMU (3 connections, 5 recorded variables) is run by
`cosim.coupling.master.cosimulate` (Gauss-Seidel, Jacobi, and Gauss-Seidel iterated: get/set FMU
state per step); then the same FMI calls (per step and FMU: one fmi2SetReal of its inputs, one
fmi2DoStep, one fmi2GetReal of its outputs) are made in a bare loop on the same FMUs.
Overhead = (master - bare) / steps. Median of the repeats; the 2 cores of this machine are
shared with other work, so timings are noisy.
Writes benchmarks/results/bench_cosim_master.json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results" / "bench_cosim_master.json"


def bare_loop(hinge: Path, aero: Path, steps: int, h: float) -> float:
    """The master's FMI calls without the master (the same batching: per FMU and step one
    fmi2SetReal of its inputs, fmi2DoStep, one fmi2GetReal of its outputs): s per step."""
    from cosim.coupling.fmu_instance import FmuInstance

    with FmuInstance(hinge, "hinge") as fh, FmuInstance(aero, "aero") as fa:
        fh.initialize(0.0)
        fa.initialize(0.0)
        fh.prepare_io([fh.vr("C_MH")], [fh.vr(n) for n in ("delta", "delta_dot", "M_H")])
        fa.prepare_io([fa.vr("delta"), fa.vr("delta_dot")], [fa.vr("C_MH"), fa.vr("delta")])
        out_h, out_a = fh.get_outputs(), fa.get_outputs()
        start = time.perf_counter()
        for n in range(steps):
            t = n * h
            fh.set_inputs([out_a[0]])
            fh.do_step(t, h)
            out_h = fh.get_outputs()
            fa.set_inputs(out_h[:2])
            fa.do_step(t, h)
            out_a = fa.get_outputs()
        return (time.perf_counter() - start) / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    from cosim.coupling.master import Connection, FmuSpec, MasterOptions, cosimulate
    from cosim.export.fmu_build import build_fmu

    h = 5e-4
    with tempfile.TemporaryDirectory() as tmp:
        hinge = build_fmu("hinge", Path(tmp) / "hinge.fmu", parameters={"delta_start": 0.05})
        aero = build_fmu("linear-aero", Path(tmp) / "aero.fmu")
        fmus = [FmuSpec("hinge", hinge), FmuSpec("aero", aero)]
        connections = [
            Connection("hinge.delta", "aero.delta"),
            Connection("hinge.delta_dot", "aero.delta_dot"),
            Connection("aero.C_MH", "hinge.C_MH"),
        ]
        record = ("hinge.delta", "hinge.delta_dot", "hinge.M_H", "aero.C_MH", "aero.delta")
        cases = {
            "master gauss-seidel": ("gauss-seidel", False, args.steps),
            "master jacobi": ("jacobi", False, args.steps),
            "master gauss-seidel iterated": ("gauss-seidel", True, args.steps // 10),
        }
        runs: dict[str, list[float]] = {"bare FMI calls": [], **{k: [] for k in cases}}
        passes = 0.0
        for _ in range(args.repeats):  # interleaved rounds: load changes hit all alike
            runs["bare FMI calls"].append(bare_loop(hinge, aero, args.steps, h))
            for label, (scheme, iterate, steps) in cases.items():
                options = MasterOptions(
                    t_end=steps * h,
                    step=h,
                    scheme=scheme,
                    iterate=iterate,
                    tolerance=1e-12,
                    record=record,
                )
                result = cosimulate(fmus, connections, options)
                runs[label].append(result.wall_time / steps)
                if iterate:
                    passes = float(result.iterations.mean())

    rows = {k: {"median": statistics.median(v), "min": min(v)} for k, v in runs.items()}
    overhead = {}
    for label in ("master gauss-seidel", "master jacobi"):
        paired = [m - b for m, b in zip(runs[label], runs["bare FMI calls"], strict=True)]
        overhead[label] = {
            "median": statistics.median(paired),
            "min_master_minus_min_bare": rows[label]["min"] - rows["bare FMI calls"]["min"],
        }
    report = {
        "load_average_1_5_15min": os.getloadavg(),
        "what": "seconds per communication step, median and best of interleaved rounds; "
        "overhead = master - bare FMI calls (paired per round)",
        "steps": args.steps,
        "repeats": args.repeats,
        "note": "2 shared cores, other work running: noisy (see the load average); the best "
        "round is the least disturbed. The iterated run includes get/set/free FMU state and "
        "one pass per iteration, so it is not a pure overhead.",
        "results": rows,
        "iterated_passes_per_step": passes,
        "master_overhead_s_per_step": overhead,
    }
    for key, value in rows.items():
        print(
            f"{key:40s} median {value['median'] * 1e6:8.2f}  best {value['min'] * 1e6:8.2f} us/step"
        )
    print(f"iterated: {passes:.2f} passes per step")
    for key, value in overhead.items():
        print(
            f"overhead of {key:30s} median {value['median'] * 1e6:7.2f}  best-best "
            f"{value['min_master_minus_min_bare'] * 1e6:7.2f} us/step"
        )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(report, indent=2))
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
