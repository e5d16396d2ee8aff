"""Prescribed aileron motions delta(t): small classes with delta(t) [rad] and delta_dot(t)
[rad/s], t in s. Each accepts a float or an array of times.

* `Harmonic`: delta = mean + amplitude sin(2 pi f t), f = k U_inf / (2 pi c_ref) from the
  reduced frequency k = 2 pi f c_ref / U_inf (full chord, paper Table 1).
* `Step`: delta0 before t_step, delta1 from t_step on (delta_dot = 0: the jump is not a
  distribution; a mesh velocity must come from the node positions).
* `Table`: any sampled signal, linear or cubic-spline interpolation; held constant outside the
  sampled interval (delta_dot = 0 there). `Table.from_csv` reads `t,delta_deg` files.
"""

from __future__ import annotations

import csv
import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from solver.errors import ConfigError

U_INF = 270.0
C_REF = 1.0
TABLE_KINDS = ("linear", "cubic")
CSV_UNITS = {"delta_deg": "deg", "delta_rad": "rad"}


@dataclass(frozen=True)
class Harmonic:
    """delta(t) = mean + amplitude sin(omega t), omega = k_red u_inf / c_ref (rad, rad/s, s)."""

    mean: float
    amplitude: float
    k_red: float
    u_inf: float = U_INF
    c_ref: float = C_REF

    def __post_init__(self) -> None:
        if not self.k_red > 0.0:
            raise ConfigError(f"k_red={self.k_red!r} is not allowed: need k > 0")
        if not (self.u_inf > 0.0 and self.c_ref > 0.0):
            raise ConfigError(
                f"u_inf={self.u_inf!r}, c_ref={self.c_ref!r} are not allowed: need both > 0"
            )

    @classmethod
    def from_min_max(
        cls,
        delta_min: float,
        delta_max: float,
        k_red: float,
        u_inf: float = U_INF,
        c_ref: float = C_REF,
    ) -> Harmonic:
        """Oscillation between delta_min and delta_max (rad), starting at the mean, rising."""
        if not delta_max >= delta_min:
            raise ConfigError(
                f"delta_min={delta_min!r} > delta_max={delta_max!r}: need delta_min <= delta_max"
            )
        return cls(
            0.5 * (delta_max + delta_min), 0.5 * (delta_max - delta_min), k_red, u_inf, c_ref
        )

    @property
    def omega(self) -> float:
        """Angular frequency 2 pi f = k u_inf / c_ref, rad/s."""
        return self.k_red * self.u_inf / self.c_ref

    @property
    def frequency(self) -> float:
        """f = k u_inf / (2 pi c_ref), Hz."""
        return self.omega / (2.0 * math.pi)

    @property
    def period(self) -> float:
        """1 / f, s."""
        return 1.0 / self.frequency

    def delta(self, t: float | np.ndarray) -> float | np.ndarray:
        """Deflection, rad."""
        return self.mean + self.amplitude * np.sin(self.omega * np.asarray(t))

    def delta_dot(self, t: float | np.ndarray) -> float | np.ndarray:
        """Deflection rate, rad/s."""
        return self.amplitude * self.omega * np.cos(self.omega * np.asarray(t))


@dataclass(frozen=True)
class Step:
    """delta0 for t < t_step, delta1 for t >= t_step (rad, s)."""

    delta0: float
    delta1: float
    t_step: float = 0.0

    def delta(self, t: float | np.ndarray) -> float | np.ndarray:
        """Deflection, rad."""
        return np.where(np.asarray(t) < self.t_step, self.delta0, self.delta1)

    def delta_dot(self, t: float | np.ndarray) -> float | np.ndarray:
        """Zero everywhere (the jump carries no rate), rad/s."""
        return np.zeros_like(np.asarray(t, dtype=float))


class Table:
    """Sampled delta(t): ``t`` strictly increasing (s), ``delta`` (rad), ``kind`` 'linear'
    (piecewise linear; delta_dot piecewise constant, the right-hand slope at a sample) or
    'cubic' (not-a-knot cubic spline through the samples, needs >= 4 samples). Held at the end
    values outside [t[0], t[-1]] (delta_dot = 0 there). The samples are kept as
    ``t_samples`` and ``delta_samples``."""

    def __init__(self, t: np.ndarray, delta: np.ndarray, kind: str = "linear") -> None:
        t = np.array(t, dtype=float)
        d = np.array(delta, dtype=float)
        if t.ndim != 1 or t.shape != d.shape or t.size < 2:
            raise ConfigError(
                f"table of shapes t {t.shape}, delta {d.shape} is not allowed: need two 1-D "
                "arrays of the same length >= 2"
            )
        finite = np.isfinite(t) & np.isfinite(d)
        if not finite.all():
            k = int(np.flatnonzero(~finite)[0])
            raise ConfigError(f"table sample {k} (t={t[k]!r}, delta={d[k]!r}) is not finite")
        bad = np.flatnonzero(np.diff(t) <= 0.0)
        if bad.size:
            k = int(bad[0]) + 1
            raise ConfigError(
                f"table sample {k}: t={t[k]!r} does not exceed the previous t={t[k - 1]!r}; "
                "t must be strictly increasing"
            )
        if kind not in TABLE_KINDS:
            raise ConfigError(f"kind={kind!r} is not known: allowed are {list(TABLE_KINDS)}")
        if kind == "cubic" and t.size < 4:
            raise ConfigError(f"kind='cubic' needs >= 4 samples, got {t.size}")
        self.t_samples = t
        self.delta_samples = d
        self.kind = kind
        self._spline = CubicSpline(t, d) if kind == "cubic" else None

    def __repr__(self) -> str:
        return (
            f"Table(kind={self.kind!r}, {self.t_samples.size} samples, "
            f"t = {self.t_samples[0]:g}..{self.t_end:g} s)"
        )

    def as_dict(self) -> dict[str, object]:
        """The table for provenance and resume checks: kind, sample count, time range and the
        SHA-256 of the samples (so another table of the same size is told apart)."""
        digest = hashlib.sha256(self.t_samples.tobytes() + self.delta_samples.tobytes())
        return {
            "kind": self.kind,
            "samples": int(self.t_samples.size),
            "t_range": [float(self.t_samples[0]), self.t_end],
            "sha256": digest.hexdigest(),
        }

    @property
    def t_end(self) -> float:
        """Last sample time, s."""
        return float(self.t_samples[-1])

    def delta(self, t: float | np.ndarray) -> float | np.ndarray:
        """Deflection, rad."""
        tc = np.clip(np.asarray(t, dtype=float), self.t_samples[0], self.t_samples[-1])
        if self._spline is not None:
            return self._spline(tc)
        return np.interp(tc, self.t_samples, self.delta_samples)

    def delta_dot(self, t: float | np.ndarray) -> float | np.ndarray:
        """Deflection rate, rad/s (0 outside the table)."""
        ts, ds = self.t_samples, self.delta_samples
        ta = np.asarray(t, dtype=float)
        inside = (ta >= ts[0]) & (ta <= ts[-1])
        if self._spline is not None:
            rate = self._spline(np.clip(ta, ts[0], ts[-1]), 1)
        else:
            k = np.clip(np.searchsorted(ts, ta, side="right") - 1, 0, ts.size - 2)
            rate = (ds[k + 1] - ds[k]) / (ts[k + 1] - ts[k])
        return np.where(inside, rate, 0.0)

    @classmethod
    def from_csv(cls, path: str | Path, kind: str = "linear") -> Table:
        """Read a CSV of two columns: t [s] and delta. The unit of delta is DEGREES unless the
        header names the column ``delta_rad``; a header row (``t,delta_deg`` or ``t,delta_rad``)
        is optional. Blank lines and lines starting with '#' are skipped. Errors name the file
        line."""
        path = Path(path)
        if not path.is_file():
            raise ConfigError(f"signal file {str(path)!r} does not exist")
        unit = "deg"
        rows: list[tuple[float, float]] = []
        with path.open(newline="") as fh:
            for line_no, row in enumerate(csv.reader(fh), start=1):
                if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
                    continue
                if len(row) != 2:
                    raise ConfigError(
                        f"{path.name} line {line_no}: {len(row)} columns {row!r}; need two "
                        "columns t [s], delta [deg]"
                    )
                cells = [c.strip() for c in row]
                if not rows and cells[0].lower() == "t":
                    if cells[1].lower() not in CSV_UNITS:
                        raise ConfigError(
                            f"{path.name} line {line_no}: column {cells[1]!r} is not known: "
                            f"allowed are {list(CSV_UNITS)}"
                        )
                    unit = CSV_UNITS[cells[1].lower()]
                    continue
                try:
                    t_val, d_val = float(cells[0]), float(cells[1])
                except ValueError:
                    raise ConfigError(
                        f"{path.name} line {line_no}: {row!r} is not two numbers"
                    ) from None
                if not (math.isfinite(t_val) and math.isfinite(d_val)):
                    raise ConfigError(f"{path.name} line {line_no}: {row!r} is not finite")
                if rows and t_val <= rows[-1][0]:
                    raise ConfigError(
                        f"{path.name} line {line_no}: t={t_val!r} does not exceed the previous "
                        f"t={rows[-1][0]!r}; t must be strictly increasing"
                    )
                rows.append((t_val, d_val))
        if len(rows) < 2:
            raise ConfigError(f"{path.name}: {len(rows)} data rows; need at least 2")
        data = np.array(rows)
        delta = np.radians(data[:, 1]) if unit == "deg" else data[:, 1]
        return cls(t=data[:, 0], delta=delta, kind=kind)
