"""Buzz analysis on signals with known frequency, amplitude and decay."""

import math

import numpy as np
import pytest

from solver.buzz_analysis import amplitude_spectrum, analyze_buzz, spectral_peak
from solver.errors import ConfigError


def test_limit_cycle_frequency_amplitude_and_reduced_frequency() -> None:
    t = np.arange(4001) * 5e-4
    f, amp, mean = 27.3, math.radians(5.0), math.radians(-1.0)
    delta = mean + amp * np.sin(2 * np.pi * f * t + 0.3)
    c_mh = -0.02 * np.sin(2 * np.pi * f * t + 1.0)
    a = analyze_buzz(t, delta, c_mh, u_inf=270.0)
    assert a.frequency_zero_crossings == pytest.approx(f, rel=1e-4)
    assert a.frequency_spectrum == pytest.approx(f, rel=2e-3)
    assert a.reduced_frequency == pytest.approx(2 * math.pi * f / 270.0, rel=1e-4)
    assert a.amplitude_delta == pytest.approx(amp, rel=1e-3)
    assert a.mean_delta == pytest.approx(mean, abs=amp * 0.02)
    assert a.amplitude_c_mh == pytest.approx(0.02, rel=1e-3)
    assert a.behaviour == "limit cycle"


def test_decay_and_growth_are_told_apart() -> None:
    t = np.arange(4001) * 5e-4
    decaying = np.exp(-3.0 * t) * np.sin(2 * np.pi * 20 * t)
    growing = np.exp(+3.0 * t) * np.sin(2 * np.pi * 20 * t)
    assert analyze_buzz(t, decaying, decaying, u_inf=270.0).behaviour == "decaying"
    assert analyze_buzz(t, growing, growing, u_inf=270.0).behaviour == "growing"
    flat = analyze_buzz(t, np.full_like(t, 0.1), np.zeros_like(t), u_inf=270.0)
    assert flat.periods == 0 and flat.behaviour == "no oscillation"


def test_spectrum_of_a_sinusoid_peaks_at_its_amplitude() -> None:
    t = np.arange(2000) * 1e-3
    freq, amp = amplitude_spectrum(t, 0.3 * np.cos(2 * np.pi * 50 * t))
    assert spectral_peak(freq, amp) == pytest.approx(50.0, rel=1e-3)
    assert amp.max() == pytest.approx(0.3, rel=0.01)


def test_bad_transient_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"transient=1\.5"):
        analyze_buzz(np.arange(10.0), np.zeros(10), np.zeros(10), u_inf=1.0, transient=1.5)
