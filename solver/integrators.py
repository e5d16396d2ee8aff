"""Implicit pseudo-time stepping (LU-SGS) for steady runs and BDF2 / BDF1 dual time stepping.

Pseudo-time iteration for  V dq/dtau + R*(q) = 0  (R* = R for steady runs, the BDF2 residual
below for unsteady ones), one implicit Euler step linearised with the approximate flux Jacobian
of a face  dF/dq_c = 1/2 (A_c.S + r_f I),  r_f = (|u_n - v_g| + c) |S|  (face-averaged state):

    [V/dtau + b V/dt + 1/2 sum_f r_f] dq_c + sum_nb 1/2 (dF_nb - r_f dq_nb) = -R*_c

with dF_nb = f(q_nb + dq_nb, S_out) - f(q_nb, S_out) the exact change of the neighbour's ALE
flux through the common face (matrix-free). It is solved by one symmetric Gauss-Seidel pass
(LU-SGS, Yoon & Jameson, AIAA J. 26(9), 1988): a forward sweep over the lower neighbours
(i-1, j), (i, j-1), then a backward sweep over the upper ones. Both sweeps run over the
hyperplanes i + j = const, inside which cells are independent: the parallel variant uses prange
there and gives the same numbers as the serial one. The wake-cut partner (ni-1-i, 0) of a cell
is a lower neighbour on the upper wake and an upper one on the lower wake (it lies on an
earlier hyperplane of the respective sweep); far-field and wall faces enter only through R*.
Local pseudo-time steps dtau = CFL V / (1/2 sum_f r_f); the CFL number ramps geometrically
from cfl_start to cfl_max.

Dual time stepping (Jameson, AIAA 91-1596), BDF2 on a moving mesh:

    R*(q) = (3 V^{n+1} q - 4 V^n q^n + V^{n-1} q^{n-1}) / (2 dt) + R(q),        (b = 3/2)

or, with time_scheme "bdf1" (implicit Euler, first order: the paper's Fluent setting),

    R*(q) = (V^{n+1} q - V^n q^n) / dt + R(q),                                   (b = 1)

sub-iterated in pseudo time until the RMS of the density residual R*/V dropped by
`subiter_drop` orders below its first value, or `subiter_max` sub-iterations.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numba import njit, prange

from solver.errors import ConfigError, DivergenceError
from solver.fvgeometry import CUT, FvGeometry
from solver.residual import Residual
from solver.state import GM1, NG, NVAR_EULER

GAMMA = GM1 + 1.0
IMPLICIT_SCHEMES = ("line", "line-fast", "lusgs")
TIME_SCHEMES = ("bdf2", "bdf1")


@dataclass(frozen=True)
class PseudoTimeSettings:
    """Settings of the LU-SGS pseudo-time iteration (steady runs and dual-time sub-iterations).

    cfl_start, cfl_max, cfl_growth: CFL ramp cfl = min(cfl_max, cfl_start cfl_growth^n);
    max_iter, drop_orders: steady stop (iterations, orders of residual drop);
    first_order_iter: initial iterations with first-order reconstruction (steady only);
    subiter_max, subiter_drop: dual-time stop per physical step;
    omega: factor >= 1 on the spectral radius of the implicit operator;
    implicit: "line" (j-lines solved exactly), "line-fast" (the same, steady runs without the
    viscous radius in the density row), or "lusgs" (point LU-SGS), see `LuSgs`.
    """

    cfl_start: float = 5.0
    cfl_max: float = 200.0
    cfl_growth: float = 1.1
    max_iter: int = 3000
    drop_orders: float = 10.0
    first_order_iter: int = 0
    subiter_max: int = 30
    subiter_drop: float = 3.0
    omega: float = 1.0
    cfl_unsteady: float = 50.0
    implicit: str = "line"

    def __post_init__(self) -> None:
        for name in ("cfl_start", "cfl_max", "cfl_unsteady"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"{name}={getattr(self, name)!r} is not allowed: need > 0")
        if not self.cfl_growth >= 1.0:
            raise ConfigError(f"cfl_growth={self.cfl_growth!r} is not allowed: need >= 1")
        if self.implicit not in IMPLICIT_SCHEMES:
            raise ConfigError(
                f"implicit={self.implicit!r} is not known: choose one of {IMPLICIT_SCHEMES}"
            )
        if not self.omega >= 1.0:
            raise ConfigError(f"omega={self.omega!r} is not allowed: need >= 1")
        for name in ("max_iter", "subiter_max"):
            if not (isinstance(getattr(self, name), int) and getattr(self, name) >= 1):
                raise ConfigError(f"{name}={getattr(self, name)!r} is not allowed: need int >= 1")

    def cfl(self, iteration: int) -> float:
        """CFL number of steady iteration `iteration` (0-based)."""
        if self.cfl_growth == 1.0:
            return min(self.cfl_max, self.cfl_start)
        n_ramp = math.log(max(self.cfl_max / self.cfl_start, 1.0)) / math.log(self.cfl_growth)
        if iteration >= n_ramp:
            return self.cfl_max
        return self.cfl_start * self.cfl_growth**iteration


@njit(cache=True)
def _face_radius(w, ia, ja, ib, jb, sx, sy, wf, omega) -> float:
    """omega (|u_n - v_g| + c) |S| of the mean of padded cells a, b across a face."""
    u = 0.5 * (w[ia, ja, 1] + w[ib, jb, 1])
    v = 0.5 * (w[ia, ja, 2] + w[ib, jb, 2])
    c = 0.5 * (
        math.sqrt(GAMMA * w[ia, ja, 3] / w[ia, ja, 0])
        + math.sqrt(GAMMA * w[ib, jb, 3] / w[ib, jb, 0])
    )
    return omega * (abs(u * sx + v * sy - wf) + c * math.hypot(sx, sy))


@njit(cache=True)
def _spectral_radii(w, si, sj, wi, wj, omega, ri, rj) -> None:
    """r_f = omega (|u_n - v_g| + c) |S| with the mean of the two padded cell states."""
    ni, nj = ri.shape[0] - 1, rj.shape[1] - 1
    for i in range(ni + 1):
        for j in range(nj):
            ri[i, j] = _face_radius(
                w, i - 1 + NG, j + NG, i + NG, j + NG, si[i, j, 0], si[i, j, 1], wi[i, j], omega
            )
    for i in range(ni):
        for j in range(nj + 1):
            rj[i, j] = _face_radius(
                w, i + NG, j - 1 + NG, i + NG, j + NG, sj[i, j, 0], sj[i, j, 1], wj[i, j], omega
            )


@njit(cache=True)
def _offdiag(q, dq, i, j, inb, jnb, sx, sy, wf, r, r0, scale, out) -> None:
    """out[i, j] -= scale 1/2 (dF_nb - r dq_nb), dF_nb the change of the exact ALE flux of
    neighbour (inb, jnb) through the face of outward (from (i, j)) normal (sx, sy), grid flux
    wf, for its increment dq[inb, jnb]; the density row takes the radius r0 (the convective
    one: continuity has no viscous term), the others r."""
    rho0 = q[inb, jnb, 0]
    mx0 = q[inb, jnb, 1]
    my0 = q[inb, jnb, 2]
    e0 = q[inb, jnb, 3]
    rho1 = rho0 + dq[inb, jnb, 0]
    mx1 = mx0 + dq[inb, jnb, 1]
    my1 = my0 + dq[inb, jnb, 2]
    e1 = e0 + dq[inb, jnb, 3]
    un0 = (mx0 * sx + my0 * sy) / rho0  # scaled normal velocities u.S
    un1 = (mx1 * sx + my1 * sy) / rho1
    p0 = GM1 * (e0 - 0.5 * (mx0 * mx0 + my0 * my0) / rho0)
    p1 = GM1 * (e1 - 0.5 * (mx1 * mx1 + my1 * my1) / rho1)
    dp = p1 - p0
    h = 0.5 * scale
    out[i, j, 0] -= h * (rho1 * (un1 - wf) - rho0 * (un0 - wf) - r0 * dq[inb, jnb, 0])
    out[i, j, 1] -= h * (mx1 * (un1 - wf) - mx0 * (un0 - wf) + dp * sx - r * dq[inb, jnb, 1])
    out[i, j, 2] -= h * (my1 * (un1 - wf) - my0 * (un0 - wf) + dp * sy - r * dq[inb, jnb, 2])
    out[i, j, 3] -= h * (
        e1 * (un1 - wf) - e0 * (un0 - wf) + p1 * un1 - p0 * un0 - r * dq[inb, jnb, 3]
    )
    for k in range(NVAR_EULER, q.shape[2]):
        s0 = q[inb, jnb, k]
        s1 = s0 + dq[inb, jnb, k]
        out[i, j, k] -= h * (s1 * (un1 - wf) - s0 * (un0 - wf) - r * dq[inb, jnb, k])


@njit(cache=True)
def _forward_cell(q, res, dq, diag, si, sj, wi, wj, ri, rj, j0_kind, i, j) -> None:
    """Forward sweep at cell (i, j): lower neighbours (i-1, j), (i, j-1) and, for the upper
    wake-cut cells, their partner across the cut (earlier in the hyperplane order)."""
    ni = diag.shape[0]
    for k in range(q.shape[2]):
        dq[i, j, k] = -res[i, j, k]
    if i > 0:
        _offdiag(
            q, dq, i, j, i - 1, j,
            -si[i, j, 0], -si[i, j, 1], -wi[i, j], ri[i, j], ri[i, j], 1.0, dq,
        )  # fmt: skip
    if j > 0:
        _offdiag(
            q, dq, i, j, i, j - 1,
            -sj[i, j, 0], -sj[i, j, 1], -wj[i, j], rj[i, j], rj[i, j], 1.0, dq,
        )  # fmt: skip
    elif j0_kind[i] == CUT and 2 * i >= ni:
        s = sj[i, 0]
        _offdiag(q, dq, i, 0, ni - 1 - i, 0, -s[0], -s[1], -wj[i, 0], rj[i, 0], rj[i, 0], 1.0, dq)
    d = 1.0 / diag[i, j]
    for k in range(q.shape[2]):
        dq[i, j, k] *= d


@njit(cache=True)
def _backward_cell(q, dq, diag, si, sj, wi, wj, ri, rj, j0_kind, i, j) -> None:
    """Backward sweep at cell (i, j): upper neighbours (i+1, j), (i, j+1) and, for the lower
    wake-cut cells, their partner across the cut."""
    ni, nj = diag.shape
    d = 1.0 / diag[i, j]
    if j == 0 and j0_kind[i] == CUT and 2 * i < ni:
        s = sj[i, 0]
        _offdiag(q, dq, i, 0, ni - 1 - i, 0, -s[0], -s[1], -wj[i, 0], rj[i, 0], rj[i, 0], d, dq)
    if i < ni - 1:
        s = si[i + 1, j]
        _offdiag(q, dq, i, j, i + 1, j, s[0], s[1], wi[i + 1, j], ri[i + 1, j], ri[i + 1, j], d, dq)
    if j < nj - 1:
        s = sj[i, j + 1]
        _offdiag(q, dq, i, j, i, j + 1, s[0], s[1], wj[i, j + 1], rj[i, j + 1], rj[i, j + 1], d, dq)


@njit(cache=True)
def lusgs_serial(q, res, dq, diag, si, sj, wi, wj, ri, rj, j0_kind) -> None:
    """dq from one LU-SGS pass (module docstring), hyperplane order, one thread."""
    ni, nj = diag.shape
    for s in range(ni + nj - 1):
        for i in range(max(0, s - nj + 1), min(ni, s + 1)):
            _forward_cell(q, res, dq, diag, si, sj, wi, wj, ri, rj, j0_kind, i, s - i)
    for s in range(ni + nj - 2, -1, -1):
        for i in range(max(0, s - nj + 1), min(ni, s + 1)):
            _backward_cell(q, dq, diag, si, sj, wi, wj, ri, rj, j0_kind, i, s - i)


@njit(cache=True, parallel=True)
def lusgs_parallel(q, res, dq, diag, si, sj, wi, wj, ri, rj, j0_kind) -> None:
    """dq from one LU-SGS pass; the cells of each hyperplane are spread over threads."""
    ni, nj = diag.shape
    for s in range(ni + nj - 1):
        lo = max(0, s - nj + 1)
        for m in prange(min(ni, s + 1) - lo):
            i = np.int64(m) + lo
            _forward_cell(q, res, dq, diag, si, sj, wi, wj, ri, rj, j0_kind, i, s - i)
    for s in range(ni + nj - 2, -1, -1):
        lo = max(0, s - nj + 1)
        for m in prange(min(ni, s + 1) - lo):
            i = np.int64(m) + lo
            _backward_cell(q, dq, diag, si, sj, wi, wj, ri, rj, j0_kind, i, s - i)


@njit(cache=True)
def _jacobian_block(q, i, j, sx, sy, wf, r, r0, out) -> None:
    """out = 1/2 (A(q_ij) - diag(r0, r, .., r)), A = d(f.S - w q)/dq the ALE flux Jacobian of
    cell (i, j) through the scaled normal (sx, sy) with grid flux wf (Euler rows, then passive
    scalars); r0 is the density row's radius (`_offdiag`)."""
    n = q.shape[2]
    rho = q[i, j, 0]
    u = q[i, j, 1] / rho
    v = q[i, j, 2] / rho
    e = q[i, j, 3]
    p = GM1 * (e - 0.5 * rho * (u * u + v * v))
    h = (e + p) / rho
    un = u * sx + v * sy
    phi2 = 0.5 * GM1 * (u * u + v * v)
    for a in range(n):
        for b in range(n):
            out[a, b] = 0.0
    out[0, 1] = sx
    out[0, 2] = sy
    out[1, 0] = phi2 * sx - u * un
    out[1, 1] = un + u * sx - GM1 * u * sx
    out[1, 2] = u * sy - GM1 * v * sx
    out[1, 3] = GM1 * sx
    out[2, 0] = phi2 * sy - v * un
    out[2, 1] = v * sx - GM1 * u * sy
    out[2, 2] = un + v * sy - GM1 * v * sy
    out[2, 3] = GM1 * sy
    out[3, 0] = (phi2 - h) * un
    out[3, 1] = h * sx - GM1 * u * un
    out[3, 2] = h * sy - GM1 * v * un
    out[3, 3] = GAMMA * un
    for k in range(NVAR_EULER, n):
        phi = q[i, j, k] / rho
        out[k, 0] = -phi * un
        out[k, 1] = phi * sx
        out[k, 2] = phi * sy
        out[k, k] = un
    for a in range(n):
        out[a, a] -= wf + (r0 if a == 0 else r)
        for b in range(n):
            out[a, b] *= 0.5


@njit(cache=True)
def _invert(m, out, work) -> None:
    """out = m^-1 by Gauss-Jordan elimination with partial pivoting (work: n x 2n)."""
    n = m.shape[0]
    for a in range(n):
        for b in range(n):
            work[a, b] = m[a, b]
            work[a, n + b] = 1.0 if a == b else 0.0
    for c in range(n):
        piv = c
        for a in range(c + 1, n):
            if abs(work[a, c]) > abs(work[piv, c]):
                piv = a
        if piv != c:
            for b in range(2 * n):
                work[c, b], work[piv, b] = work[piv, b], work[c, b]
        inv = 1.0 / work[c, c]
        for b in range(2 * n):
            work[c, b] *= inv
        for a in range(n):
            if a != c:
                f = work[a, c]
                if f != 0.0:
                    for b in range(2 * n):
                        work[a, b] -= f * work[c, b]
    for a in range(n):
        for b in range(n):
            out[a, b] = work[a, n + b]


@njit(cache=True)
def _line_length(ib, nj) -> int:
    """Cells on the implicit line of column ia alone (ib < 0) or of the wake-cut pair."""
    return nj if ib < 0 else 2 * nj


@njit(cache=True)
def _line_cell(ia, ib, nj, m) -> tuple[int, int]:
    """(i, j) of cell m on the line: column ia bottom-up (ib < 0), or the wake-cut pair
    ia (lower wake, from the outer boundary down to the cut) then ib (upper wake, upwards)."""
    if ib < 0:
        return ia, m
    if m < nj:
        return ia, nj - 1 - m
    return ib, m - nj


@njit(cache=True)
def _line_link(ia, ib, nj, m) -> tuple[int, int, float]:
    """(i, j, sign) of the face from line cell m to m + 1: its sj/wj/rj index and the sign
    that makes the normal point outward from m."""
    if ib < 0:
        return ia, m + 1, 1.0
    if m < nj:  # down column ia; m = nj - 1 crosses the cut (face j = 0 of ia)
        return ia, nj - 1 - m, -1.0
    return ib, m - nj + 1, 1.0


@njit(cache=True)
def _add_density_column(q, i, j, coef, out) -> None:
    """out[a, 0] -= coef phi_a for the rows a >= 1, phi = (u, v, E / rho, nu~) of cell (i, j):
    with the identity already in those rows this makes coef P, P = rho d(phi)/dq, the
    structure of the viscous (diffusion of phi) Jacobian."""
    rho = q[i, j, 0]
    for a in range(1, q.shape[2]):
        out[a, 0] -= coef * q[i, j, a] / rho


@njit(cache=True)
def _factor_line(
    q, diag, diag0, lamv, sj, wj, rj, rj0, ia, ib, lower, minv, cprime, mat, upper, work
) -> None:
    """Block-Thomas factors of an implicit line (`_line_cell`): T = tridiag(L_m, D_m, U_m)
    with D_m = diag(diag0, diag, .., diag) + lamv (P_m - I'), L_m = 1/2 (A_{m-1}(-S) - R_c
    - r_v P_{m-1}), U_m = 1/2 (A_{m+1}(S) - R_c - r_v P_{m+1}), through the faces to the line
    neighbours (S outward from m; r_c, r_v the convective and viscous radii of the face, R_c =
    r_c I; P = rho d(u, v, E/rho, nu~)/dq in the rows >= 1, `_add_density_column`; I' the
    identity of those rows); M_m = D_m - L_m C'_{m-1}, minv_m = M_m^-1, C'_m = M_m^-1 U_m.
    Factors are stored at the cells' (i, j). The density row carries no viscous radius
    (`LuSgs.update`); the viscous terms keep their dependence on rho through P."""
    nj = diag.shape[1]
    n = q.shape[2]
    length = _line_length(ib, nj)
    pi, pj = -1, -1
    for m in range(length):
        i, j = _line_cell(ia, ib, nj, m)
        for a in range(n):
            for b in range(n):
                mat[a, b] = 0.0
            mat[a, a] = diag[i, j]
        mat[0, 0] = diag0[i, j]
        _add_density_column(q, i, j, lamv[i, j], mat)
        if m > 0:
            fi, fj, sg = _line_link(ia, ib, nj, m - 1)
            sx, sy, wf = -sg * sj[fi, fj, 0], -sg * sj[fi, fj, 1], -sg * wj[fi, fj]
            _jacobian_block(q, pi, pj, sx, sy, wf, rj[fi, fj], rj0[fi, fj], lower[i, j])
            _add_density_column(q, pi, pj, -0.5 * (rj[fi, fj] - rj0[fi, fj]), lower[i, j])
            for a in range(n):
                for b in range(n):
                    acc = 0.0
                    for c in range(n):
                        acc += lower[i, j, a, c] * cprime[pi, pj, c, b]
                    mat[a, b] -= acc
        _invert(mat, minv[i, j], work)
        if m < length - 1:
            ni_, nj_ = _line_cell(ia, ib, nj, m + 1)
            fi, fj, sg = _line_link(ia, ib, nj, m)
            sx, sy, wf = sg * sj[fi, fj, 0], sg * sj[fi, fj, 1], sg * wj[fi, fj]
            _jacobian_block(q, ni_, nj_, sx, sy, wf, rj[fi, fj], rj0[fi, fj], upper)
            _add_density_column(q, ni_, nj_, -0.5 * (rj[fi, fj] - rj0[fi, fj]), upper)
            for a in range(n):
                for b in range(n):
                    acc = 0.0
                    for c in range(n):
                        acc += minv[i, j, a, c] * upper[c, b]
                    cprime[i, j, a, b] = acc
        else:
            for a in range(n):
                for b in range(n):
                    cprime[i, j, a, b] = 0.0
        pi, pj = i, j


@njit(cache=True)
def _solve_line(ia, ib, rhs, lower, minv, cprime, x, tmp) -> None:
    """x = T^-1 rhs on the line of `_factor_line` (forward elimination, back substitution)."""
    nj = rhs.shape[1]
    n = rhs.shape[2]
    length = _line_length(ib, nj)
    pi, pj = -1, -1
    for m in range(length):
        i, j = _line_cell(ia, ib, nj, m)
        for a in range(n):
            acc = rhs[i, j, a]
            if m > 0:
                for c in range(n):
                    acc -= lower[i, j, a, c] * x[pi, pj, c]
            tmp[a] = acc
        for a in range(n):
            acc = 0.0
            for c in range(n):
                acc += minv[i, j, a, c] * tmp[c]
            x[i, j, a] = acc
        pi, pj = i, j
    for m in range(length - 2, -1, -1):
        i, j = _line_cell(ia, ib, nj, m)
        ui, uj = _line_cell(ia, ib, nj, m + 1)
        for a in range(n):
            acc = 0.0
            for c in range(n):
                acc += cprime[i, j, a, c] * x[ui, uj, c]
            x[i, j, a] -= acc


@njit(cache=True)
def _i_coupling(q, dq, si, wi, ri, ri0, i, inb, rhs) -> None:
    """rhs[i, :] -= 1/2 (dF - r dq) of column inb's increment across the i-faces."""
    f = i if inb == i - 1 else i + 1
    sg = -1.0 if inb == i - 1 else 1.0
    for j in range(rhs.shape[1]):
        _offdiag(
            q, dq, i, j, inb, j, sg * si[f, j, 0], sg * si[f, j, 1], sg * wi[f, j], ri[f, j],
            ri0[f, j], 1.0, rhs,
        )  # fmt: skip


@njit(cache=True)
def _line_unit(u, n_pair, ni) -> tuple[int, int]:
    """Line u of the sweep order: the wake-cut pairs (u, ni-1-u) first, then the single
    columns n_pair .. ni-1-n_pair."""
    if u < n_pair:
        return u, ni - 1 - u
    return u, -1


@njit(cache=True)
def line_lusgs(
    q, res, dq, diag, diag0, lamv, si, sj, wi, wj, ri, rj, ri0, rj0, j0_kind, ws
) -> None:
    """dq from one symmetric line Gauss-Seidel pass. Lines are the wall-normal j-lines; the
    two columns on either side of the wake cut form one line through the cut (their thin
    cut cells are coupled mostly across it), so there are n_pair pair lines and the columns
    between them. Each line's block-tridiagonal T is solved exactly, the i-coupling is swept
    forward then backward over the lines in that order, with the neighbours visited
    before (forward) or after (backward): T dq* = -R - L(dq*), then dq = dq* - T^-1 U(dq)."""
    ni, nj = diag.shape
    n = q.shape[2]
    rhs, lower, minv, cprime, mat, upper, work, tmp, delta = ws
    n_pair = 0
    while n_pair < ni // 2 and j0_kind[n_pair] == CUT:
        n_pair += 1
    n_units = ni - n_pair
    for u in range(n_units):
        ia, ib = _line_unit(u, n_pair, ni)
        _factor_line(
            q, diag, diag0, lamv, sj, wj, rj, rj0, ia, ib, lower, minv, cprime, mat, upper,
            work,
        )  # fmt: skip
        for col in (ia, ib):
            if col < 0:
                continue
            for j in range(nj):
                for k in range(n):
                    rhs[col, j, k] = -res[col, j, k]
        if ia > 0:  # the previous line
            _i_coupling(q, dq, si, wi, ri, ri0, ia, ia - 1, rhs)
        if ib >= 0 and ib < ni - 1:  # the previous pair's upper-wake column
            _i_coupling(q, dq, si, wi, ri, ri0, ib, ib + 1, rhs)
        elif ib < 0 and ia == ni - 1 - n_pair and ia < ni - 1:  # the upper-wake column, done
            _i_coupling(q, dq, si, wi, ri, ri0, ia, ia + 1, rhs)
        _solve_line(ia, ib, rhs, lower, minv, cprime, dq, tmp)
    for u in range(n_units - 1, -1, -1):
        ia, ib = _line_unit(u, n_pair, ni)
        for col in (ia, ib):
            if col < 0:
                continue
            for j in range(nj):
                for k in range(n):
                    rhs[col, j, k] = 0.0
        if ib >= 0:  # pair: neighbours of the next line
            _i_coupling(q, dq, si, wi, ri, ri0, ia, ia + 1, rhs)
            _i_coupling(q, dq, si, wi, ri, ri0, ib, ib - 1, rhs)
        elif ia < ni - 1 - n_pair:
            _i_coupling(q, dq, si, wi, ri, ri0, ia, ia + 1, rhs)
        _solve_line(ia, ib, rhs, lower, minv, cprime, delta, tmp)
        for col in (ia, ib):
            if col < 0:
                continue
            for j in range(nj):
                for k in range(n):
                    dq[col, j, k] += delta[col, j, k]


@njit(cache=True)
def _diagonal(vol, ri, rj, cfl, vol_dt, diag) -> None:
    """diag = (1 + 1/CFL) 1/2 sum_f r_f + vol_dt (V/dtau with dtau = CFL V / (1/2 sum r_f))."""
    ni, nj = diag.shape
    for i in range(ni):
        for j in range(nj):
            lam = 0.5 * (ri[i, j] + ri[i + 1, j] + rj[i, j] + rj[i, j + 1])
            diag[i, j] = (1.0 + 1.0 / cfl) * lam + vol_dt[i, j]


@njit(cache=True)
def apply_update(q, dq) -> int:
    """q += dq cell by cell; where that would leave density or pressure below 20 % of the old
    value the increment is halved (up to 10 times). Returns the number of such cells."""
    ni, nj, nvar = q.shape
    n_damped = 0
    for i in range(ni):
        for j in range(nj):
            f = 1.0
            for _ in range(10):
                r = q[i, j, 0] + f * dq[i, j, 0]
                mx = q[i, j, 1] + f * dq[i, j, 1]
                my = q[i, j, 2] + f * dq[i, j, 2]
                e = q[i, j, 3] + f * dq[i, j, 3]
                p_old = GM1 * (q[i, j, 3] - 0.5 * (q[i, j, 1] ** 2 + q[i, j, 2] ** 2) / q[i, j, 0])
                p = GM1 * (e - 0.5 * (mx * mx + my * my) / r) if r > 0.0 else -1.0
                if r > 0.2 * q[i, j, 0] and p > 0.2 * p_old:
                    break
                f *= 0.5
            if f < 1.0:
                n_damped += 1
            for k in range(nvar):
                q[i, j, k] += f * dq[i, j, k]
    return n_damped


@njit(cache=True)
def density_rms(res, vol) -> float:
    """RMS over cells of the density residual per volume, sqrt(mean((R_rho / V)^2))."""
    ni, nj = vol.shape
    s = 0.0
    for i in range(ni):
        for j in range(nj):
            r = res[i, j, 0] / vol[i, j]
            s += r * r
    return math.sqrt(s / (ni * nj))


class ImplicitTerms(Protocol):
    """Implicit terms a residual adds beyond the Euler fluxes (`Residual.implicit_terms`;
    e.g. `solver.viscous.ViscousResidual`): extra spectral radii per face (in the diagonal and
    the neighbour terms) and a per-cell scaling of the increment (point-implicit sources)."""

    def add_spectral_radii(self, geo: FvGeometry, ri: np.ndarray, rj: np.ndarray) -> None: ...

    def scale_increment(self, dq: np.ndarray, diag: np.ndarray) -> None: ...


class LuSgs:
    """Workspace and one implicit pseudo-time update of q for a residual already in `res`.

    scheme "lusgs": point LU-SGS (module docstring); "line": the wall-normal j-lines solved
    exactly (block-tridiagonal, exact flux Jacobians; the two columns beside the wake cut as
    one line through it) inside a symmetric sweep over the lines (`line_lusgs`), robust on the
    high-aspect-ratio cells at the wall and along the wake cut (serial only). "line-fast":
    the line scheme whose steady updates keep the viscous radii out of the density row
    (`update`): on the coarse RANS grids 7.2 instead of 5.7 orders (RAE 2822, 12000
    iterations), but on the medium grids the residual climbs again after ~4.6 orders; dual time
    always uses the "line" operator.
    """

    def __init__(
        self, shape: tuple[int, int], nvar: int, *, omega: float, parallel: bool,
        scheme: str = "line",
    ) -> None:  # fmt: skip
        if scheme not in IMPLICIT_SCHEMES:
            raise ConfigError(
                f"implicit scheme {scheme!r} is not known: choose one of {IMPLICIT_SCHEMES}"
            )
        ni, nj = shape
        self.dq = np.zeros((ni, nj, nvar))
        self.diag = np.zeros((ni, nj))
        self.ri = np.zeros((ni + 1, nj))
        self.rj = np.zeros((ni, nj + 1))
        self.diag0 = np.zeros((ni, nj))  # line scheme: density row, convective radii only
        self.ri0 = np.zeros((ni + 1, nj))
        self.rj0 = np.zeros((ni, nj + 1))
        self.lamv = np.zeros((ni, nj))  # line scheme: 1/2 sum of the viscous radii per cell
        self._no_lamv = np.zeros((ni, nj))  # the robust operator's: no separate viscous part
        self.omega = omega
        self.line = scheme in ("line", "line-fast")
        self.fast = scheme == "line-fast"
        self._sweep = lusgs_parallel if parallel else lusgs_serial
        if self.line:
            self._ws = (
                np.zeros((ni, nj, nvar)),  # rhs
                np.zeros((ni, nj, nvar, nvar)),  # lower blocks
                np.zeros((ni, nj, nvar, nvar)),  # inverse pivots
                np.zeros((ni, nj, nvar, nvar)),  # C'
                np.zeros((nvar, nvar)),
                np.zeros((nvar, nvar)),
                np.zeros((nvar, 2 * nvar)),
                np.zeros(nvar),
                np.zeros((ni, nj, nvar)),  # backward correction
            )

    def update(
        self, q: np.ndarray, res: np.ndarray, w: np.ndarray, geo: FvGeometry, cfl: float,
        vol_dt: np.ndarray, terms: ImplicitTerms | None = None, *, robust: bool = False,
    ) -> int:  # fmt: skip
        """q <- q + dq for the current residual `res` and padded primitives `w` (from the same
        residual evaluation); vol_dt is the physical-time diagonal b V / dt (zeros if steady);
        `terms`: the residual's extra implicit terms (viscous radii, point-implicit sources).
        Returns the number of cells whose increment was damped.

        "line-fast" keeps the viscous radii out of the density row (diag0, ri0, rj0) unless
        `robust`: continuity has no viscous term, and on the thin wall and wake-cut cells, where
        the viscous radius exceeds the convective one 100-1000 fold, that row's increments are
        damped as much; the viscous rows then keep their rho dependence (`_factor_line`). The
        dual-time sub-iterations pass robust=True: with the fast operator, free-aileron RANS
        runs at 15-25 deg let nu~ run away in the wake."""
        _spectral_radii(w, geo.si, geo.sj, geo.wi, geo.wj, self.omega, self.ri, self.rj)
        fast = self.fast and not robust
        if fast:
            self.ri0[...] = self.ri
            self.rj0[...] = self.rj
            _diagonal(geo.vol, self.ri0, self.rj0, cfl, vol_dt, self.diag0)
        if terms is not None:
            terms.add_spectral_radii(geo, self.ri, self.rj)
        _diagonal(geo.vol, self.ri, self.rj, cfl, vol_dt, self.diag)
        if self.line:
            if fast:
                np.subtract(self.diag, self.diag0, out=self.lamv)
                self.lamv *= 1.0 / (1.0 + 1.0 / cfl)
                diag0, lamv, ri0, rj0 = self.diag0, self.lamv, self.ri0, self.rj0
            else:  # the density row like the others
                diag0, lamv, ri0, rj0 = self.diag, self._no_lamv, self.ri, self.rj
            line_lusgs(
                q, res, self.dq, self.diag, diag0, lamv, geo.si, geo.sj, geo.wi, geo.wj,
                self.ri, self.rj, ri0, rj0, geo.j0_kind, self._ws,
            )  # fmt: skip
        else:
            self._sweep(
                q, res, self.dq, self.diag, geo.si, geo.sj, geo.wi, geo.wj, self.ri, self.rj,
                geo.j0_kind,
            )  # fmt: skip
        if terms is not None:
            terms.scale_increment(self.dq, self.diag)
        return apply_update(q, self.dq)


SCALAR_LIMIT = 1.0  # |passive scalar| per unit density beyond this is a run-away (SA: nu~ = U c)


def check_state(q: np.ndarray, where: str) -> None:
    """Raise DivergenceError if q holds NaN/inf, non-positive density or pressure, or a passive
    scalar per density (the SA nu~, nondimensional: of order 1e-3 in a wake at Re 2e7) beyond
    SCALAR_LIMIT in magnitude, a run-away of the turbulence model that leaves rho, p finite."""
    rho = q[..., 0]
    p = GM1 * (q[..., 3] - 0.5 * (q[..., 1] ** 2 + q[..., 2] ** 2) / rho)
    if not (np.all(np.isfinite(q)) and rho.min() > 0.0 and p.min() > 0.0):
        bad = np.argwhere(~np.isfinite(rho) | ~(rho > 0) | ~np.isfinite(p) | ~(p > 0))
        cell = tuple(int(v) for v in bad[0]) if bad.size else ("?",)
        raise DivergenceError(
            f"the flow diverged at {where}: NaN or non-positive density/pressure in cell {cell}"
        )
    if q.shape[2] > NVAR_EULER:
        scalar = np.abs(q[..., NVAR_EULER:]).max(axis=2) / rho
        if scalar.max() > SCALAR_LIMIT:
            cell = tuple(int(v) for v in np.unravel_index(np.argmax(scalar), scalar.shape))
            raise DivergenceError(
                f"the turbulence model ran away at {where}: |nu~| = {scalar.max():.3g} (limit "
                f"{SCALAR_LIMIT:g} U_inf c_ref) in cell {cell}"
            )


@dataclass
class SteadyResult:
    """Iterations done, the residual history (density RMS) and its drop in orders."""

    iterations: int
    history: list[float] = field(default_factory=list)

    @property
    def drop_orders(self) -> float:
        """log10(first / last residual)."""
        if len(self.history) < 2 or self.history[-1] <= 0.0:
            return 0.0
        return math.log10(self.history[0] / self.history[-1])


def solve_steady(
    q: np.ndarray,
    geo: FvGeometry,
    op: Residual,
    settings: PseudoTimeSettings,
    *,
    parallel: bool = False,
    callback: Callable[[int, float], None] | None = None,
    before_iteration: Callable[[int], None] | None = None,
) -> SteadyResult:
    """Iterate q in place to a steady state of R(q) = 0 by LU-SGS with local time steps.

    Stops at `settings.drop_orders` orders of density-residual drop or `settings.max_iter`
    iterations; `before_iteration(iteration)` is called before each residual evaluation (e.g.
    to update the far-field vortex), `callback(iteration, residual)` after it. Raises
    DivergenceError (q is then the last state before the failing update is not kept: the
    caller's copy is needed to save it).
    """
    solver = LuSgs(
        geo.shape, q.shape[2], omega=settings.omega, parallel=parallel, scheme=settings.implicit
    )
    zero = np.zeros(geo.shape)

    def update(current: Residual, res: np.ndarray, it: int) -> None:
        solver.update(q, res, current.w, geo, settings.cfl(it), zero, current.implicit_terms)

    return pseudo_time_loop(
        q, geo, op, settings, update,
        messages=("the steady iteration diverged at iteration {it}", "steady iteration {it}"),
        callback=callback, before_iteration=before_iteration,
    )  # fmt: skip


def pseudo_time_loop(
    q: np.ndarray,
    geo: FvGeometry,
    op: Residual,
    settings: PseudoTimeSettings,
    update: Callable[[Residual, np.ndarray, int], None],
    *,
    messages: tuple[str, str],
    callback: Callable[[int, float], None] | None = None,
    before_iteration: Callable[[int], None] | None = None,
) -> SteadyResult:
    """The steady iteration shared by the single-grid and the multigrid solvers: residual of
    `op` (first-order fluxes for the first `settings.first_order_iter` iterations), its density
    RMS into the history, the stop at `settings.drop_orders` orders or `settings.max_iter`,
    then ``update(residual operator, residual, iteration)`` moves q in place (an LU-SGS step,
    a multigrid cycle). ``messages``: the divergence message and the state-check label of
    iteration ``{it}``."""
    diverged, label = messages
    res = np.zeros_like(q)
    first_order = Residual(
        geo.shape, op.far, nvar=q.shape[2], limiter="first_order", entropy_fix=op.fix,
        parallel=op.parallel,
    )  # fmt: skip
    result = SteadyResult(iterations=0)
    for it in range(settings.max_iter):
        current = first_order if it < settings.first_order_iter else op
        if before_iteration is not None:
            before_iteration(it)
        current(q, geo, res)
        norm = density_rms(res, geo.vol)
        if not math.isfinite(norm):
            raise DivergenceError(diverged.format(it=it) + ": residual NaN")
        result.history.append(norm)
        result.iterations = it
        if callback is not None:
            callback(it, norm)
        if norm <= result.history[0] * 10.0 ** (-settings.drop_orders) or norm == 0.0:
            break
        update(current, res, it)
        check_state(q, label.format(it=it))
    return result


@njit(cache=True)
def _add_bdf2(res, q, vol, vq_n, vq_nm1, dt) -> None:
    """res += (3 V^{n+1} q - 4 (V q)^n + (V q)^{n-1}) / (2 dt)."""
    ni, nj, nvar = q.shape
    c = 0.5 / dt
    for i in range(ni):
        for j in range(nj):
            v3 = 3.0 * vol[i, j]
            for k in range(nvar):
                res[i, j, k] += c * (v3 * q[i, j, k] - 4.0 * vq_n[i, j, k] + vq_nm1[i, j, k])


@njit(cache=True)
def _add_bdf1(res, q, vol, vq_n, dt) -> None:
    """res += (V^{n+1} q - (V q)^n) / dt."""
    ni, nj, nvar = q.shape
    c = 1.0 / dt
    for i in range(ni):
        for j in range(nj):
            for k in range(nvar):
                res[i, j, k] += c * (vol[i, j] * q[i, j, k] - vq_n[i, j, k])


def check_time_scheme(scheme: str) -> str:
    """`scheme` if it is one of TIME_SCHEMES, else a ConfigError naming it."""
    if scheme not in TIME_SCHEMES:
        raise ConfigError(
            f"time_scheme={scheme!r} is not known: choose one of {', '.join(TIME_SCHEMES)}"
        )
    return scheme


@dataclass(frozen=True)
class StepInfo:
    """Sub-iterations of one physical step and the density-residual drop they reached."""

    subiterations: int
    drop_orders: float


class DualTime:
    """BDF2 (or BDF1) dual time stepping (module docstring) with a static past at construction.

    Parameters
    ----------
    q, vol : the state and cell volumes at the start (t^n = t^{n-1}).
    settings : sub-iteration stop and pseudo-time CFL (`cfl_unsteady`).
    scheme : "bdf2" or "bdf1" (`TIME_SCHEMES`).
    """

    def __init__(
        self, q: np.ndarray, vol: np.ndarray, settings: PseudoTimeSettings, *, parallel: bool,
        scheme: str = "bdf2",
    ) -> None:  # fmt: skip
        self.scheme = check_time_scheme(scheme)
        self.lead = 1.5 if scheme == "bdf2" else 1.0  # b: d(V q)^{n+1} coefficient times dt
        self.settings = settings
        self.vq_n = vol[..., None] * q
        self.vq_nm1 = self.vq_n.copy()
        self.res = np.zeros_like(q)
        self.vol_dt = np.zeros(vol.shape)
        self.lusgs = LuSgs(
            vol.shape, q.shape[2], omega=settings.omega, parallel=parallel,
            scheme=settings.implicit,
        )  # fmt: skip

    def step(
        self,
        q: np.ndarray,
        geo: FvGeometry,
        op: Residual,
        dt: float,
        before_subiteration: Callable[[int], None] | None = None,
        cfl_scale: float = 1.0,
    ) -> StepInfo:
        """Sub-iterate q (in place) to the state at t^{n+1} on geometry geo (metrics and grid
        fluxes of t^{n+1}); `before_subiteration(k)` may move the grid (strong coupling);
        the pseudo-time CFL is cfl_unsteady * cfl_scale. "line-fast" takes the "line" operator
        here (`LuSgs.update`): with its own, free-aileron RANS runs at 15-25 deg let the SA
        variable run away (|nu~| ~ 1e70) in the separated wake."""
        s = self.settings
        norm0 = norm = 0.0
        k = 0
        for k in range(s.subiter_max + 1):
            if before_subiteration is not None:
                before_subiteration(k)
            op(q, geo, self.res)
            if self.scheme == "bdf2":
                _add_bdf2(self.res, q, geo.vol, self.vq_n, self.vq_nm1, dt)
            else:
                _add_bdf1(self.res, q, geo.vol, self.vq_n, dt)
            norm = density_rms(self.res, geo.vol)
            if not math.isfinite(norm):
                raise DivergenceError(f"the flow diverged in sub-iteration {k}: residual NaN")
            if k == 0:
                norm0 = norm
            if k == s.subiter_max or norm <= norm0 * 10.0 ** (-s.subiter_drop) or norm == 0.0:
                break
            self.vol_dt[...] = self.lead * geo.vol / dt
            self.lusgs.update(
                q, self.res, op.w, geo, s.cfl_unsteady * cfl_scale, self.vol_dt,
                op.implicit_terms, robust=True,
            )  # fmt: skip
            check_state(q, f"sub-iteration {k}")
        drop = math.log10(norm0 / norm) if norm > 0.0 and norm0 > 0.0 else float("inf")
        return StepInfo(subiterations=k, drop_orders=drop)

    def accept(self, q: np.ndarray, vol: np.ndarray) -> None:
        """Shift the time levels after a completed step: (V q)^{n-1} <- (V q)^n <- V q."""
        self.vq_nm1[...] = self.vq_n
        self.vq_n[...] = vol[..., None] * q

    def get_state(self) -> dict[str, np.ndarray]:
        """Copies of the time-level history."""
        return {"vq_n": self.vq_n.copy(), "vq_nm1": self.vq_nm1.copy()}

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore a `get_state` copy."""
        self.vq_n[...] = state["vq_n"]
        self.vq_nm1[...] = state["vq_nm1"]
