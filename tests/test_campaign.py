"""Campaigns on Dask (cosim.study.campaign): tasks come back in order with the results of the plain
loop, on a real LocalCluster; Monte-Carlo members trained as tasks give exactly the ensemble
that rom.NfmMlpRom.fit trains; a wrong scheduler address is a clear error."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import rom
from cosim.study.campaign import dask_executor, map_tasks, train_ensemble
from cosim.study.reproduce_stages import harmonic_signal
from rom.systems import hammerstein
from solver.errors import ConfigError

HYPER = {"input_delays": 4, "output_delays": 4, "max_local_models": 3, "n_monte_carlo": 3,
         "mlp_hidden": (3, 2), "random_state": 7}  # fmt: skip


def _data():
    u = rom.aprbs(900, -1.0, 1.0, 4, 30, seed=3)
    return u, hammerstein(u)


def power(base: float, exponent: int) -> float:
    return base**exponent


def test_map_tasks_keeps_order_and_reports_progress():
    kwargs = [{"base": 2.0, "exponent": e} for e in range(6)]
    seen = []
    assert map_tasks(None, power, kwargs, on_done=lambda d, n: seen.append((d, n))) == [
        2.0**e for e in range(6)
    ]
    assert seen[-1] == (6, 6)
    with ThreadPoolExecutor(2) as ex:
        assert map_tasks(ex, power, kwargs) == [2.0**e for e in range(6)]


def test_members_as_tasks_equal_the_rom_fit_bit_for_bit():
    u, y = _data()
    reference = rom.NfmMlpRom(**HYPER).fit(u, y, sample_time=1e-3)
    with ThreadPoolExecutor(2) as ex:
        model = train_ensemble(u, y, sample_time=1e-3, executor=ex, **HYPER)
    np.testing.assert_array_equal(model.simulate(u), reference.simulate(u))
    assert model.y_init_ == reference.y_init_
    assert model.sample_time_ == 1e-3
    assert list(model.n_local_models_) == list(reference.n_local_models_)


def test_local_dask_cluster_runs_tasks_and_members():
    u, y = _data()
    reference = rom.NfmMlpRom(**HYPER).fit(u, y, sample_time=1e-3)
    with dask_executor(n_workers=2) as ex:
        # a module-level function the workers import (the test module is not importable there)
        kwargs = [{"k_red": k, "delta_min_deg": -2.0, "delta_max_deg": 3.0, "periods": 1.0,
                   "dt": 1e-3} for k in (0.5, 0.6, 0.7)]  # fmt: skip
        for got, kw in zip(map_tasks(ex, harmonic_signal, kwargs), kwargs, strict=True):
            np.testing.assert_array_equal(got, harmonic_signal(**kw))
        model = train_ensemble(u, y, sample_time=1e-3, executor=ex, **HYPER)
    np.testing.assert_array_equal(model.simulate(u), reference.simulate(u))


def test_bad_cluster_settings_are_clear_errors():
    with pytest.raises(ConfigError, match=r"no Dask scheduler answers at 'tcp://127\.0\.0\.1:9'"):
        with dask_executor("tcp://127.0.0.1:9", connect_timeout=1.0):
            pass
    with pytest.raises(ConfigError, match="n_workers=0 is not allowed"):
        with dask_executor(n_workers=0):
            pass
    with pytest.raises(ConfigError, match="applies to a local cluster only"):
        with dask_executor("tcp://127.0.0.1:9", n_workers=2):
            pass
