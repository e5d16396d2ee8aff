"""Rigid-aileron hinge dynamics, Zahn & Breitsamter 2020, eq. 4:

    I_H delta''(t) + k delta(t) = M_H(t),      M_H = C_MH q_inf c_ref^2   (per m of span)

integrated exactly over one step h for a moment M held constant over the step (the
zero-order hold of a co-simulation input). With w^2 = k / I_H >= 0 the exact solution is

    delta(h)  = delta_0 cos(w h) + delta'_0 S(h) + (M / I_H) C(h)
    delta'(h) = -delta_0 w^2 S(h) + delta'_0 cos(w h) + (M / I_H) S(h)

with S(h) = sin(w h) / w and C(h) = (1 - cos(w h)) / w^2 = 2 sin^2(w h / 2) / w^2, written so
that k = 0 (the paper's buzz case: S = h, C = h^2 / 2, the free-rotation polynomial) and small
w h lose no digits. The only error is that of holding M over the step (coupling error).
"""

from __future__ import annotations

import math

from solver.errors import ConfigError


def check_hinge_parameters(inertia: float, stiffness: float) -> None:
    """ConfigError unless I_H > 0 and k >= 0 (finite)."""
    if not (math.isfinite(inertia) and inertia > 0.0):
        raise ConfigError(f"I_H={inertia!r} kg m^2 is not allowed: need I_H > 0")
    if not (math.isfinite(stiffness) and stiffness >= 0.0):
        raise ConfigError(f"k={stiffness!r} N m/rad is not allowed: need k >= 0")


def hinge_step(
    delta: float, delta_dot: float, moment: float, inertia: float, stiffness: float, h: float
) -> tuple[float, float]:
    """Exact state (delta, delta') after a step h of eq. 4 with the moment held constant.

    Parameters
    ----------
    delta, delta_dot
        Deflection (rad) and rate (rad/s) at the start of the step.
    moment
        Hinge moment M_H (N m per m of span), held over the step.
    inertia, stiffness
        I_H (kg m^2 per m of span) > 0 and k (N m/rad per m of span) >= 0.
    h
        Step (s) >= 0.
    """
    omega = math.sqrt(stiffness / inertia)
    w2 = omega * omega
    wh = omega * h
    if wh < 1e-6:  # series of S and C: relative error below 1e-13
        s = h * (1.0 - wh * wh / 6.0)
        c = 0.5 * h * h * (1.0 - wh * wh / 12.0)
        cos_wh = 1.0 - 0.5 * wh * wh
    else:
        s = math.sin(wh) / omega
        c = 2.0 * math.sin(0.5 * wh) ** 2 / w2
        cos_wh = math.cos(wh)
    accel = moment / inertia
    delta_new = delta * cos_wh + delta_dot * s + accel * c
    delta_dot_new = -delta * w2 * s + delta_dot * cos_wh + accel * s
    return delta_new, delta_dot_new


def damped_free_response(t, delta_0: float, inertia: float, damping: float, stiffness: float):
    """Closed form of I delta'' + c delta' + K delta = 0, delta(0) = delta_0, delta'(0) = 0,
    underdamped (zeta = c / (2 sqrt(K I)) < 1):

        delta(t) = delta_0 e^(-zeta w t) (cos w_d t + zeta w / w_d sin w_d t),
        w = sqrt(K / I),  w_d = w sqrt(1 - zeta^2).

    The hinge with quasi-steady aerodynamics C_MH = -a delta - b delta' is this oscillator with
    c = b q c_ref^2 and K = k + a q c_ref^2 (the master's closed-form check).
    """
    import numpy as np

    omega = math.sqrt(stiffness / inertia)
    zeta = damping / (2.0 * math.sqrt(stiffness * inertia))
    if not 0.0 <= zeta < 1.0:
        raise ConfigError(f"zeta={zeta!r} is not underdamped: need 0 <= zeta < 1")
    omega_d = omega * math.sqrt(1.0 - zeta**2)
    t = np.asarray(t, dtype=float)
    return (
        delta_0
        * np.exp(-zeta * omega * t)
        * (np.cos(omega_d * t) + zeta * omega / omega_d * np.sin(omega_d * t))
    )
