"""The reproduce pipeline's CFD runs and signals: resuming a forced and a free run from their
checkpoints gives the uninterrupted histories bit for bit; the APRBS and harmonic signals have
the properties their docstrings state.

The CFD runs are tiny (coarse grid, 50 steady iterations, 5 sub-iterations, a dozen steps):
they test the orchestration, not the flow.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.study.reproduce_cfd import forced_run, free_run
from cosim.study.reproduce_stages import harmonic_signal
from rom.signals import training_signal
from solver.errors import ConfigError

TINY = {"grid": "coarse", "steady_max_iter": 50, "subiter_max": 5}


class Interrupt(KeyboardInterrupt):
    pass


def _stop_at(step):
    def on_step(k, n):
        if k == step:
            raise Interrupt

    return on_step


def test_forced_run_resumes_bit_identically(tmp_path):
    delta = np.radians([0.0, 0.0, 1.0, 2.0, 3.0, 3.0, 2.0, 0.0, -2.0, -3.0, -3.0, -2.0])
    full = forced_run(TINY, delta, tmp_path / "full.h5", checkpoint_every=4)
    with pytest.raises(Interrupt):
        forced_run(TINY, delta, tmp_path / "ck.h5", checkpoint_every=4, on_step=_stop_at(7))
    resumed = forced_run(TINY, delta, tmp_path / "ck.h5", checkpoint_every=4)
    for name in ("delta", "CL", "CD", "CM", "CMH"):
        np.testing.assert_array_equal(resumed[name], full[name])
    np.testing.assert_array_equal(resumed["delta"], delta)
    assert np.all(np.isfinite(full["CMH"]))
    np.testing.assert_allclose(resumed["t"], np.arange(delta.size) * 5e-4, rtol=0, atol=1e-15)


def test_free_run_resumes_bit_identically_with_the_aileron_state(tmp_path):
    kw = {"inertia": 0.554, "stiffness": 0.0, "delta_start": math.radians(4.0), "t_end": 0.005}
    full = free_run(TINY, checkpoint=tmp_path / "full.h5", checkpoint_every=3, **kw)
    with pytest.raises(Interrupt):
        free_run(TINY, checkpoint=tmp_path / "ck.h5", checkpoint_every=3, on_step=_stop_at(7),
                 **kw)  # fmt: skip
    resumed = free_run(TINY, checkpoint=tmp_path / "ck.h5", checkpoint_every=3, **kw)
    assert full["delta"].size == 11
    assert full["delta"][0] == pytest.approx(math.radians(4.0))
    np.testing.assert_array_equal(resumed["delta"], full["delta"])
    np.testing.assert_array_equal(resumed["CMH"], full["CMH"])
    # released at rest: the aileron moves the way the hinge moment turns it
    assert np.sign(full["delta"][3] - full["delta"][0]) == np.sign(full["CMH"][0])


def test_a_checkpoint_of_another_case_is_refused(tmp_path):
    delta = np.radians([0.0, 1.0, 2.0, 3.0])
    forced_run(TINY, delta, tmp_path / "ck.h5", checkpoint_every=2, on_step=None)
    # the finished run leaves its checkpoint (the pipeline removes it); another Mach number
    with pytest.raises(ConfigError, match="another configuration"):
        forced_run({**TINY, "mach": 0.8}, delta, tmp_path / "ck.h5")


def test_training_signal_range_rate_and_start():
    d = np.degrees(training_signal(3000, delta_max_deg=12.0, max_rate_deg=2.0, start_hold=61))
    assert d.size == 3001
    assert np.all(d[:61] == 0.0)
    assert np.max(np.abs(d)) <= 12.0
    assert np.max(np.abs(np.diff(d))) <= 2.0 + 1e-12
    assert np.max(d) > 9.0 and np.min(d) < -9.0  # the levels fill the range
    # reproducible by seed, different for another seed
    np.testing.assert_array_equal(training_signal(500), training_signal(500))
    assert not np.array_equal(training_signal(500, seed=1), training_signal(500, seed=2))


def test_harmonic_signal_extremes_and_period():
    d = np.degrees(harmonic_signal(0.8, -12.0, 9.0, periods=2.0, dt=5e-4))
    period_steps = 2 * math.pi / (0.8 * 270.0) / 5e-4  # T = 2 pi c / (k U) = 58.2 steps
    assert d.size == math.ceil(2 * period_steps) + 1
    assert d.max() == pytest.approx(9.0, abs=0.05)
    assert d.min() == pytest.approx(-12.0, abs=0.05)
    assert d[0] == pytest.approx(-1.5)


def test_training_signal_too_short_is_a_clear_error():
    with pytest.raises(ConfigError, match="n_steps=20 is not allowed"):
        training_signal(20, start_hold=61)
