"""What a ROM was trained on, kept in its model file, and the guard that refuses a use
outside it (DEVELOPERS.md: a result outside a model's validity is refused or marked invalid).

Root attributes of the model file (`rom.workflows.train_file` writes them; SI units):

=========================  ==============================================================
``training_delta_max``     rad, the largest |delta| of the training data: the range guard
``training_delta_range``   rad, [min, max] of delta
``training_mach_range``    [min, max] free-stream Mach number of the training runs
``training_machs``         the Mach number of each training run
``training_alpha_deg``     [min, max] angle of attack, deg (as the CFD settings record it)
``training_reynolds``      [min, max] Reynolds number
``training_sample_time``   s
``trained_on``             the training files' names (JSON list)
``training_sha256``        their SHA-256 (JSON list)
``training_fit_factor_CMH``  the smallest free-run fit factor (eq. 6) over the training files
``training_cfd``           JSON of the first training file's CFD settings (grid, model, ...)
``training_schedule``      the scheduling variable of a scheduled ROM ("mach"), if any
=========================  ==============================================================

A model without a record (older files) has no guard; `TrainingRecord.describe` says so.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rom.errors import RomFileError, RomInputError

#: |Mach - trained Mach| a ROM tolerates (the CLI's 0.82 is 0.82 to this tolerance).
MACH_TOLERANCE = 0.005
#: the description of the ROM FMUs' mach parameter (the pythonfmu and the native one)
MACH_PARAMETER_DESCRIPTION = (
    "free-stream Mach number the ROM runs at (within its training record)"
)
#: the CFD settings a ROM can be scheduled on (`rom.NfmMlpRom.fit`'s schedule)
SCHEDULE_VARIABLES = ("mach",)


class RomValidityError(RomInputError):
    """A use of the ROM outside what it was trained on (Mach, deflection range)."""


@dataclass(frozen=True)
class TrainingRecord:
    """The training conditions of a ROM (see the module docstring for the attributes)."""

    delta_max: float | None = None
    delta_range: tuple[float, float] | None = None
    mach_range: tuple[float, float] | None = None
    machs: tuple[float, ...] = ()
    alpha_deg: tuple[float, float] | None = None
    reynolds: tuple[float, float] | None = None
    sample_time: float | None = None
    trained_on: tuple[str, ...] = ()
    sha256: tuple[str, ...] = ()
    fit_factor: float | None = None
    cfd: Mapping[str, Any] = field(default_factory=dict)
    schedule: str | None = None

    def attrs(self) -> dict[str, Any]:
        """The model-file attributes of this record (entries that are known)."""
        out: dict[str, Any] = {
            "training_delta_max": self.delta_max,
            "training_delta_range": self.delta_range,
            "training_mach_range": self.mach_range,
            "training_alpha_deg": self.alpha_deg,
            "training_reynolds": self.reynolds,
            "training_sample_time": self.sample_time,
            "training_fit_factor_CMH": self.fit_factor,
        }
        out = {k: np.asarray(v, dtype=float) for k, v in out.items() if v is not None}
        if self.machs:
            out["training_machs"] = np.asarray(self.machs, dtype=float)
        if self.trained_on:
            out["trained_on"] = json.dumps(list(self.trained_on))
            out["training_sha256"] = json.dumps(list(self.sha256))
        if self.cfd:
            out["training_cfd"] = json.dumps(dict(self.cfd), sort_keys=True)
        if self.schedule:
            out["training_schedule"] = self.schedule
        return out

    @classmethod
    def from_attrs(cls, attrs: Mapping[str, Any]) -> TrainingRecord:
        """The record of a model file's root attributes (missing entries stay None)."""

        def pair(name: str) -> tuple[float, float] | None:
            if name not in attrs:
                return None
            lo, hi = np.broadcast_to(np.asarray(attrs[name], dtype=float), (2,))
            return float(lo), float(hi)

        def scalar(name: str) -> float | None:
            return float(attrs[name]) if name in attrs else None

        trained_on = attrs.get("trained_on", "[]")
        names = json.loads(trained_on) if str(trained_on).startswith("[") else [str(trained_on)]
        return cls(
            delta_max=scalar("training_delta_max"),
            delta_range=pair("training_delta_range"),
            mach_range=pair("training_mach_range"),
            machs=tuple(float(m) for m in np.atleast_1d(attrs.get("training_machs", []))),
            alpha_deg=pair("training_alpha_deg"),
            reynolds=pair("training_reynolds"),
            sample_time=scalar("training_sample_time"),
            trained_on=tuple(names),
            sha256=tuple(json.loads(attrs.get("training_sha256", "[]"))),
            fit_factor=scalar("training_fit_factor_CMH"),
            cfd=json.loads(attrs.get("training_cfd", "{}")),
            schedule=str(attrs["training_schedule"]) if "training_schedule" in attrs else None,
        )

    @classmethod
    def read(cls, model_file: str | Path) -> TrainingRecord:
        """The record of a model file; RomFileError naming the file if it cannot be read."""
        import h5py

        try:
            f = h5py.File(model_file, "r")
        except (OSError, ValueError) as err:
            raise RomFileError(f"{model_file}: cannot be opened as HDF5 ({err})") from None
        with f:
            return cls.from_attrs(dict(f.attrs))

    @property
    def default_mach(self) -> float:
        """The Mach number the ROM FMUs run at unless told: the trained one (the middle of a
        trained range), the paper's 0.82 if the record has none."""
        return 0.82 if self.mach_range is None else 0.5 * sum(self.mach_range)

    def _mach_tolerance(self, tolerance: float) -> float:
        """No tolerance for a Mach-scheduled ROM: it interpolates, it does not extrapolate."""
        return 0.0 if self.schedule == "mach" else tolerance

    def mach_bounds(self, tolerance: float = MACH_TOLERANCE) -> tuple[float, float]:
        """The Mach numbers the ROM takes: the trained range +- tolerance (`_mach_tolerance`);
        (-inf, inf) if the record has none."""
        if self.mach_range is None:
            return -math.inf, math.inf
        tolerance = self._mach_tolerance(tolerance)
        return self.mach_range[0] - tolerance, self.mach_range[1] + tolerance

    def check_mach(self, mach: float, tolerance: float = MACH_TOLERANCE) -> None:
        """Refuse a Mach number outside `mach_bounds` (RomValidityError naming both)."""
        low, high = self.mach_bounds(tolerance)
        if not low <= mach <= high:
            lo, hi = self.mach_range
            trained = f"{lo:g}" if lo == hi else f"{lo:g}..{hi:g}"
            raise RomValidityError(
                f"mach={mach!r}: this ROM was trained at Mach {trained} "
                f"(+-{self._mach_tolerance(tolerance):g}); train one at this Mach number or "
                "pick its Mach"
            )

    def describe(self) -> list[str]:
        """Lines for `buzzsim rom info`."""
        if self.delta_max is None and self.mach_range is None:
            return ["training record: none (a model file from before buzzsim recorded it)"]

        def rng(v: tuple[float, float] | None, fmt: str = "g", scale: float = 1.0) -> str:
            if v is None:
                return "not recorded"
            lo, hi = (x * scale for x in v)
            return f"{lo:{fmt}}" if lo == hi else f"{lo:{fmt}} .. {hi:{fmt}}"

        deg = 180.0 / math.pi
        return [
            f"trained on: {', '.join(self.trained_on) or 'not recorded'}",
            f"Mach: {rng(self.mach_range)}"
            + (f" (scheduled on {self.schedule})" if self.schedule else "")
            + f"   alpha: {rng(self.alpha_deg)} deg   Re: {rng(self.reynolds, '.3g')}",
            f"delta: {rng(self.delta_range, '.3f', deg)} deg   guard |delta| <= "
            + (f"{self.delta_max * deg:.3f} deg" if self.delta_max is not None else "none"),
            f"sample time: {self.sample_time if self.sample_time is not None else '?'} s   "
            f"CFD: {', '.join(f'{k}={v}' for k, v in sorted(self.cfd.items())) or '?'}",
            "free-run fit factor on the training data: "
            + (f"{self.fit_factor:.2f} %" if self.fit_factor is not None else "not recorded"),
        ]


def sha256_of(path: str | Path) -> str:
    """SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def training_record(
    files: Sequence[str | Path],
    deltas: Sequence[np.ndarray],
    sample_time: float,
    fit_factors: Sequence[float],
    cfd_settings: Sequence[Mapping[str, Any]],
    schedule: str | None = None,
) -> TrainingRecord:
    """The record of a ROM trained on ``files`` (their delta histories, the model's free-run
    fit factor on each, and each file's CFD settings as its provenance holds them)."""
    all_delta = np.concatenate([np.asarray(d, dtype=float) for d in deltas])

    def span(key: str) -> tuple[float, float] | None:
        values = [float(s[key]) for s in cfd_settings if s.get(key) is not None]
        return (min(values), max(values)) if values and len(values) == len(cfd_settings) else None

    return TrainingRecord(
        delta_max=float(np.max(np.abs(all_delta))),
        delta_range=(float(all_delta.min()), float(all_delta.max())),
        mach_range=span("mach"),
        machs=tuple(float(s["mach"]) for s in cfd_settings if s.get("mach") is not None),
        alpha_deg=span("alpha_deg"),
        reynolds=span("reynolds"),
        sample_time=float(sample_time),
        trained_on=tuple(Path(p).name for p in files),
        sha256=tuple(sha256_of(p) for p in files),
        fit_factor=float(min(fit_factors)),
        cfd=dict(cfd_settings[0]) if cfd_settings else {},
        schedule=schedule,
    )
