"""Wall time of a buzz map (`cosim.study.buzz_map`, `buzzsim map`) against the issue's goal of
a 40 x 20 map in under 60 s on two cores.

The map of a ROM model file over Mach x I_H on a local Dask cluster of ``--workers``
single-threaded workers, with each of ``--kinds`` of ROM FMU: ``native`` (the C FMU, what
`buzzsim map` runs) and ``pythonfmu`` (what it ran for a Mach-scheduled ROM before the native
FMU ran the schedule), the kinds alternating within each repeat so that both see the same
load. Timed from the call to the finished map (cluster start and FMU unzipping included, the
FMU builds are cached before the clock starts); the median of the repeats per kind, and the
ratio pythonfmu / native. The load average before and after each run is recorded: the
machine is shared.

    python benchmarks/bench_buzz_map.py --rom docs/validation/mach_rom/rom_mach.h5 \
        --mach 0.80:0.83:40 --inertia 0.3:1.2:20 [--kinds native pythonfmu]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results" / "bench_buzz_map.json"


def main() -> None:
    from cosim.cli.map_cli import parse_axis
    from cosim.export.cache import cached_fmu, cached_native_rom_fmu, default_cache_dir
    from cosim.study.buzz_map import buzz_map
    from cosim.study.campaign import dask_executor
    from rom.validity import TrainingRecord

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rom", type=Path, required=True)
    parser.add_argument("--mach", default="0.80:0.83:40")
    parser.add_argument("--inertia", default="0.3:1.2:20")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--t-end", type=float, default=0.4)
    parser.add_argument("--kinds", nargs="+", choices=("native", "pythonfmu"),
                        default=["native", "pythonfmu"])  # fmt: skip
    args = parser.parse_args()
    record = TrainingRecord.read(args.rom)
    cache = default_cache_dir()
    fmus = {
        "native": lambda: cached_native_rom_fmu(args.rom, cache),
        "pythonfmu": lambda: cached_fmu("rom", cache, resources={"rom_model.h5": args.rom}),
    }
    fmus = {kind: fmus[kind]() for kind in args.kinds}
    machs, inertias = parse_axis(args.mach, "mach"), parse_axis(args.inertia, "inertia")
    runs: dict[str, list[dict]] = {kind: [] for kind in fmus}
    for _ in range(args.repeats):
        for kind, fmu in fmus.items():
            before = os.getloadavg()
            start = time.perf_counter()
            with dask_executor(n_workers=args.workers) as executor:
                bmap = buzz_map(fmu, machs, inertias, t_end=args.t_end, executor=executor,
                                training=record)  # fmt: skip
            wall = time.perf_counter() - start
            runs[kind].append({"wall_s": wall, "load_before": before,
                               "load_after": os.getloadavg(),
                               "valid": int(bmap.fields["valid"].sum())})  # fmt: skip
            print(f"{kind}: {machs.size} x {inertias.size}: {wall:.1f} s, "
                  f"load {before[0]:.1f}", flush=True)  # fmt: skip
    medians = {kind: statistics.median(r["wall_s"] for r in rs) for kind, rs in runs.items()}
    median = medians[args.kinds[0]]
    out = {
        "what": "wall time of a buzz map: Dask LocalCluster start + every point's ROM FMU buzz "
                "loop (Gauss-Seidel, midpoint hold, native hinge FMU), median of repeats",
        "rom": str(args.rom), "scheduled": bool(record.schedule), "fmu_kind": args.kinds[0],
        "median_wall_s_per_kind": medians,
        "ratio_pythonfmu_over_native": (medians["pythonfmu"] / medians["native"]
                                        if len(medians) == 2 else None),
        "grid": [int(machs.size), int(inertias.size)], "t_end_s": args.t_end,
        "steps_per_point": round(args.t_end / 5e-4), "workers": args.workers,
        "median_wall_s": median, "s_per_point_per_worker": median * args.workers / machs.size
        / inertias.size, "goal_s": 60.0, "goal_met": median < 60.0, "runs": runs,
        "machine": "x86_64, 2 shared cores (other CFD jobs running: see the load)",
    }  # fmt: skip
    RESULTS.write_text(json.dumps(out, indent=1))
    print(json.dumps({k: out[k] for k in ("median_wall_s_per_kind", "goal_met")}))


if __name__ == "__main__":
    main()
