"""Speed-up of a Dask campaign with 2 local workers against 1 (cosim.study.campaign, issue 6).

Two campaigns of independent tasks, each run on a LocalCluster of 1 and of 2 single-threaded
workers (both clusters are started and warmed up before the clock starts, and the 1- and
2-worker runs alternate so that both see the same outside load):

* CFD: ``N_CFD`` forced harmonic runs (coarse grid, k = 0.5 .. 0.8, ``CFD_STEPS`` steps after a
  steady start of ``STEADY_ITER`` iterations) through `cosim.study.reproduce_cfd.forced_run`;
* ROM: the ``N_MC`` Monte-Carlo members of an NFM-MLP ensemble
(`cosim.study.campaign.train_ensemble`)
  on a synthetic APRBS data set of ``ROM_SAMPLES`` samples with m = n = ``ROM_DELAYS``.

Each is repeated ``REPEATS`` times; the median wall time and the speed-up t(1) / t(2) are
printed and written to benchmarks/results/bench_dask_campaign.{json,md}. The ideal speed-up is
2 on 2 free cores; the machine's 2 cores are shared with other jobs, so the figures are noisy
(the load average is recorded with them).

    python3 benchmarks/bench_dask_campaign.py
"""

from __future__ import annotations

import json
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from cosim.study.campaign import dask_executor, map_tasks, train_ensemble
from cosim.study.reproduce_cfd import forced_run
from cosim.study.reproduce_stages import harmonic_signal

N_CFD = 4
CFD_STEPS = 40
STEADY_ITER = 300
N_MC = 4
ROM_SAMPLES = 6000
ROM_DELAYS = 50
REPEATS = 3
RESULTS = Path(__file__).resolve().parent / "results"


def cfd_task(k_red: float, checkpoint: str) -> float:
    """One forced harmonic CFD run; returns its final C_MH (so the work cannot be skipped)."""
    delta = harmonic_signal(k_red, -12.0, 9.0, periods=1.0, dt=5e-4)[: CFD_STEPS + 1]
    run = forced_run(
        {"grid": "coarse", "steady_max_iter": STEADY_ITER}, delta, Path(checkpoint),
        checkpoint_every=10**6,
    )  # fmt: skip
    return float(run["CMH"][-1])


def cfd_campaign(executor, tmp: Path) -> list[float]:
    kwargs = [
        {"k_red": k, "checkpoint": str(tmp / f"ck_{i}_{time.monotonic_ns()}.h5")}
        for i, k in enumerate(np.linspace(0.5, 0.8, N_CFD))
    ]
    return map_tasks(executor, cfd_task, kwargs)


def rom_campaign(executor) -> np.ndarray:
    import rom
    from rom.systems import duffing

    u = np.radians(rom.aprbs(ROM_SAMPLES, -12.0, 12.0, 15, 120, seed=5))
    y = -0.2 * duffing(u)
    model = train_ensemble(
        u, y, sample_time=5e-4, executor=executor, input_delays=ROM_DELAYS,
        output_delays=ROM_DELAYS, n_monte_carlo=N_MC, random_state=1,
    )  # fmt: skip
    return model.simulate(u[:500])


def timed(func, *args) -> tuple[float, object]:
    start = time.perf_counter()
    out = func(*args)
    return time.perf_counter() - start, out


def main() -> dict:
    results: dict = {
        "settings": {
            "n_cfd": N_CFD,
            "cfd_steps": CFD_STEPS,
            "steady_iter": STEADY_ITER,
            "n_mc": N_MC,
            "rom_samples": ROM_SAMPLES,
            "rom_delays": ROM_DELAYS,
            "repeats": REPEATS,
            "cpu_count": os.cpu_count(),
        },
        "load_average_before": os.getloadavg(),
    }
    with (
        tempfile.TemporaryDirectory() as tmp,
        dask_executor(n_workers=1) as ex1,
        dask_executor(n_workers=2) as ex2,
    ):
        executors = {1: ex1, 2: ex2}
        for ex in executors.values():  # warm-up: numba caches, imports in the workers
            cfd_campaign(ex, Path(tmp))
            rom_campaign(ex)
        for name, func in (("cfd", cfd_campaign), ("rom", rom_campaign)):
            outputs: dict[int, list[np.ndarray]] = {1: [], 2: []}
            for workers in (1, 2):
                results[f"{name}_workers{workers}_s"] = []
            for _ in range(REPEATS):  # 1 and 2 workers alternate, so both see the same load
                for workers, ex in executors.items():
                    args = (ex, Path(tmp)) if name == "cfd" else (ex,)
                    t, out = timed(func, *args)
                    results[f"{name}_workers{workers}_s"].append(t)
                    outputs[workers].append(np.asarray(out))
            for workers, outs in outputs.items():
                for out in outs[1:]:  # the same numbers on every repeat
                    np.testing.assert_array_equal(out, outs[0])
                results[f"{name}_workers{workers}_output"] = outs[0].tolist()[:4]
    for name in ("cfd", "rom"):
        t1 = statistics.median(results[f"{name}_workers1_s"])
        t2 = statistics.median(results[f"{name}_workers2_s"])
        results[f"{name}_speedup"] = t1 / t2
        np.testing.assert_allclose(
            results[f"{name}_workers1_output"], results[f"{name}_workers2_output"], rtol=0
        )
    results["load_average_after"] = os.getloadavg()
    return results


def write(results: dict) -> None:
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "bench_dask_campaign.json").write_text(json.dumps(results, indent=1))
    s = results["settings"]
    lines = [
        "# Dask campaign: 2 local workers against 1 (benchmarks/bench_dask_campaign.py)",
        "",
        f"Median of {s['repeats']} runs each; {s['cpu_count']} cores shared with other jobs "
        f"(load average {results['load_average_before'][0]:.1f} before, "
        f"{results['load_average_after'][0]:.1f} after): noisy. Same outputs on 1 and 2 workers.",
        "",
        "| campaign | 1 worker [s] | 2 workers [s] | speed-up |",
        "| --- | --- | --- | --- |",
    ]
    labels = {
        "cfd": f"{s['n_cfd']} forced CFD runs (coarse, {s['steady_iter']} steady it. + "
        f"{s['cfd_steps']} steps)",
        "rom": f"{s['n_mc']} ROM members (m = n = {s['rom_delays']}, {s['rom_samples']} samples)",
    }
    for name, label in labels.items():
        t1 = statistics.median(results[f"{name}_workers1_s"])
        t2 = statistics.median(results[f"{name}_workers2_s"])
        lines.append(f"| {label} | {t1:.2f} | {t2:.2f} | {results[f'{name}_speedup']:.2f} |")
    (RESULTS / "bench_dask_campaign.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    write(main())
