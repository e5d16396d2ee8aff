"""Campaigns on Dask (dask.distributed): independent CFD runs and Monte-Carlo ROM members as
tasks, on a local cluster by default or on an existing one (``scheduler="tcp://host:8786"``).

    with dask_executor(n_workers=2) as ex:          # LocalCluster, one thread per worker
        results = map_tasks(ex, run_case, [{"k": 0.5}, {"k": 0.6}])
        model = train_ensemble(u, y, sample_time=5e-4, executor=ex, input_delays=150, ...)

The executor is Dask's `concurrent.futures.Executor` (`Client.get_executor`), so everything
here also runs on any other Executor (or none: in this process). Workers are separate
processes with one thread each (numba, BLAS and OpenMP limited to one thread), so N workers use
N cores and two workers never fight over one core's caches.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Executor
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from solver.errors import ConfigError

#: environment of each local worker: one thread for every numerical library
WORKER_ENV = {
    "NUMBA_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}


def default_workers() -> int:
    """Local workers when none are asked for: one per CPU core."""
    return max(os.cpu_count() or 1, 1)


@contextmanager
def dask_executor(
    scheduler: str | None = None, n_workers: int | None = None, connect_timeout: float = 10.0
) -> Iterator[Executor]:
    """A Dask Executor: on the cluster at ``scheduler``, else on a new LocalCluster of
    ``n_workers`` single-threaded worker processes (default: one per core).

    The local cluster (no dashboard) is closed on exit; an existing cluster is left running.
    ``connect_timeout`` (s): how long to wait for the scheduler at ``scheduler``.
    """
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        if n_workers is not None:
            raise ConfigError(
                f"n_workers={n_workers!r} applies to a local cluster only; the cluster at "
                f"{scheduler!r} has its own workers"
            )
        try:
            client = Client(scheduler, timeout=f"{connect_timeout}s")
        except OSError as exc:
            raise ConfigError(f"no Dask scheduler answers at {scheduler!r}: {exc}") from exc
        try:
            yield client.get_executor()
        finally:
            client.close()
        return
    n = default_workers() if n_workers is None else n_workers
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ConfigError(f"n_workers={n_workers!r} is not allowed: need an integer >= 1")
    with (
        LocalCluster(
            n_workers=int(n),
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            env=WORKER_ENV,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client.get_executor()


def map_tasks(
    executor: Executor | None,
    func: Callable[..., Any],
    kwargs_list: Sequence[Mapping[str, Any]],
    on_done: Callable[[int, int], None] | None = None,
) -> list[Any]:
    """``[func(**kw) for kw in kwargs_list]``, as concurrent tasks when given an executor.

    Results come back in the order of ``kwargs_list``; ``on_done(n_done, n_total)`` is called
    as tasks finish. The first exception of a task is raised (after all have finished).
    """
    total = len(kwargs_list)
    if executor is None:
        results = []
        for i, kw in enumerate(kwargs_list):
            results.append(func(**kw))
            if on_done is not None:
                on_done(i + 1, total)
        return results
    from concurrent.futures import as_completed

    futures = [executor.submit(func, **kw) for kw in kwargs_list]
    for done, _ in enumerate(as_completed(futures), start=1):
        if on_done is not None:
            on_done(done, total)
    return [f.result() for f in futures]


def train_ensemble(
    u: np.ndarray | Sequence[np.ndarray],
    y: np.ndarray | Sequence[np.ndarray],
    *,
    sample_time: float,
    executor: Executor | None = None,
    checkpoint: str | Path | None = None,
    **hyperparameters: Any,
):
    """A trained `rom.NfmMlpRom` whose Monte-Carlo members are trained as separate tasks on
    ``executor`` (bit for bit the model of the plain fit: tests/test_campaign.py).

    ``checkpoint``: an HDF5 file keeping each finished member, so a campaign interrupted by
    Ctrl-C or a crash trains only the missing members when called again (`rom.checkpoint`).
    """
    from rom import NfmMlpRom

    model = NfmMlpRom(**hyperparameters)
    return model.fit(u, y, sample_time=sample_time, executor=executor, checkpoint=checkpoint)
