"""Plots of a buzz co-simulation (matplotlib, Agg backend): delta(t) in degrees, C_MH(t), and
their amplitude spectra with the detected buzz frequency marked."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from solver.buzz_analysis import BuzzAnalysis, amplitude_spectrum
from solver.files import save_figure


def plot_buzz(
    time: np.ndarray,
    delta: np.ndarray,
    c_mh: np.ndarray,
    path: str | Path,
    *,
    analysis: BuzzAnalysis | None = None,
    title: str = "",
) -> Path:
    """Write a 2 x 2 figure: delta(t) [deg], C_MH(t) and their spectra (analysis window)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), constrained_layout=True)
    axes[0, 0].plot(time, np.degrees(delta), lw=1.0)
    axes[0, 0].set(xlabel="t [s]", ylabel="delta [deg]", title="aileron deflection")
    axes[1, 0].plot(time, c_mh, lw=1.0, color="C1")
    axes[1, 0].set(xlabel="t [s]", ylabel="C_MH [-]", title="hinge moment coefficient")
    start = analysis.window_start if analysis is not None else time[0]
    w = time >= start
    for ax, y, label, scale in (
        (axes[0, 1], delta, "delta [deg]", 180.0 / math.pi),
        (axes[1, 1], c_mh, "C_MH [-]", 1.0),
    ):
        if np.count_nonzero(w) >= 4:
            freq, amp = amplitude_spectrum(time[w], y[w])
            ax.plot(freq, amp * scale, lw=1.0)
            f_max = 200.0
            if analysis is not None and math.isfinite(analysis.frequency_zero_crossings):
                f_max = max(6.0 * analysis.frequency_zero_crossings, 20.0)
            ax.set_xlim(0.0, min(freq[-1], f_max))
        ax.set(
            xlabel="f [Hz]",
            ylabel=f"amplitude of {label}",
            title=f"spectrum for t >= {start:.3g} s",
        )
        if analysis is not None and math.isfinite(analysis.frequency_zero_crossings):
            ax.axvline(
                analysis.frequency_zero_crossings,
                color="k",
                ls="--",
                lw=0.8,
                label=f"f = {analysis.frequency_zero_crossings:.2f} Hz, "
                f"k = {analysis.reduced_frequency:.3f}",
            )
            ax.legend(loc="upper right", fontsize=8)
    for ax in axes[:, 0]:
        if analysis is not None:
            ax.axvspan(start, time[-1], color="0.92", zorder=0, label="analysis window")
            ax.legend(loc="upper left", fontsize=8)
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    save_figure(fig, path)
    plt.close(fig)
    return Path(path)
