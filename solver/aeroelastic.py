"""Free aileron: the one-degree-of-freedom hinge equation (paper eq. 4), in SI units,

    I_H delta''(t) + k delta(t) = M_H(t),      M_H = C_MH q_inf c_ref^2      (per m of span)

integrated with the same BDF2 formula as the flow (consistent in time): with omega = delta',

    (3 delta^{n+1} - 4 delta^n + delta^{n-1}) / (2 dt) = omega^{n+1}
    I_H (3 omega^{n+1} - 4 omega^n + omega^{n-1}) / (2 dt) + k delta^{n+1} = M_H^{n+1}

so that, for a given moment,

    delta^{n+1} = [M_H^{n+1} + I_H (4 omega^n - omega^{n-1}) / (2 dt)
                   + 3 I_H (4 delta^n - delta^{n-1}) / (4 dt^2)] / [9 I_H / (4 dt^2) + k].

`solver.stepper` evaluates this inside every dual-time sub-iteration with the current
M_H^{n+1} (strong coupling): at convergence flow and structure satisfy their BDF2 equations at
t^{n+1} together. A run starts from rest at delta_start (static past: delta^{n-1} = delta^n,
omega = 0): the aileron is held until t = 0 and released, a kink in delta'' that the BDF2
start resolves to first order in dt (second order with an exact history level).

With scheme "bdf1" (implicit Euler, the flow's BDF1 option) both equations use
(x^{n+1} - x^n) / dt instead, so that

    delta^{n+1} = [M_H^{n+1} + I_H omega^n / dt + I_H delta^n / dt^2] / [I_H / dt^2 + k].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from solver.errors import ConfigError
from solver.integrators import check_time_scheme


@dataclass
class FreeAileron:
    """BDF2 state of the free aileron (SI: kg m^2 per m, N m / rad per m, rad, rad/s, Pa, m).

    Parameters
    ----------
    inertia : I_H > 0; stiffness : k >= 0; delta_start : initial deflection (rad);
    q_inf : dynamic pressure; c_ref : reference chord; scheme : "bdf2" or "bdf1", the flow's
    time scheme (module docstring).
    """

    inertia: float
    stiffness: float
    delta_start: float
    q_inf: float
    c_ref: float = 1.0
    scheme: str = "bdf2"

    def __post_init__(self) -> None:
        check_time_scheme(self.scheme)
        if not self.inertia > 0.0:
            raise ConfigError(f"inertia={self.inertia!r} kg m^2 is not allowed: need > 0")
        if not self.stiffness >= 0.0:
            raise ConfigError(f"stiffness={self.stiffness!r} N m/rad is not allowed: need >= 0")
        if not abs(self.delta_start) <= math.radians(15.0):
            raise ConfigError(
                f"delta_start={math.degrees(self.delta_start)!r} deg is not allowed: "
                "need |delta_start| <= 15 deg"
            )
        if not self.q_inf > 0.0:
            raise ConfigError(f"q_inf={self.q_inf!r} Pa is not allowed: need > 0")
        self.delta_n = self.delta_nm1 = self.delta_start
        self.omega_n = self.omega_nm1 = 0.0

    def moment(self, cmh: float) -> float:
        """Hinge moment M_H = C_MH q_inf c_ref^2 (N m per m)."""
        return cmh * self.q_inf * self.c_ref**2

    def delta_next(self, moment: float, dt: float) -> float:
        """delta^{n+1} of the hinge equation for the moment M_H^{n+1} (module docstring)."""
        i, k = self.inertia, self.stiffness
        if self.scheme == "bdf1":
            rhs = moment + i * self.omega_n / dt + i * self.delta_n / (dt * dt)
            return rhs / (i / (dt * dt) + k)
        rhs = (
            moment
            + i * (4.0 * self.omega_n - self.omega_nm1) / (2.0 * dt)
            + 3.0 * i * (4.0 * self.delta_n - self.delta_nm1) / (4.0 * dt * dt)
        )
        return rhs / (9.0 * i / (4.0 * dt * dt) + k)

    def accept(self, delta_next: float, dt: float) -> None:
        """Shift the time levels after the step to delta_next is complete."""
        if self.scheme == "bdf1":
            omega_next = (delta_next - self.delta_n) / dt
        else:
            omega_next = (3.0 * delta_next - 4.0 * self.delta_n + self.delta_nm1) / (2.0 * dt)
        self.delta_nm1, self.delta_n = self.delta_n, delta_next
        self.omega_nm1, self.omega_n = self.omega_n, omega_next

    def get_state(self) -> dict[str, float]:
        """The time-level history (floats)."""
        return {
            "delta_n": self.delta_n,
            "delta_nm1": self.delta_nm1,
            "omega_n": self.omega_n,
            "omega_nm1": self.omega_nm1,
        }

    def set_state(self, state: dict[str, float]) -> None:
        """Restore a `get_state` copy."""
        for name, value in state.items():
            setattr(self, name, float(value))
