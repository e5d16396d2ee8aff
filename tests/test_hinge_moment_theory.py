"""The aerodynamic spring of the aileron against thin-airfoil theory (subsonic, attached flow).

The buzz frequency of a free aileron with k = 0 is set by dC_MH/d delta (eq. 4 of Zahn &
Breitsamter, Aerospace 2020, 7, 162), so the solver's hinge-moment derivative is checked where a
closed theory exists: thin-airfoil theory (Glauert) with the Prandtl-Glauert factor 1/beta,
beta = sqrt(1 - M^2), for the paper's deflection shape (eq. 5, `solver.aileron`): camber
dz = tan(delta) (1 - x_H) xi^3, xi = (x - x_H) / (1 - x_H), x_H = 0.75.

- Lift: the zero-lift angle alpha_L0 = -(1/pi) int_0^pi dz/dx (cos theta - 1) d theta is exactly
  tan(delta) for this shape (x = (1 - cos theta) / 2 turns the integrand into a polynomial in
  cos theta), so dC_L/d delta = -2 pi / beta at delta = 0 (delta > 0 is trailing edge up).
- Hinge moment: computed here by the discrete-vortex method (vortex at the panel's quarter
  point, tangency at its three-quarter point, Katz & Plotkin, Low-Speed Aerodynamics, 2001,
  sec. 5.3), an independent discretisation of thin-airfoil theory converged to 4 digits
  with 400 cosine-spaced panels: dC_MH/d delta = -0.2216 / beta.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from solver.aileron import X_HINGE
from solver.stepper import CfdConfig, CfdStepper

MACH = 0.5
DELTA = math.radians(1.0)


def thin_airfoil_derivatives(n_panels: int = 400, x_hinge: float = X_HINGE) -> tuple[float, float]:
    """(dC_L/d delta, dC_MH/d delta) per rad of the eq. 5 camber deflection by the
    discrete-vortex method, incompressible (C_MH = M_H / (q c^2), M_H > 0 turning the TE up;
    module docstring)."""
    edges = 0.5 * (1.0 - np.cos(np.linspace(0.0, math.pi, n_panels + 1)))
    x_vortex = edges[:-1] + 0.25 * np.diff(edges)
    x_control = edges[:-1] + 0.75 * np.diff(edges)
    xi = np.clip((x_control - x_hinge) / (1.0 - x_hinge), 0.0, None)
    slope = 3.0 * xi**2  # d(dz)/dx per unit tan(delta)
    downwash = -1.0 / (2.0 * math.pi * (x_control[:, None] - x_vortex[None, :]))
    force = 2.0 * np.linalg.solve(downwash, slope)  # upward force per panel / (q c), U = 1
    aft = x_vortex > x_hinge
    return float(force.sum()), float(np.sum(force[aft] * (x_vortex[aft] - x_hinge)))


def test_discrete_vortex_reference_reproduces_the_closed_form_lift() -> None:
    """The reference itself: its lift slope equals the closed form -2 pi (alpha_L0 = tan delta)
    and its hinge moment is converged in the panel number."""
    cl_slope, cmh_slope = thin_airfoil_derivatives(400)
    assert cl_slope == pytest.approx(-2.0 * math.pi, rel=1e-4)
    assert cmh_slope == pytest.approx(thin_airfoil_derivatives(1600)[1], rel=1e-3)


def test_euler_hinge_moment_and_lift_derivatives_follow_thin_airfoil_theory() -> None:
    """Euler, coarse grid, NACA 0006 at M 0.5, alpha 0, delta = 1 deg (the section is symmetric,
    so C(-delta) = -C(delta) and one run gives the derivative): dC_L/d delta within 5 % of
    -2 pi / beta, dC_MH/d delta within 20 % of the thin-airfoil value (a 6 % thick section
    carries less hinge moment than the thin-airfoil limit; measured -12 %) and below it."""
    st = CfdStepper(
        CfdConfig(airfoil="naca0006", mach=MACH, alpha_deg=0.0, grid="coarse", delta_start=DELTA)
    )
    beta = math.sqrt(1.0 - MACH**2)
    cl_slope = st.loads.CL / DELTA
    cmh_slope = st.loads.CMH / DELTA
    theory = thin_airfoil_derivatives()[1] / beta
    assert cl_slope == pytest.approx(-2.0 * math.pi / beta, rel=0.05)
    assert 0.8 * abs(theory) < abs(cmh_slope) < abs(theory)
    assert cmh_slope < 0.0  # restoring: trailing edge up gives a trailing-edge-down moment
