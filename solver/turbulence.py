"""The Spalart-Allmaras one-equation model: standard "SA" with its negative-nu~ branch (SA-neg).

Reference: NASA Langley Turbulence Modeling Resource (TMR), "The Spalart-Allmaras Turbulence
Model", https://turbmodels.larc.nasa.gov/spalart.html : the standard model "SA" (Spalart &
Allmaras, Rech. Aerosp. 1, 1994, without the trip term) with ft2 KEPT (ct3 = 1.2, ct4 = 0.5),
and the "SA-neg" treatment of negative nu~ (Allmaras, Johnson & Spalart, ICCFD7-1902, 2012),
which equals SA wherever nu~ >= 0, so no clip is needed. Compressible form as implemented here
(per volume, U-based nondimensional units of `solver.state`, mu includes 1/Re):

    d(rho nu~)/dt + div(rho u nu~) = rho (P - D) + 1/sigma [div((mu + rho nu~ f_n) grad nu~)
                                      + cb2 rho |grad nu~|^2]

nu~ >= 0 (standard SA):
    chi = nu~ / nu,  fv1 = chi^3 / (chi^3 + cv1^3),  mu_t = rho nu~ fv1,
    fv2 = 1 - chi / (1 + chi fv1),  S-bar = nu~ fv2 / (kappa^2 d^2),
    S~ = Omega + S-bar                                     if S-bar >= -cv2 Omega,
    S~ = Omega + Omega (cv2^2 Omega + cv3 S-bar) / ((cv3 - 2 cv2) Omega - S-bar)  otherwise
         (TMR note 1(c): keeps S~ > 0),
    ft2 = ct3 exp(-ct4 chi^2),  r = min(nu~ / (S~ kappa^2 d^2), 10),
    g = r + cw2 (r^6 - r),  fw = g ((1 + cw3^6) / (g^6 + cw3^6))^(1/6),
    P = cb1 (1 - ft2) S~ nu~,   D = (cw1 fw - cb1 ft2 / kappa^2) (nu~ / d)^2,   f_n = 1
nu~ < 0 (SA-neg):
    P = cb1 (1 - ct3) Omega nu~,  D = -cw1 (nu~ / d)^2,  mu_t = 0,
    f_n = (cn1 + chi^3) / (cn1 - chi^3)

Omega is the vorticity magnitude |dv/dx - du/dy|, d the wall distance. The cb2 term is taken as
a cell source from the Green-Gauss cell gradient; the dropped TMR term
-(1/sigma)(nu + nu~) grad(rho) . grad(nu~) vanishes for constant density (TMR lists this form
with and without it). Wall: nu~ = 0; free stream: nu~_inf = 3 nu_inf (TMR recommendation).

Variants (`SA_VARIANTS`, each one change to the model above, TMR names; issue 15 item 4):
- "sa-noft2": ft2 = 0 (ct3 = 0; also in the SA-neg production), the form most codes use,
  OpenFOAM's `SpalartAllmaras` among them;
- "sa-r": the rotation correction of Dacles-Mariani, Zilliac, Chow & Bradshaw (AIAA J. 33(9),
  1995): Omega is replaced in S~ by S_p = Omega + c_rot min(0, S - Omega), c_rot = 2, with the
  strain magnitude S = sqrt(2 S_ij S_ij); in a vortex core (S < Omega) production falls, in a
  shear layer (S = Omega) nothing changes. Where S_p < 0, S~ = S_p + S-bar without the note
  1(c) limiter (production turns into a sink, the correction's intent), and r = 10 where
  S~ <= 0;
- "sa-comp": the compressibility correction of Spalart (AIAA 2000-2306, TMR "SA-comp"): the
  destruction gains c5 (nu~ / a)^2 (du_i/dx_j)(du_i/dx_j), c5 = 3.5, a the speed of sound
  (nu~ >= 0 only; SA-neg unchanged).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

from solver.errors import ConfigError

CB1 = 0.1355
SIGMA = 2.0 / 3.0
CB2 = 0.622
KAPPA = 0.41
CW2 = 0.3
CW3 = 2.0
CV1 = 7.1
CT3 = 1.2
CT4 = 0.5
CV2 = 0.7
CV3 = 0.9
CN1 = 16.0
CW1 = CB1 / KAPPA**2 + (1.0 + CB2) / SIGMA
NUT_FREESTREAM_RATIO = 3.0  # nu~_inf / nu_inf
R_MAX = 10.0
C_ROT = 2.0  # Dacles-Mariani et al. 1995
C5 = 3.5  # Spalart 2000


class SaVariant(NamedTuple):
    """The constants that tell the variants apart (module docstring)."""

    ct3: float
    c_rot: float
    c5: float


SA_VARIANTS = {
    "sa": SaVariant(CT3, 0.0, 0.0),
    "sa-noft2": SaVariant(0.0, 0.0, 0.0),
    "sa-r": SaVariant(CT3, C_ROT, 0.0),
    "sa-comp": SaVariant(CT3, 0.0, C5),
}


def sa_variant(name: str) -> SaVariant:
    """The constants of the SA variant `name`; a ConfigError naming the known ones otherwise."""
    try:
        return SA_VARIANTS[name]
    except KeyError:
        raise ConfigError(
            f"sa_variant={name!r} is not known: choose one of {', '.join(SA_VARIANTS)}"
        ) from None


@njit(cache=True, inline="always")
def fv1(chi: float) -> float:
    """fv1 = chi^3 / (chi^3 + cv1^3) (0 for chi <= 0)."""
    if chi <= 0.0:
        return 0.0
    c3 = chi * chi * chi
    return c3 / (c3 + CV1 * CV1 * CV1)


@njit(cache=True, inline="always")
def eddy_viscosity(rho: float, nu_tilde: float, mu: float) -> float:
    """mu_t = rho nu~ fv1(rho nu~ / mu), 0 for nu~ < 0 (SA-neg)."""
    if nu_tilde <= 0.0:
        return 0.0
    return rho * nu_tilde * fv1(rho * nu_tilde / mu)


@njit(cache=True, inline="always")
def diffusion_coefficient(rho: float, nu_tilde: float, mu: float) -> float:
    """mu + rho nu~ f_n: f_n = 1 for nu~ >= 0, (cn1 + chi^3) / (cn1 - chi^3) for nu~ < 0."""
    if nu_tilde >= 0.0:
        return mu + rho * nu_tilde
    chi = rho * nu_tilde / mu
    c3 = chi * chi * chi
    return mu + rho * nu_tilde * (CN1 + c3) / (CN1 - c3)


@njit(cache=True)
def sa_source(
    nu_tilde: float, nu: float, omega: float, d: float, ct3: float = CT3, comp: float = 0.0
) -> tuple[float, float, float]:
    """(P, D, dD/dnu~ - dP/dnu~ approximated) per unit mass of the SA equation (module
    docstring): production P, destruction D, and a non-negative implicit coefficient J used
    in the pseudo-time diagonal (J = max(0, (2 D - P) / nu~), the Jacobian of D ~ nu~^2 and
    P ~ nu~ with the functions of chi frozen). `omega` is the production's rate (Omega, or
    S_p of "sa-r"), `ct3` 0 for "sa-noft2", `comp` = c5 |grad u|^2 / a^2 for "sa-comp"
    (D += comp nu~^2)."""
    if nu_tilde < 0.0:
        p = CB1 * (1.0 - ct3) * omega * nu_tilde
        dest = -CW1 * (nu_tilde / d) ** 2
        jac = max(0.0, (2.0 * dest - p) / nu_tilde)
        return p, dest, jac
    chi = nu_tilde / nu
    f1 = fv1(chi)
    fv2 = 1.0 - chi / (1.0 + chi * f1)
    kd2 = KAPPA * KAPPA * d * d
    s_bar = nu_tilde * fv2 / kd2
    if s_bar >= -CV2 * omega or omega < 0.0:
        s_t = omega + s_bar
    else:
        s_t = omega + omega * (CV2 * CV2 * omega + CV3 * s_bar) / (
            (CV3 - 2.0 * CV2) * omega - s_bar
        )
    ft2 = ct3 * math.exp(-CT4 * chi * chi)
    if s_t > 0.0:
        r = min(nu_tilde / (s_t * kd2), R_MAX)
    else:
        r = R_MAX
    g = r + CW2 * (r**6 - r)
    cw36 = CW3**6
    fw = g * ((1.0 + cw36) / (g**6 + cw36)) ** (1.0 / 6.0)
    p = CB1 * (1.0 - ft2) * s_t * nu_tilde
    dest = (CW1 * fw - CB1 * ft2 / (KAPPA * KAPPA)) * (nu_tilde / d) ** 2 + comp * nu_tilde**2
    jac = max(0.0, (2.0 * dest - p) / nu_tilde) if nu_tilde > 0.0 else 0.0
    return p, dest, jac


@njit(cache=True, inline="always")
def production_rate(ux: float, uy: float, vx: float, vy: float, c_rot: float) -> float:
    """The rate in S~: Omega = |vx - uy|, or with c_rot > 0 (Dacles-Mariani et al. 1995)
    S_p = Omega + c_rot min(0, S - Omega), S = sqrt(2 S_ij S_ij) = sqrt(2 ux^2 + 2 vy^2
    + (uy + vx)^2) in 2D."""
    omega = abs(vx - uy)
    if c_rot == 0.0:
        return omega
    strain = math.sqrt(2.0 * (ux * ux + vy * vy) + (uy + vx) ** 2)
    return omega + c_rot * min(0.0, strain - omega)


@njit(cache=True, inline="always")
def sa_diffusion_flux(coef: float, gx: float, gy: float, sx: float, sy: float) -> float:
    """Diffusive flux (1/sigma) (mu + rho nu~ f_n) grad(nu~) . S through a face of scaled
    normal S; `coef` is the face value of mu + rho nu~ f_n (`diffusion_coefficient`)."""
    return coef * (gx * sx + gy * sy) / SIGMA
