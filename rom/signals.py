"""Excitation signals for system identification."""

from __future__ import annotations

import numpy as np

from rom.errors import RomInputError


def aprbs(
    n_samples: int,
    low: float,
    high: float,
    min_hold: int,
    max_hold: int,
    seed: int | np.random.Generator | None = None,
) -> np.ndarray:
    """Amplitude-modulated pseudo-random binary signal (APRBS; Nelles 2020, Sec. 19.7).

    A piecewise-constant signal: each level is drawn uniformly in [low, high], each hold time
    (in samples) uniformly from the integers min_hold..max_hold. The hold times set the
    frequency content (short holds excite high frequencies, long holds the static gain), the
    levels the amplitude range the model sees.

    Parameters
    ----------
    n_samples : int
        Length of the signal (>= 1).
    low, high : float
        Amplitude range, low < high.
    min_hold, max_hold : int
        Range of hold times in samples, 1 <= min_hold <= max_hold.
    seed : int, numpy Generator or None
        Reproducible randomness.

    Returns
    -------
    ndarray, shape (n_samples,)
    """
    if int(n_samples) != n_samples or n_samples < 1:
        raise RomInputError(f"n_samples must be an integer >= 1, got {n_samples!r}")
    if not (np.isfinite(low) and np.isfinite(high) and low < high):
        raise RomInputError(f"need finite low < high, got low={low!r}, high={high!r}")
    if int(min_hold) != min_hold or int(max_hold) != max_hold or not 1 <= min_hold <= max_hold:
        raise RomInputError(
            f"need integers 1 <= min_hold <= max_hold, got min_hold={min_hold!r}, "
            f"max_hold={max_hold!r}"
        )
    rng = np.random.default_rng(seed)
    n = int(n_samples)
    # enough segments for the shortest holds, then cut to length
    n_seg = n // int(min_hold) + 1
    holds = rng.integers(int(min_hold), int(max_hold) + 1, size=n_seg)
    levels = rng.uniform(low, high, size=n_seg)
    return np.repeat(levels, holds)[:n].copy()


def training_signal(
    n_steps: int,
    *,
    delta_max_deg: float = 12.0,
    min_hold: int = 15,
    max_hold: int = 120,
    max_rate_deg: float = 2.0,
    start_hold: int = 61,
    seed: int = 2020,
    center_deg: float = 0.0,
) -> np.ndarray:
    """The training deflection (rad) at t_k = k dt, k = 0..n_steps: a rate-limited APRBS.

    Levels uniform in [center - delta_max, center + delta_max] deg and hold times uniform in
    min_hold..max_hold steps (`aprbs`), after ``start_hold`` steps at the centre (the steady
    start); then each step moves at most ``max_rate_deg`` towards the level (a rate limiter).
    `holds_for_buzz` gives the hold times of a buzz period (the paper's case: 15..120, 61).
    """
    if int(n_steps) != n_steps or not n_steps > start_hold >= 0:
        raise RomInputError(
            f"n_steps={n_steps!r} is not allowed: need an integer > start_hold={start_hold!r}"
        )
    if not (np.isfinite(max_rate_deg) and max_rate_deg > 0):
        raise RomInputError(f"max_rate_deg={max_rate_deg!r} is not allowed: need > 0")
    levels = np.concatenate(
        [
            np.full(start_hold, float(center_deg)),
            aprbs(n_steps + 1 - start_hold, center_deg - delta_max_deg,
                  center_deg + delta_max_deg, min_hold, max_hold, seed=seed),
        ]
    )  # fmt: skip
    return np.radians(rate_limited(levels, max_rate_deg, start=levels[0]))


def rate_limited(levels: np.ndarray, max_rate: float, start: float = 0.0) -> np.ndarray:
    """The levels followed at most ``max_rate`` per sample from ``start``:
    r_i = r_(i-1) + clip(level_i - r_(i-1), -max_rate, max_rate), r_(-1) = start."""
    out = np.empty(len(levels))
    prev = float(start)
    for i, level in enumerate(levels):
        prev = out[i] = prev + np.clip(level - prev, -max_rate, max_rate)
    return out


def holds_for_buzz(
    k_red: float, dt: float = 5e-4, u_inf: float = 270.0, c_ref: float = 1.0
) -> tuple[int, int, int]:
    """(min_hold, max_hold, start_hold) in steps for an expected buzz at reduced frequency
    k = 2 pi f c / U: T_B/4, 2 T_B and T_B with T_B = 2 pi c / (k U dt) steps.

    T_B/4 puts energy up to about twice the buzz frequency, 2 T_B lets the hinge moment settle
    to its static value, and the mean hold ~1.1 T_B switches at about the buzz rate (the
    reasoning of `cosim.study.reproduce_stages`; at the paper's k = 0.76: 15, 122, 61).
    """
    if not (np.isfinite(k_red) and k_red > 0 and dt > 0 and u_inf > 0 and c_ref > 0):
        raise RomInputError(
            f"k_red={k_red!r}, dt={dt!r}, u_inf={u_inf!r}, c_ref={c_ref!r}: all must be > 0"
        )
    period = 2.0 * np.pi * c_ref / (k_red * u_inf * dt)
    return max(1, round(period / 4)), max(2, round(2 * period)), max(1, round(period))


def chirp_signal(
    n_steps: int,
    *,
    amplitudes_deg: tuple[float, ...] = (0.5, 1.0, 3.0, 6.0),
    k_range: tuple[float, float] = (0.2, 1.0),
    center_deg: float = 0.0,
    start_hold: int = 60,
    dt: float = 5e-4,
    u_inf: float = 270.0,
    c_ref: float = 1.0,
    sweep: str = "k",
) -> np.ndarray:
    """Training deflection (rad) at t_i = i dt, i = 0..n_steps: chirps of growing amplitude
    about a centre, after ``start_hold`` steps at the centre (the steady start).

    delta(t) = delta_c + A(t) sin(phi(t)), phi' = omega(t) = k(t) U_inf / c_ref: one sweep of
    k from k_range[0] to k_range[1] per amplitude, in equal parts of the record, the phase
    continuous from part to part and A ramped linearly from the previous amplitude over the
    first 10 % of a part, so delta is continuous. ``sweep="k"``: k linear in time (cycles per
    dk grow with k, so the slow end gets few); ``sweep="period"``: the period 1/k linear in
    time, dN = k U dt / (2 pi c) ~ dk / k, the same number of cycles in every octave of k;
    ``sweep="log"``: k = k0 (k1 / k0)^(t / T) (dk / dt ~ k), dN ~ dk, the same number of
    cycles in every interval of k of one width, between the two.
    Sweeping k through the buzz range at amplitudes from small to large shows the ROM the
    phase of C_MH against delta that decides the aerodynamic work per cycle
    (docs/validation/rom_stability.md: chirp training data give the CFD's growth or decay
    where an APRBS of +-12 deg does not).
    """
    k0, k1 = k_range
    if sweep not in ("k", "period", "log"):
        raise RomInputError(f"sweep={sweep!r}: expected 'k', 'period' or 'log'")
    if not (0 < k0 < k1 and np.all(np.asarray(amplitudes_deg) > 0) and len(amplitudes_deg)):
        raise RomInputError(
            f"k_range={k_range!r}, amplitudes_deg={amplitudes_deg!r}: need 0 < k0 < k1 and "
            "amplitudes > 0"
        )
    if int(n_steps) != n_steps or not n_steps + 1 - start_hold >= 10 * len(amplitudes_deg):
        raise RomInputError(
            f"n_steps={n_steps!r}: need an integer with at least 10 steps per amplitude after "
            f"start_hold={start_hold!r}"
        )
    n = int(n_steps) + 1 - start_hold
    parts = len(amplitudes_deg)
    part = n // parts
    frac = np.arange(n) % part / part
    if sweep == "k":
        k_part = k0 + (k1 - k0) * frac
    elif sweep == "log":
        k_part = k0 * (k1 / k0) ** frac
    else:
        k_part = 1.0 / (1.0 / k0 + (1.0 / k1 - 1.0 / k0) * frac)
    k = np.where(np.arange(n) < part * parts, k_part, k1)
    phase = np.concatenate(([0.0], np.cumsum(k * u_inf * dt / c_ref)[:-1]))
    envelope = np.full(n, float(amplitudes_deg[-1]))
    for j, amp in enumerate(amplitudes_deg):
        start = j * part
        stop = n if j == parts - 1 else start + part
        envelope[start:stop] = amp
        ramp = part // 10
        if j and ramp:
            envelope[start : start + ramp] = np.linspace(amplitudes_deg[j - 1], amp, ramp)
    body = center_deg + envelope * np.sin(phase)
    return np.radians(np.concatenate((np.full(start_hold, float(center_deg)), body)))


def holds_signal(
    n_steps: int,
    *,
    offsets_deg: tuple[float, ...] = (2.5, -2.5, 4.0, -4.0, 3.25, -3.25),
    center_deg: float = 0.0,
    start_hold: int = 60,
    max_rate_deg: float = 1.0,
) -> np.ndarray:
    """Training deflection (rad) at t_i = i dt, i = 0..n_steps: steady holds at offsets from a
    centre, after ``start_hold`` steps at the centre.

    delta_i = delta_c + r_i, with r following the levels offsets_deg[j], each held for
    (n_steps + 1 - start_hold) // len(offsets_deg) steps (the remainder at the last level), at
    most ``max_rate_deg`` per step (r_i = r_(i-1) + clip(level_i - r_(i-1), -rate, rate)).
    After a step the transonic hinge moment creeps for hundreds of steps (the shock migrates
    slowly), so its steady value away from the equilibrium is well above what oscillation
    about it shows; a release from a large deflection starts from it. Holds in the training
    data, beside chirps (`chirp_signal`), give the ROM that static moment
    (docs/validation/rom_stability.md, section 10: 400 steps per level).
    """
    offsets = np.asarray(offsets_deg, dtype=float)
    if not (offsets.size and max_rate_deg > 0 and np.all(np.isfinite(offsets))):
        raise RomInputError(
            f"offsets_deg={offsets_deg!r}, max_rate_deg={max_rate_deg!r}: need finite offsets "
            "and a rate > 0"
        )
    if int(n_steps) != n_steps or not n_steps + 1 - start_hold >= 10 * offsets.size:
        raise RomInputError(
            f"n_steps={n_steps!r}: need an integer with at least 10 steps per level after "
            f"start_hold={start_hold!r}"
        )
    n = int(n_steps) + 1 - start_hold
    levels = np.repeat(offsets, n // offsets.size)
    levels = np.concatenate((levels, np.full(n - levels.size, offsets[-1])))
    body = rate_limited(levels, max_rate_deg)
    return np.radians(center_deg + np.concatenate((np.zeros(start_hold), body)))
