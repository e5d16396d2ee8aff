"""Viscous (Navier-Stokes) fluxes, Sutherland viscosity and the Spalart-Allmaras terms.

Nondimensional as `solver.state` (rho_inf, U_inf, c_ref): the viscosity mu includes 1/Re,

    mu = (mu / mu_inf) / Re,   mu / mu_inf = t^1.5 (1 + s) / (t + s)      (Sutherland)
    t = T / T_inf = gamma M^2 p / rho,   s = S / T_inf = 110.4 K / T_inf (solver.freestream),

and the viscous flux through a face of scaled normal S (Stokes' hypothesis, Fourier's law with
c_p T = gamma/(gamma - 1) p / rho, Pr = 0.72, Pr_t = 0.9, mu_t from `solver.turbulence`):

    tau = (mu + mu_t) (grad u + grad u^T - 2/3 div(u) I)
    F_v . S = (0, tau S, u . tau S + k grad(p/rho) . S),   k = gamma/(gamma - 1) (mu/Pr + mu_t/Pr_t)

so the residual of `solver.residual` becomes R = sum_f (F_c - F_v) . S - V (SA sources).

Gradients. Cell gradients by Green-Gauss, grad(phi)_c = (1/V) sum_f phi_f S_f, with the face
value the mean of the two cells (the wall value on a no-slip wall). Face gradients: the mean of
the two cell gradients with a correction along the line joining the cell centres (unit vector
e, length L), which replaces the mean's component along e by the two-point difference:

    grad_f = g + ((phi_R - phi_L) / L - g . e) e,      g = (grad_L + grad_R) / 2

(Weiss, Maruszewski & Smith, AIAA J. 37(1), 1999; Blazek, "Computational Fluid Dynamics",
2015, Sec. 5.4). On a far-field face the interior cell gradient is used.

No-slip wall (j = 0 faces marked `noslip`), adiabatic, moving: the wall value of u is the wall
velocity v_g n (v_g = w_f / |S| the ALE normal face speed; the tangential wall speed of the
rotating aileron, below 0.2 % of U_inf for buzz amplitudes, is neglected), nu~ = 0, the heat
flux is zero and mu_t = 0; the wall-normal derivatives come from the first cell, at the normal
distance d0 from the face (`FvGeometry.wall_coef`):

    grad_w = grad_c + ((phi_c - phi_w) / d0 - grad_c . n) n.

A WALL face that is not no-slip (a symmetry plane, e.g. ahead of a flat plate) carries no
viscous flux. The mirrored slip-wall ghosts of `solver.boundary` still feed the convective
MUSCL stencil next to a no-slip wall (there the limiter then drops the tangential slope).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from solver.boundary import FarField
from solver.flux import HARTEN_EPS
from solver.freestream import SUTHERLAND_S
from solver.fvgeometry import CUT, WALL, FvGeometry
from solver.residual import Residual
from solver.state import GM1, NG, NVAR_EULER
from solver.turbulence import (
    CB2,
    NUT_FREESTREAM_RATIO,
    SA_VARIANTS,
    SIGMA,
    diffusion_coefficient,
    eddy_viscosity,
    production_rate,
    sa_diffusion_flux,
    sa_source,
)
from solver.walldistance import WallDistance

GAMMA = GM1 + 1.0
PRANDTL = 0.72
PRANDTL_TURB = 0.9
CP_FACTOR = GAMMA / GM1  # c_p T = CP_FACTOR p / rho
NGRAD = 4  # gradients of u, v, a = p / rho, nu~
TURBULENCE_MODELS = ("laminar", *SA_VARIANTS)


@njit(cache=True, inline="always")
def sutherland_ratio(t: float, s: float) -> float:
    """mu / mu_inf = t^1.5 (1 + s) / (t + s) for t = T / T_inf, s = S / T_inf."""
    return t * math.sqrt(t) * (1.0 + s) / (t + s)


@njit(cache=True, inline="always")
def viscous_face_flux(
    u: float, v: float, ux: float, uy: float, vx: float, vy: float, ax: float, ay: float,
    mu: float, mut: float, sx: float, sy: float,
) -> tuple[float, float, float]:  # fmt: skip
    """Momentum and energy components of F_v . S (module docstring) from the face velocity,
    the face gradients of u, v and a = p/rho, laminar and eddy viscosity (1/Re included) and
    the scaled normal S."""
    m = mu + mut
    div = ux + vy
    txx = m * (2.0 * ux - 2.0 / 3.0 * div)
    tyy = m * (2.0 * vy - 2.0 / 3.0 * div)
    txy = m * (uy + vx)
    fx = txx * sx + txy * sy
    fy = txy * sx + tyy * sy
    k = CP_FACTOR * (mu / PRANDTL + mut / PRANDTL_TURB)
    return fx, fy, u * fx + v * fy + k * (ax * sx + ay * sy)


@njit(cache=True, inline="always")
def _phi(w, ii, jj, k) -> float:
    """Gradient variable k (u, v, p/rho, nu~) of padded cell (ii, jj)."""
    if k == 0:
        return w[ii, jj, 1]
    if k == 1:
        return w[ii, jj, 2]
    if k == 2:
        return w[ii, jj, 3] / w[ii, jj, 0]
    if w.shape[2] > NVAR_EULER:
        return w[ii, jj, NVAR_EULER]
    return 0.0


@njit(cache=True)
def cell_properties(w, t_scale, s_ratio, inv_re, mu_p, mut_p) -> None:
    """Laminar (Sutherland) and SA eddy viscosity of every interior and first-ghost cell of
    the padded primitives w (corners skipped)."""
    n0, n1 = w.shape[0], w.shape[1]
    sa = w.shape[2] > NVAR_EULER
    for ii in range(NG - 1, n0 - NG + 1):
        ghost_i = ii < NG or ii >= n0 - NG
        for jj in range(NG - 1, n1 - NG + 1):
            if ghost_i and (jj < NG or jj >= n1 - NG):
                continue
            rho = w[ii, jj, 0]
            mu = sutherland_ratio(t_scale * w[ii, jj, 3] / rho, s_ratio) * inv_re
            mu_p[ii, jj] = mu
            mut_p[ii, jj] = eddy_viscosity(rho, w[ii, jj, NVAR_EULER], mu) if sa else 0.0


@njit(cache=True)
def _green_gauss_column(i, w, vol, si, sj, wj, j0_kind, noslip, grad) -> None:
    """Green-Gauss gradients of the cells of column i."""
    nj = vol.shape[1]
    ii = i + NG
    for j in range(nj):
        jj = j + NG
        for k in range(NGRAD):
            pc = _phi(w, ii, jj, k)
            pw = 0.5 * (pc + _phi(w, ii - 1, jj, k))
            pe = 0.5 * (pc + _phi(w, ii + 1, jj, k))
            pn = 0.5 * (pc + _phi(w, ii, jj + 1, k))
            if j == 0 and j0_kind[i] == WALL and noslip[i]:
                ds = math.hypot(sj[i, 0, 0], sj[i, 0, 1])
                vgn = wj[i, 0] / ds
                if k == 0:
                    ps = vgn * sj[i, 0, 0] / ds
                elif k == 1:
                    ps = vgn * sj[i, 0, 1] / ds
                elif k == 2:
                    ps = pc
                else:
                    ps = 0.0
            else:
                ps = 0.5 * (pc + _phi(w, ii, jj - 1, k))
            gx = pe * si[i + 1, j, 0] - pw * si[i, j, 0] + pn * sj[i, j + 1, 0] - ps * sj[i, j, 0]
            gy = pe * si[i + 1, j, 1] - pw * si[i, j, 1] + pn * sj[i, j + 1, 1] - ps * sj[i, j, 1]
            grad[i, j, k, 0] = gx / vol[i, j]
            grad[i, j, k, 1] = gy / vol[i, j]


@njit(cache=True)
def green_gauss(w, vol, si, sj, wj, j0_kind, noslip, grad) -> None:
    """Cell gradients grad[i, j, k, :] of the NGRAD variables (module docstring)."""
    for i in range(vol.shape[0]):
        _green_gauss_column(i, w, vol, si, sj, wj, j0_kind, noslip, grad)


@njit(cache=True, parallel=True)
def green_gauss_parallel(w, vol, si, sj, wj, j0_kind, noslip, grad) -> None:
    """As `green_gauss`, columns spread over numba threads."""
    for i in prange(vol.shape[0]):
        _green_gauss_column(np.int64(i), w, vol, si, sj, wj, j0_kind, noslip, grad)


@njit(cache=True, inline="always")
def _face_gradient(grad, il, jl, ir, jr, k, dphi, ex, ey, inv_len) -> tuple[float, float]:
    """Mean of two cell gradients with the correction along the centre line (docstring)."""
    gx = 0.5 * (grad[il, jl, k, 0] + grad[ir, jr, k, 0])
    gy = 0.5 * (grad[il, jl, k, 1] + grad[ir, jr, k, 1])
    c = dphi * inv_len - (gx * ex + gy * ey)
    return gx + c * ex, gy + c * ey


@njit(cache=True)
def _interior_face(
    w, grad, centre, mu_p, mut_p, il, jl, ir, jr, pil, pjl, sx, sy, res, add_l, add_r
) -> None:
    """Viscous flux through the face between cells L = (il, jl) and R = (ir, jr) (interior
    indices; (pil, pjl) is L's padded index, which may be a ghost such as the wake-cut partner's
    copy), S pointing from L to R; subtracts it from res[L] if add_l, adds it to res[R] if
    add_r."""
    pir, pjr = ir + NG, jr + NG
    ex = centre[ir, jr, 0] - centre[il, jl, 0]
    ey = centre[ir, jr, 1] - centre[il, jl, 1]
    length = math.hypot(ex, ey)
    inv_len = 1.0 / length
    ex *= inv_len
    ey *= inv_len
    ux, uy = _face_gradient(
        grad, il, jl, ir, jr, 0, w[pir, pjr, 1] - w[pil, pjl, 1], ex, ey, inv_len
    )
    vx, vy = _face_gradient(
        grad, il, jl, ir, jr, 1, w[pir, pjr, 2] - w[pil, pjl, 2], ex, ey, inv_len
    )
    da = w[pir, pjr, 3] / w[pir, pjr, 0] - w[pil, pjl, 3] / w[pil, pjl, 0]
    ax, ay = _face_gradient(grad, il, jl, ir, jr, 2, da, ex, ey, inv_len)
    u = 0.5 * (w[pil, pjl, 1] + w[pir, pjr, 1])
    v = 0.5 * (w[pil, pjl, 2] + w[pir, pjr, 2])
    mu = 0.5 * (mu_p[pil, pjl] + mu_p[pir, pjr])
    mut = 0.5 * (mut_p[pil, pjl] + mut_p[pir, pjr])
    fx, fy, fe = viscous_face_flux(u, v, ux, uy, vx, vy, ax, ay, mu, mut, sx, sy)
    fn = 0.0
    if w.shape[2] > NVAR_EULER:
        k = NVAR_EULER
        nx, ny = _face_gradient(
            grad, il, jl, ir, jr, 3, w[pir, pjr, k] - w[pil, pjl, k], ex, ey, inv_len
        )
        rho = 0.5 * (w[pil, pjl, 0] + w[pir, pjr, 0])
        coef = diffusion_coefficient(rho, 0.5 * (w[pil, pjl, k] + w[pir, pjr, k]), mu)
        fn = sa_diffusion_flux(coef, nx, ny, sx, sy)
    if add_l:
        res[il, jl, 1] -= fx
        res[il, jl, 2] -= fy
        res[il, jl, 3] -= fe
        if w.shape[2] > NVAR_EULER:
            res[il, jl, NVAR_EULER] -= fn
    if add_r:
        res[ir, jr, 1] += fx
        res[ir, jr, 2] += fy
        res[ir, jr, 3] += fe
        if w.shape[2] > NVAR_EULER:
            res[ir, jr, NVAR_EULER] += fn


@njit(cache=True)
def _boundary_face(w, grad, mu_p, mut_p, i, j, pgi, pgj, sx, sy, sign, res) -> None:
    """Far-field face of interior cell (i, j) with ghost (pgi, pgj): interior gradient, mean
    face values; sign = +1 if S points out of the cell (flux subtracted), -1 if into it."""
    pi, pj = i + NG, j + NG
    u = 0.5 * (w[pi, pj, 1] + w[pgi, pgj, 1])
    v = 0.5 * (w[pi, pj, 2] + w[pgi, pgj, 2])
    mu = 0.5 * (mu_p[pi, pj] + mu_p[pgi, pgj])
    mut = 0.5 * (mut_p[pi, pj] + mut_p[pgi, pgj])
    g = grad[i, j]
    fx, fy, fe = viscous_face_flux(
        u, v, g[0, 0], g[0, 1], g[1, 0], g[1, 1], g[2, 0], g[2, 1], mu, mut, sx, sy
    )
    res[i, j, 1] -= sign * fx
    res[i, j, 2] -= sign * fy
    res[i, j, 3] -= sign * fe
    if w.shape[2] > NVAR_EULER:
        k = NVAR_EULER
        rho = 0.5 * (w[pi, pj, 0] + w[pgi, pgj, 0])
        coef = diffusion_coefficient(rho, 0.5 * (w[pi, pj, k] + w[pgi, pgj, k]), mu)
        res[i, j, k] -= sign * sa_diffusion_flux(coef, g[3, 0], g[3, 1], sx, sy)


@njit(cache=True)
def wall_face_gradients(w, grad, centre, sj, wj, wall_coef, i) -> tuple:
    """Wall velocity, wall-normal distance d0 of the first cell, and the wall gradients of u,
    v and nu~ at the j = 0 face of column i (module docstring)."""
    sx, sy = sj[i, 0, 0], sj[i, 0, 1]
    ds = math.hypot(sx, sy)
    nx, ny = sx / ds, sy / ds
    vgn = wj[i, 0] / ds
    uw, vw = vgn * nx, vgn * ny
    d0 = wall_coef[i] * (
        (centre[i, 1, 0] - centre[i, 0, 0]) * nx + (centre[i, 1, 1] - centre[i, 0, 1]) * ny
    )
    pi, pj = i + NG, NG
    g = grad[i, 0]
    cu = (w[pi, pj, 1] - uw) / d0 - (g[0, 0] * nx + g[0, 1] * ny)
    cv = (w[pi, pj, 2] - vw) / d0 - (g[1, 0] * nx + g[1, 1] * ny)
    nut = w[pi, pj, NVAR_EULER] if w.shape[2] > NVAR_EULER else 0.0
    cn = nut / d0 - (g[3, 0] * nx + g[3, 1] * ny)
    return (
        uw, vw, d0,
        g[0, 0] + cu * nx, g[0, 1] + cu * ny,
        g[1, 0] + cv * nx, g[1, 1] + cv * ny,
        g[3, 0] + cn * nx, g[3, 1] + cn * ny,
    )  # fmt: skip


@njit(cache=True)
def _wall_face(w, grad, centre, mu_p, sj, wj, wall_coef, i, res) -> None:
    """Viscous flux of the no-slip, adiabatic wall face of column i into cell (i, 0)."""
    uw, vw, _, ux, uy, vx, vy, nx, ny = wall_face_gradients(w, grad, centre, sj, wj, wall_coef, i)
    mu = mu_p[i + NG, NG]
    sx, sy = sj[i, 0, 0], sj[i, 0, 1]
    fx, fy, _ = viscous_face_flux(uw, vw, ux, uy, vx, vy, 0.0, 0.0, mu, 0.0, sx, sy)
    res[i, 0, 1] += fx
    res[i, 0, 2] += fy
    res[i, 0, 3] += uw * fx + vw * fy
    if w.shape[2] > NVAR_EULER:
        res[i, 0, NVAR_EULER] += sa_diffusion_flux(mu, nx, ny, sx, sy)


@njit(cache=True)
def _i_faces_row(j, w, grad, centre, mu_p, mut_p, si, res) -> None:
    """Viscous fluxes of the i-faces of row j (writes res[:, j] only)."""
    ni = res.shape[0]
    jj = j + NG
    _boundary_face(w, grad, mu_p, mut_p, 0, j, NG - 1, jj, si[0, j, 0], si[0, j, 1], -1.0, res)
    for i in range(1, ni):
        _interior_face(
            w, grad, centre, mu_p, mut_p, i - 1, j, i, j, i - 1 + NG, jj,
            si[i, j, 0], si[i, j, 1], res, True, True,
        )  # fmt: skip
    _boundary_face(
        w, grad, mu_p, mut_p, ni - 1, j, ni + NG, jj, si[ni, j, 0], si[ni, j, 1], 1.0, res
    )


@njit(cache=True)
def _j_faces_col(i, w, grad, centre, mu_p, mut_p, sj, wj, j0_kind, wall_coef, noslip, res):
    """Viscous fluxes of the j-faces of column i (writes res[i, :] only; a wake-cut face
    updates its own cell, the partner column its own)."""
    ni, nj = res.shape[0], res.shape[1]
    ii = i + NG
    kind = j0_kind[i]
    if kind == CUT:
        p = ni - 1 - i
        _interior_face(
            w, grad, centre, mu_p, mut_p, p, 0, i, 0, ii, NG - 1,
            sj[i, 0, 0], sj[i, 0, 1], res, False, True,
        )  # fmt: skip
    elif kind == WALL:
        if noslip[i]:
            _wall_face(w, grad, centre, mu_p, sj, wj, wall_coef, i, res)
    else:
        _boundary_face(w, grad, mu_p, mut_p, i, 0, ii, NG - 1, sj[i, 0, 0], sj[i, 0, 1], -1.0, res)
    for j in range(1, nj):
        _interior_face(
            w, grad, centre, mu_p, mut_p, i, j - 1, i, j, ii, j - 1 + NG,
            sj[i, j, 0], sj[i, j, 1], res, True, True,
        )  # fmt: skip
    _boundary_face(
        w, grad, mu_p, mut_p, i, nj - 1, ii, nj + NG, sj[i, nj, 0], sj[i, nj, 1], 1.0, res
    )


@njit(cache=True)
def viscous_fluxes(w, grad, centre, mu_p, mut_p, si, sj, wj, j0_kind, wall_coef, noslip, res):
    """res -= sum_f F_v . S over all faces (module docstring), one thread."""
    for j in range(res.shape[1]):
        _i_faces_row(j, w, grad, centre, mu_p, mut_p, si, res)
    for i in range(res.shape[0]):
        _j_faces_col(i, w, grad, centre, mu_p, mut_p, sj, wj, j0_kind, wall_coef, noslip, res)


@njit(cache=True, parallel=True)
def viscous_fluxes_parallel(
    w, grad, centre, mu_p, mut_p, si, sj, wj, j0_kind, wall_coef, noslip, res
) -> None:
    """As `viscous_fluxes`, rows then columns spread over numba threads (race-free: each
    row / column writes only itself), the same arithmetic."""
    for j in prange(res.shape[1]):
        _i_faces_row(np.int64(j), w, grad, centre, mu_p, mut_p, si, res)
    for i in prange(res.shape[0]):
        _j_faces_col(
            np.int64(i), w, grad, centre, mu_p, mut_p, sj, wj, j0_kind, wall_coef, noslip, res
        )


@njit(cache=True)
def sa_sources(w, grad, vol, mu_p, dist, ct3, c_rot, c5, res, jac) -> None:
    """res[..., nu~] -= V (rho (P - D) + cb2/sigma rho |grad nu~|^2) (solver.turbulence, with
    the variant's ct3, c_rot, c5: `SaVariant`); jac = V rho J, the implicit coefficient of the
    destruction-production balance."""
    ni, nj = vol.shape
    k = NVAR_EULER
    for i in range(ni):
        for j in range(nj):
            pi, pj = i + NG, j + NG
            rho = w[pi, pj, 0]
            g = grad[i, j]
            ux, uy, vx, vy = g[0, 0], g[0, 1], g[1, 0], g[1, 1]
            rate = production_rate(ux, uy, vx, vy, c_rot)
            comp = 0.0
            if c5 != 0.0:  # c5 |grad u|^2 / a^2, a^2 = gamma p / rho
                comp = c5 * (ux * ux + uy * uy + vx * vx + vy * vy) * rho / (GAMMA * w[pi, pj, 3])
            p, d, jc = sa_source(w[pi, pj, k], mu_p[pi, pj] / rho, rate, dist[i, j], ct3, comp)
            cb2 = CB2 / SIGMA * (g[3, 0] * g[3, 0] + g[3, 1] * g[3, 1])
            res[i, j, k] -= vol[i, j] * rho * (p - d + cb2)
            jac[i, j] = vol[i, j] * jc


@njit(cache=True)
def viscous_radii(w, mu_p, mut_p, vol, si, sj, ri, rj) -> None:
    """ri, rj += 4 |S|^2 / (V_L + V_R) max(4/3 nu_e, gamma (nu/Pr + nu_t/Pr_t), (nu + |nu~|)/sigma)
    (Blazek 2015, Sec. 6.1.4), the viscous part of the LU-SGS spectral radius."""
    ni, nj = vol.shape
    sa = w.shape[2] > NVAR_EULER
    for i in range(ni + 1):
        for j in range(nj):
            a, b = max(i - 1, 0), min(i, ni - 1)
            ri[i, j] += _face_radius(
                w,
                mu_p,
                mut_p,
                a + NG,
                j + NG,
                b + NG,
                j + NG,
                si[i, j, 0],
                si[i, j, 1],
                vol[a, j] + vol[b, j],
                sa,
            )
    for i in range(ni):
        for j in range(nj + 1):
            a, b = max(j - 1, 0), min(j, nj - 1)
            rj[i, j] += _face_radius(
                w,
                mu_p,
                mut_p,
                i + NG,
                a + NG,
                i + NG,
                b + NG,
                sj[i, j, 0],
                sj[i, j, 1],
                vol[i, a] + vol[i, b],
                sa,
            )


@njit(cache=True, inline="always")
def _face_radius(w, mu_p, mut_p, ai, aj, bi, bj, sx, sy, vsum, sa) -> float:
    rho = 0.5 * (w[ai, aj, 0] + w[bi, bj, 0])
    nu = 0.5 * (mu_p[ai, aj] + mu_p[bi, bj]) / rho
    nut = 0.5 * (mut_p[ai, aj] + mut_p[bi, bj]) / rho
    c = max(4.0 / 3.0 * (nu + nut), GAMMA * (nu / PRANDTL + nut / PRANDTL_TURB))
    if sa:
        c = max(c, (nu + abs(0.5 * (w[ai, aj, NVAR_EULER] + w[bi, bj, NVAR_EULER]))) / SIGMA)
    return 4.0 * (sx * sx + sy * sy) / vsum * c


@njit(cache=True)
def _scale_sa_increment(dq, diag, jac) -> None:
    """Point-implicit SA source: dq[..., nu~] *= diag / (diag + jac)."""
    ni, nj = diag.shape
    for i in range(ni):
        for j in range(nj):
            dq[i, j, NVAR_EULER] *= diag[i, j] / (diag[i, j] + jac[i, j])


class ViscousResidual(Residual):
    """R(q) of the Navier-Stokes equations, laminar or with the SA model (module docstring).

    Parameters
    ----------
    shape : (ni, nj) cells.
    far : a free-stream primitive state (rho, u, v, p) or a `solver.boundary.FarField` with
        nvar variables (nu~_inf = 3 / Re appended to the state for SA).
    mach, reynolds : free-stream Mach and Reynolds numbers (Re on c_ref).
    t_inf : free-stream temperature in K (for Sutherland's S / T_inf).
    turbulence : "laminar", "sa" or an SA variant of `solver.turbulence.SA_VARIANTS`
        ("sa-noft2", "sa-r", "sa-comp"): SA adds its working variable rho nu~ as the fifth
        conserved variable; free stream nu~ = 3 nu_inf.
    noslip : (ni,) bool, no-slip faces among the j = 0 WALL faces (default: all WALL faces).
    limiter, entropy_fix, parallel : as `solver.residual.Residual` (parallel: gradients and
        viscous fluxes also on numba threads; sources and properties on one).
    """

    def __init__(
        self,
        shape: tuple[int, int],
        far: FarField | np.ndarray,
        *,
        mach: float,
        reynolds: float,
        t_inf: float,
        turbulence: str = "sa",
        noslip: np.ndarray | None = None,
        limiter: str = "van_albada",
        entropy_fix: float = HARTEN_EPS,
        parallel: bool = False,
    ) -> None:
        if turbulence not in TURBULENCE_MODELS:
            raise ValueError(
                f"turbulence={turbulence!r} is not known: choose one of {TURBULENCE_MODELS}"
            )
        if not reynolds > 0.0:
            raise ValueError(f"reynolds={reynolds!r} is not allowed: need > 0")
        self.sa = turbulence != "laminar"
        self.sa_constants = SA_VARIANTS[turbulence] if self.sa else None  # checked above
        nvar = NVAR_EULER + 1 if self.sa else NVAR_EULER
        self.nu_tilde_inf = NUT_FREESTREAM_RATIO / reynolds if self.sa else 0.0
        if not isinstance(far, FarField):
            w_full = np.zeros(nvar)
            w_full[:NVAR_EULER] = np.asarray(far)[:NVAR_EULER]
            if self.sa:
                w_full[NVAR_EULER] = self.nu_tilde_inf  # nu~_inf = 3 mu_inf / (rho_inf Re)
            far = w_full
        super().__init__(
            shape, far, nvar=nvar, limiter=limiter, entropy_fix=entropy_fix, parallel=parallel
        )
        ni, nj = shape
        self.mach = float(mach)
        self.reynolds = float(reynolds)
        self.t_scale = GAMMA * self.mach**2
        self.s_ratio = SUTHERLAND_S / float(t_inf)
        self.noslip = None if noslip is None else np.ascontiguousarray(noslip, dtype=np.bool_)
        self.grad = np.zeros((ni, nj, NGRAD, 2))
        self.mu = np.zeros((ni + 2 * NG, nj + 2 * NG))
        self.mut = np.zeros((ni + 2 * NG, nj + 2 * NG))
        self.sa_jac = np.zeros(shape)
        self.wall_distance: WallDistance | None = None
        self.implicit_terms = self
        self._gradients = green_gauss_parallel if parallel else green_gauss
        self._fluxes = viscous_fluxes_parallel if parallel else viscous_fluxes

    @property
    def nvar(self) -> int:
        """Conserved variables per cell (4 laminar, 5 with SA)."""
        return self.w.shape[2]

    def uniform_state(self, q_inf: np.ndarray) -> np.ndarray:
        """A conserved state (ni, nj, nvar) of the free stream q_inf (rho, rho u, rho v, E),
        with rho nu~ = rho nu~_inf for SA."""
        ni, nj = self.grad.shape[:2]
        q = np.zeros((ni, nj, self.nvar))
        q[..., :NVAR_EULER] = q_inf[:NVAR_EULER]
        if self.sa:
            q[..., NVAR_EULER] = q_inf[0] * self.nu_tilde_inf
        return q

    def _noslip(self, geo: FvGeometry) -> np.ndarray:
        if self.noslip is None:
            self.noslip = np.ascontiguousarray(geo.j0_kind == WALL)
        return self.noslip

    def __call__(self, q: np.ndarray, geo: FvGeometry, res: np.ndarray) -> None:
        """res <- R(q): convective part (`Residual`), then viscous fluxes and SA sources."""
        super().__call__(q, geo, res)
        noslip = self._noslip(geo)
        w = self.w
        cell_properties(w, self.t_scale, self.s_ratio, 1.0 / self.reynolds, self.mu, self.mut)
        self._gradients(w, geo.vol, geo.si, geo.sj, geo.wj, geo.j0_kind, noslip, self.grad)
        centre = geo.metrics.centre
        self._fluxes(
            w, self.grad, centre, self.mu, self.mut, geo.si, geo.sj, geo.wj,
            geo.j0_kind, geo.wall_coef, noslip, res,
        )  # fmt: skip
        if self.sa:
            if self.wall_distance is None:
                self.wall_distance = WallDistance(geo, noslip)
            else:
                self.wall_distance.update(geo)
            sa_sources(
                w, self.grad, geo.vol, self.mu, self.wall_distance.distance,
                *self.sa_constants, res, self.sa_jac,
            )  # fmt: skip

    # -- LU-SGS hooks (solver.integrators.LuSgs) ----------------------------------------------
    def add_spectral_radii(self, geo: FvGeometry, ri: np.ndarray, rj: np.ndarray) -> None:
        """Add the viscous spectral radii of the last evaluated state to ri, rj."""
        viscous_radii(self.w, self.mu, self.mut, geo.vol, geo.si, geo.sj, ri, rj)

    def scale_increment(self, dq: np.ndarray, diag: np.ndarray) -> None:
        """Point-implicit SA source term on the LU-SGS increment (no-op when laminar)."""
        if self.sa:
            _scale_sa_increment(dq, diag, self.sa_jac)

    # -- wall quantities ----------------------------------------------------------------------
    def wall_friction(
        self, geo: FvGeometry, q: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(cf, y+) per j = 0 face (NaN off the no-slip wall): cf = tau_w . t / (1/2) with t
        the unit face tangent along +i, y+ = d0 sqrt(|tau_w . t| / rho) / nu at the first cell.
        From the last evaluated state, or from q (one residual evaluation) if given."""
        if q is not None:
            self(q, geo, np.zeros_like(q))
        return wall_friction(
            self.w, self.grad, geo.metrics.centre, self.mu, geo.sj, geo.wj,
            geo.wall_coef, self._noslip(geo),
        )  # fmt: skip


def friction_loads(
    x_wall: np.ndarray, y_wall: np.ndarray, cf: np.ndarray, alpha_deg: float,
    x_ref: float = 0.25,
) -> tuple[float, float, float]:  # fmt: skip
    """Skin-friction parts (CL, CD, CM about (x_ref, 0), nose-up > 0) of the wall faces
    between the nodes x_wall, y_wall (n + 1) with cf (n,) along the +i face tangents t_k:
    C_F = sum_k cf_k t_k |S_k| (c_ref = 1, q_inf = 1/2), as `solver.loads` for pressure."""
    dx, dy = np.diff(x_wall), np.diff(y_wall)
    fx, fy = cf * dx, cf * dy  # cf t |S| = cf (dx, dy)
    a = np.radians(alpha_deg)
    cd = float(np.sum(fx) * np.cos(a) + np.sum(fy) * np.sin(a))
    cl = float(-np.sum(fx) * np.sin(a) + np.sum(fy) * np.cos(a))
    xm = 0.5 * (x_wall[1:] + x_wall[:-1]) - x_ref
    ym = 0.5 * (y_wall[1:] + y_wall[:-1])
    cm = float(-np.sum(xm * fy - ym * fx))
    return cl, cd, cm


@njit(cache=True)
def wall_friction(w, grad, centre, mu_p, sj, wj, wall_coef, noslip):
    """Skin friction and y+ of every no-slip face (see `ViscousResidual.wall_friction`)."""
    ni = sj.shape[0]
    cf = np.full(ni, np.nan)
    yplus = np.full(ni, np.nan)
    for i in range(ni):
        if not noslip[i]:
            continue
        uw, vw, d0, ux, uy, vx, vy, _, _ = wall_face_gradients(
            w, grad, centre, sj, wj, wall_coef, i
        )
        mu = mu_p[i + NG, NG]
        ds = math.hypot(sj[i, 0, 0], sj[i, 0, 1])
        nx, ny = sj[i, 0, 0] / ds, sj[i, 0, 1] / ds
        fx, fy, _ = viscous_face_flux(uw, vw, ux, uy, vx, vy, 0.0, 0.0, mu, 0.0, nx, ny)
        tau_t = fx * ny - fy * nx  # tangent (ny, -nx) along +i
        cf[i] = 2.0 * tau_t
        rho = w[i + NG, NG, 0]
        yplus[i] = d0 * math.sqrt(abs(tau_t) / rho) * rho / mu
    return cf, yplus
