"""Forced-motion signals delta(t) for the signal FMU (rad, s).

    harmonic:  delta = offset + amplitude sin(2 pi f t + phase),  delta' = 2 pi f amplitude cos(.)
    step:      delta = offset + amplitude H(t - t_step)             (H(0) = 1)
    aprbs:     amplitude-modulated pseudo-random binary signal: levels uniform in
               [delta_min, delta_max], each held for a time uniform in [hold_min, hold_max]
               (the training excitation of Zahn & Breitsamter 2020, Section 2.2)
    table:     linear interpolation of (time, delta) samples, held beyond the ends

Each law is a pure function of time returning (delta, delta_dot).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver.errors import ConfigError

SIGNAL_KINDS = ("harmonic", "step", "aprbs", "table")


def harmonic(t: float, amplitude: float, frequency: float, offset: float, phase: float):
    """offset + amplitude sin(2 pi f t + phase) and its time derivative."""
    arg = 2.0 * math.pi * frequency * t + phase
    return (
        offset + amplitude * math.sin(arg),
        2.0 * math.pi * frequency * amplitude * math.cos(arg),
    )


def step(t: float, amplitude: float, t_step: float, offset: float):
    """offset + amplitude H(t - t_step), derivative 0 (the jump is not differentiated)."""
    return (offset + amplitude if t >= t_step else offset), 0.0


@dataclass(frozen=True)
class Aprbs:
    """A piecewise-constant signal: level `levels[i]` on [switch_times[i], switch_times[i+1])."""

    switch_times: np.ndarray
    levels: np.ndarray

    @classmethod
    def generate(
        cls,
        t_end: float,
        delta_min: float,
        delta_max: float,
        hold_min: float,
        hold_max: float,
        seed: int,
    ) -> Aprbs:
        """Draw levels and hold times with numpy's default generator seeded by `seed`."""
        if not delta_min < delta_max:
            raise ConfigError(f"APRBS delta_min={delta_min!r} must be < delta_max={delta_max!r}")
        if not 0.0 < hold_min <= hold_max:
            raise ConfigError(
                f"APRBS hold_min={hold_min!r} s, hold_max={hold_max!r} s: need 0 < min <= max"
            )
        rng = np.random.default_rng(int(seed))
        n = math.ceil(t_end / hold_min) + 1
        holds = rng.uniform(hold_min, hold_max, size=n)
        times = np.concatenate(([0.0], np.cumsum(holds)[:-1]))
        return cls(times, rng.uniform(delta_min, delta_max, size=n))

    def __call__(self, t: float) -> tuple[float, float]:
        i = int(np.searchsorted(self.switch_times, t, side="right")) - 1
        return float(self.levels[max(i, 0)]), 0.0


def table(t: float, times: np.ndarray, values: np.ndarray) -> tuple[float, float]:
    """Linear interpolation of the samples (held beyond the ends) and its slope."""
    value = float(np.interp(t, times, values))
    i = int(np.searchsorted(times, t, side="right"))
    if i <= 0 or i >= len(times):
        return value, 0.0
    return value, float((values[i] - values[i - 1]) / (times[i] - times[i - 1]))


def read_table(path: str) -> tuple[np.ndarray, np.ndarray]:
    """(time, delta) columns of a CSV file with a header line; times strictly increasing."""
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] < 2 or data.shape[0] < 2:
        raise ConfigError(f"table {path!r}: need >= 2 rows of 'time,delta' (s, rad)")
    times, values = data[:, 0].copy(), data[:, 1].copy()
    if np.any(np.diff(times) <= 0.0):
        raise ConfigError(f"table {path!r}: times must increase strictly")
    return times, values
