"""Buzz analysis of a deflection history: frequency, reduced frequency, limit-cycle amplitude.

On the analysis window (the last part of the run, after the transient):

* frequency from the upward zero crossings of delta - mean(delta) (linear interpolation
  between samples; f = (number of periods) / (time between first and last crossing)), and from
  the peak of the Hann-windowed amplitude spectrum (zero-padded, parabolic peak interpolation);
* reduced frequency k = 2 pi f c_ref / U_inf (full chord; Zahn & Breitsamter 2020, Table 1);
* amplitude (max - min) / 2 of delta and of C_MH over the last full period, and the ratio of
  the last period's delta amplitude to the first one's in the window: ~1 on a limit cycle,
  < 1 for a decaying, > 1 for a growing oscillation (no verdict from a single period).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from solver.errors import ConfigError

LIMIT_CYCLE_TOLERANCE = 0.05  # |amplitude ratio - 1| below this: a limit cycle


@dataclass(frozen=True)
class BuzzAnalysis:
    """Result of `analyze_buzz` (SI units: s, Hz, rad)."""

    window_start: float
    frequency_zero_crossings: float
    frequency_spectrum: float
    reduced_frequency: float
    amplitude_delta: float
    mean_delta: float
    amplitude_c_mh: float
    amplitude_ratio: float
    periods: int
    behaviour: str

    def as_dict(self) -> dict[str, float | int | str]:
        return asdict(self)

    def summary(self) -> str:
        """Lines for the terminal, angles in degrees."""
        if self.periods < 1:
            return f"no oscillation detected after t = {self.window_start:.4g} s ({self.behaviour})"
        return "\n".join(
            [
                f"buzz frequency   f = {self.frequency_zero_crossings:.3f} Hz (zero crossings), "
                f"{self.frequency_spectrum:.3f} Hz (spectrum)",
                f"reduced freq.    k = 2 pi f c/U = {self.reduced_frequency:.4f}",
                f"amplitude        delta = {math.degrees(self.amplitude_delta):.3f} deg about "
                f"{math.degrees(self.mean_delta):.3f} deg, C_MH = {self.amplitude_c_mh:.4g}",
                f"behaviour        {self.behaviour} (last/first period amplitude "
                f"{self.amplitude_ratio:.3f} over {self.periods} periods)",
            ]
        )


def upward_zero_crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Times where y crosses zero from below, linearly interpolated between samples."""
    i = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


def amplitude_spectrum(t: np.ndarray, y: np.ndarray, pad: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of y - mean(y) with a Hann window (coherent gain 1/2
    corrected, so a sinusoid of amplitude A peaks near A), zero-padded `pad` times."""
    if len(t) < 4:
        raise ConfigError(f"a spectrum needs >= 4 samples, got {len(t)}")
    dt = float(t[1] - t[0])
    window = np.hanning(len(y))
    n_fft = pad * len(y)
    spectrum = np.fft.rfft((y - np.mean(y)) * window, n=n_fft)
    return np.fft.rfftfreq(n_fft, dt), 2.0 * np.abs(spectrum) / np.sum(window)


def spectral_peak(freq: np.ndarray, amp: np.ndarray) -> float:
    """Frequency of the highest non-zero-frequency peak, parabolic interpolation in 3 bins."""
    i = int(np.argmax(amp[1:])) + 1
    if i >= len(amp) - 1:
        return float(freq[i])
    a, b, c = amp[i - 1], amp[i], amp[i + 1]
    denom = a - 2.0 * b + c
    shift = 0.5 * (a - c) / denom if denom != 0.0 else 0.0
    return float(freq[i] + shift * (freq[1] - freq[0]))


def analyze_buzz(
    t: np.ndarray,
    delta: np.ndarray,
    c_mh: np.ndarray,
    *,
    u_inf: float,
    c_ref: float = 1.0,
    transient: float = 0.5,
) -> BuzzAnalysis:
    """Frequency, reduced frequency and amplitude of the oscillation in the last part of a run.

    Parameters
    ----------
    t, delta, c_mh
        Uniform time grid (s), deflection (rad) and hinge-moment coefficient, shape (n,).
    u_inf, c_ref
        Free-stream speed (m/s) and reference chord (m) for k = 2 pi f c_ref / U_inf.
    transient
        Fraction of the run discarded as transient before the analysis window, 0 <= . < 1.
    """
    t, delta, c_mh = (np.asarray(a, dtype=float) for a in (t, delta, c_mh))
    if not 0.0 <= transient < 1.0:
        raise ConfigError(f"transient={transient!r} is not allowed: need 0 <= transient < 1")
    if not (len(t) == len(delta) == len(c_mh)) or len(t) < 8:
        raise ConfigError(
            f"need >= 8 samples of equal length, got {len(t)}, {len(delta)}, {len(c_mh)}"
        )
    start = t[0] + transient * (t[-1] - t[0])
    w = t >= start
    tw, dw, cw = t[w], delta[w], c_mh[w]
    mean = float(np.mean(dw))
    crossings = upward_zero_crossings(tw, dw - mean)
    periods = max(len(crossings) - 1, 0)
    freq_spec = spectral_peak(*amplitude_spectrum(tw, dw))
    if periods < 1:
        return BuzzAnalysis(
            float(start),
            math.nan,
            freq_spec,
            math.nan,
            float(0.5 * np.ptp(dw)),
            mean,
            float(0.5 * np.ptp(cw)),
            math.nan,
            0,
            "no oscillation",
        )
    freq_zc = periods / float(crossings[-1] - crossings[0])

    def amplitude(y: np.ndarray, t0: float, t1: float) -> float:
        m = (tw >= t0) & (tw <= t1)
        return float(0.5 * np.ptp(y[m]))

    first = amplitude(dw, crossings[0], crossings[1])
    last = amplitude(dw, crossings[-2], crossings[-1])
    ratio = last / first if first > 0.0 and periods >= 2 else math.nan
    if periods < 2:  # one period is compared with itself: no verdict
        behaviour = "undetermined (one period in the window)"
    elif abs(ratio - 1.0) <= LIMIT_CYCLE_TOLERANCE:
        behaviour = "limit cycle"
    else:
        behaviour = "decaying" if ratio < 1.0 else "growing"
    return BuzzAnalysis(
        window_start=float(start),
        frequency_zero_crossings=freq_zc,
        frequency_spectrum=freq_spec,
        reduced_frequency=2.0 * math.pi * freq_zc * c_ref / u_inf,
        amplitude_delta=last,
        mean_delta=mean,
        amplitude_c_mh=amplitude(cw, crossings[-2], crossings[-1]),
        amplitude_ratio=ratio,
        periods=periods,
        behaviour=behaviour,
    )
