"""Full-approximation-storage (FAS) multigrid on the structured C-grid's own coarsening.

Levels (Jameson 1983, "Solution of the Euler equations for two dimensional transonic flow by
a multigrid method", Appl. Math. Comput. 13): level l + 1 keeps every other grid line of level
l, its nodes are x[::2, ::2], so coarse cell (I, J) is the union of the fine cells
(2I + a, 2J + b), a, b in {0, 1}. A level can be coarsened while ni and nj are even, the
coarse nj is >= 2 and every coarse j = 0 face covers two fine faces of one kind (the wall and
the wake cut end at even i: n_wake even). The wake-cut node coincidence (i, 0) = (ni - i, 0)
holds for the even i, so coarse cell (I, 0) neighbours (ni/2 - 1 - I, 0) across the cut as on
the fine level. Coarse metrics come from the coarse nodes (`FvGeometry.from_nodes`: face
normals, wall extrapolation weights, far-field face points); a coarse face normal is then the
sum of its two fine face normals. Coarse volumes are the sums of the four fine volumes (the
agglomerated cell, which differs from the shoelace area of the coarse quadrilateral by the
curvature of its edges), so that the moving-mesh GCL of the fine level carries over.

Transfer operators (cell-centred):

    state       q_{l+1} = sum_c V_c q_c / sum_c V_c            (volume weighted, conservative)
    residual    I R_{l+1} = sum_c R_c                         (R integrated over the cell)
    correction  dq_c = 9/16 d_{IJ} + 3/16 d_{I'J} + 3/16 d_{IJ'} + 1/16 d_{I'J'}
                (bilinear in index space, d = q_{l+1} - q_{l+1}^0 the coarse correction,
                I' / J' the coarse neighbour on the fine cell's side; across the wake cut the
                partner cell, at the far-field ends and the wall the cell itself)

FAS forcing (Brandt 1977; Jameson 1983, eq. 3.5): the coarse problem is

    R_{l+1}(q_{l+1}) + s_{l+1} q_{l+1} + P_{l+1} = 0,
    P_{l+1} = I [R_l(q_l) + s_l q_l + P_l] - [R_{l+1}(q_{l+1}^0) + s_{l+1} q_{l+1}^0]

with q_{l+1}^0 the restricted state, P_0 = 0 for steady runs (s = 0) and, for the dual-time
pseudo-time problem (Jameson 1991, AIAA 91-1596), s_l = 3 V_l / (2 dt) on every level and
P_0 = (-4 (V q)^n + (V q)^{n-1}) / (2 dt) the BDF2 history: the restriction carries it to
the coarse levels. At a solution of the fine problem the coarse problem is solved by
q_{l+1}^0 and the correction vanishes (the FAS fixed point).

The smoother on every level is one implicit pseudo-time step of LU-SGS (Yoon & Jameson 1988)
on the level's residual with forcing: `WallBlockLuSgs` (default, smoother "wall-block": the
sweeps of `solver.integrators.lusgs_serial` with a 4 x 4 diagonal block in the wall cells that
carries the wall face's own Jacobian, `wall_blocks`) or the unchanged
`solver.integrators.LuSgs` (smoother "lusgs"); the coarse levels use first-order
upwind fluxes (limiter "first_order"), as Mavriplis (1988, AIAA J. 26(7)) does for robustness,
and far-field states of their own points with the fine level's vortex circulation. The cycle
(Jameson 1983; Jameson 1986, "Multigrid algorithms for compressible flow calculations"):

    cycle(l): pre_smooth smoothing steps on level l; restrict state and residual; form
              P_{l+1}; cycle(l + 1) once (V) or twice (W); q_l += prolongation of the
              correction; post_smooth smoothing steps (0: Jameson's saw-tooth cycle)

with coarsest_smooth steps on the coarsest level. The increments of prolongation and
smoothing are applied with the positivity damping of `solver.integrators.apply_update`.

Measured (issue 16; benchmarks/results/bench_steady_multigrid.json): the transfer operators
and the FAS fixed point hold to round-off; on a far-field box grid 2-level V cycles reach 6
orders in 154 cycles where single-grid LU-SGS takes 437 iterations (a cycle costs about two).
On the airfoil C-grids (NACA 0012 Euler M 0.8, alpha 1.25, medium grid, 4 levels, from the
free stream) the default cycle gets CL within 0.25 % of the converged medium-grid value
(0.3527) from cycle 150 on, but the residual only 4 orders in 300 cycles (about 1 order per
100 cycles from there): not the 8 orders in 300 cycles of the goal. What was found on the way
(coarse grid, from a single-grid state 3 orders down, unless said otherwise):

* the coarse-grid correction itself is right: with the coarse problem solved (400 steps) it
  removes 81 % of a smooth error at the leading edge (89 % with second-order coarse levels);
* plain LU-SGS is no smoother at the wall: its scalar diagonal drops the wall face's Jacobian
  (the averaged fluxes of the other faces see the cell's normal momentum, the wall flux is
  pressure only); one step on a smooth energy perturbation at the upper trailing edge raises
  the residual RMS 7-fold in the wall cells, and cycles with it grow the residual 80- to
  2000-fold within 20 cycles (2 / 4 levels) and diverge on the medium grid within 6 cycles.
  `WallBlockLuSgs` (the default smoother) carries that Jacobian: 5-fold, no divergence;
* what remains is a period-2 limit cycle at the stagnation point: each level's step
  overshoots (residual +1.2 -> -0.9 in one step) and the correction adds to it; the residual
  stalls at 1e-1 (medium, 2.5 orders). The relaxation 0.7 of the smoother's increments with
  one post-smoothing step breaks it (4.0 orders in 300 cycles; 0.5: 3.0 without, 4.1 with
  post-smoothing in 400); the next stall, near 4 orders (the residual then peaks at the
  shock foot), stays with relaxation 0.6-0.8, 2 pre- or post-smoothing steps, 4 coarsest-level
  steps or 5 levels (4.0-4.2 orders in 400 cycles);
* worse or no better: W cycles, 5 levels, second-order coarse levels (diverge), omega 1.5-4,
  CFL 5-20, injection prolongation, the line-implicit smoother, a five-stage Runge-Kutta
  smoother (4-level V cycles diverge at once with it too).

Dual time (`MultigridDualTime`; benchmarks/results/bench_multigrid_dual_medium.json): one
forced buzz period of bench_buzz_period.py on the medium grid (61 steps), 4 levels, 20 cycles
per step: residual drop per step mean 1.67 (least 0.55; >= 2 orders in 26 % of the steps, in
all of the first 8), against 1.09 with 30 single-grid sub-iterations (today's default) and
1.63 with 80; the hinge moment's first harmonic within 0.05 % in amplitude and 0.0003 rad in
phase of the 80-sub-iteration run (30 sub-iterations: 2.9 % low), at 62 s CPU against 73 s
(80) and 24 s (30). The goal, >= 2 orders in every step within 20 cycles, is not reached: the
sub-iteration residual stalls near 3.5 orders like the steady one.

With the differentiable limiter van_albada_smooth (`solver.reconstruction`) the single-grid
sub-iterations stop stalling (300 LU-SGS sub-iterations: mean 3.49 orders per step, >= 2 in
98 % of the steps, where van_albada's 80 reach 1.63), but 20 FAS cycles still give 1.68
(benchmarks/results/bench_multigrid_dual_medium_van_albada_smooth.json): the limiter was not
what stalls the cycles. Neither is it in the steady runs: with first-order fluxes on every
level the 2-level cycle also stalls near 4.3 orders (NACA 0012 M 0.8 coarse; single-grid
LU-SGS reaches 10 orders in 3,866 iterations, the 2-level cycle in 1,380 cycles after a slow
phase at 4-4.5 orders), and the residual left then sits in the cells before the trailing edge
and the first wake cells (the stagnation region, where u << c).

The literature's answer to what is left (Mavriplis; Pierce & Giles) is a smoother that damps
the high frequencies of the second-order residual (preconditioned multistage Runge-Kutta, or
an implicit operator of the second-order Jacobian with its boundary faces); not built here.
Multigrid is therefore opt-in, not the default.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

from solver.boundary import FarField, far_field_points
from solver.errors import ConfigError, DivergenceError
from solver.fvgeometry import CUT, WALL, FvGeometry
from solver.integrators import (
    DualTime,
    LuSgs,
    PseudoTimeSettings,
    SteadyResult,
    StepInfo,
    _backward_cell,
    _diagonal,
    _forward_cell,
    _invert,
    _jacobian_block,
    _offdiag,
    _spectral_radii,
    apply_update,
    check_state,
    density_rms,
    pseudo_time_loop,
)
from solver.residual import Residual
from solver.state import GM1

CYCLES = ("V", "W")
SMOOTHERS = ("wall-block", "lusgs")
MIN_COARSE_NJ = 2  # the wall pressure extrapolation needs two cells off the wall


@dataclass(frozen=True)
class MultigridSettings:
    """Cycle of the FAS multigrid (module docstring).

    levels: grid levels including the finest (>= 2); cycle: "V" or "W"; pre_smooth,
    post_smooth: smoothing steps before / after the coarse-grid correction on each level but
    the coarsest; coarsest_smooth: steps on the coarsest level; coarse_limiter: the MUSCL
    limiter of the coarse levels ("first_order" by default); smoother: "wall-block"
    (`WallBlockLuSgs`) or "lusgs" (`solver.integrators.LuSgs`); relaxation: factor on the
    wall-block smoother's increments (0.7 breaks the stagnation-point limit cycle, module
    docstring).
    """

    levels: int = 4
    cycle: str = "V"
    pre_smooth: int = 1
    post_smooth: int = 1
    coarsest_smooth: int = 2
    coarse_limiter: str = "first_order"
    smoother: str = "wall-block"
    relaxation: float = 0.7

    def __post_init__(self) -> None:
        if not (isinstance(self.levels, int) and self.levels >= 2):
            raise ConfigError(f"multigrid levels={self.levels!r} is not allowed: need int >= 2")
        if self.cycle not in CYCLES:
            raise ConfigError(f"multigrid cycle={self.cycle!r} is not known: choose V or W")
        for name in ("pre_smooth", "post_smooth", "coarsest_smooth"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 0):
                raise ConfigError(f"multigrid {name}={value!r} is not allowed: need int >= 0")
        if self.pre_smooth + self.post_smooth < 1 or self.coarsest_smooth < 1:
            raise ConfigError("multigrid needs at least one smoothing step per level")
        if self.smoother not in SMOOTHERS:
            raise ConfigError(f"multigrid smoother={self.smoother!r} is not known: {SMOOTHERS}")
        if not 0.0 < self.relaxation <= 1.0:
            raise ConfigError(f"multigrid relaxation={self.relaxation!r}: need 0 < r <= 1")


def max_levels(shape: tuple[int, int], j0_kind: np.ndarray) -> int:
    """Number of grid levels (the finest included) the every-other-line coarsening allows for
    a grid of `shape` cells with j = 0 face kinds `j0_kind` (module docstring)."""
    ni, nj = shape
    kind = np.asarray(j0_kind)
    n = 1
    while (
        ni % 2 == 0 and nj % 2 == 0 and nj // 2 >= MIN_COARSE_NJ
        and np.array_equal(kind[0::2], kind[1::2])
    ):  # fmt: skip
        ni, nj, kind = ni // 2, nj // 2, kind[0::2]
        n += 1
    return n


@njit(cache=True)
def restrict_state(qf, volf, qc) -> None:
    """qc[I, J] = sum V q / sum V over the four fine cells of coarse cell (I, J)."""
    nic, njc, nvar = qc.shape
    for ic in range(nic):
        for jc in range(njc):
            i, j = 2 * ic, 2 * jc
            v00, v10 = volf[i, j], volf[i + 1, j]
            v01, v11 = volf[i, j + 1], volf[i + 1, j + 1]
            inv = 1.0 / (v00 + v10 + v01 + v11)
            for k in range(nvar):
                qc[ic, jc, k] = inv * (
                    v00 * qf[i, j, k] + v10 * qf[i + 1, j, k]
                    + v01 * qf[i, j + 1, k] + v11 * qf[i + 1, j + 1, k]
                )  # fmt: skip


@njit(cache=True)
def restrict_sum(rf, rc) -> None:
    """rc[I, J] = sum of rf over the four fine cells of coarse cell (I, J) (works for
    (ni, nj) volumes and (ni, nj, nvar) residuals alike)."""
    nic, njc = rc.shape[0], rc.shape[1]
    for ic in range(nic):
        for jc in range(njc):
            i, j = 2 * ic, 2 * jc
            rc[ic, jc] = rf[i, j] + rf[i + 1, j] + rf[i, j + 1] + rf[i + 1, j + 1]


@njit(cache=True)
def restrict_faces_i(ff, fc) -> None:
    """Coarse i-face values (ni/2 + 1, nj/2) as sums of their two fine faces (grid fluxes)."""
    for ic in range(fc.shape[0]):
        for jc in range(fc.shape[1]):
            fc[ic, jc] = ff[2 * ic, 2 * jc] + ff[2 * ic, 2 * jc + 1]


@njit(cache=True)
def restrict_faces_j(ff, fc) -> None:
    """Coarse j-face values (ni/2, nj/2 + 1) as sums of their two fine faces (grid fluxes)."""
    for ic in range(fc.shape[0]):
        for jc in range(fc.shape[1]):
            fc[ic, jc] = ff[2 * ic, 2 * jc] + ff[2 * ic + 1, 2 * jc]


@njit(cache=True, inline="always")
def _below(ic, j0_kind_c, nic) -> tuple[int, int]:
    """The coarse cell beyond the j = 0 face of column ic: the wake-cut partner on a CUT
    face, the cell itself on the wall (and other j = 0 boundaries)."""
    if j0_kind_c[ic] == CUT:
        return nic - 1 - ic, 0
    return ic, 0


@njit(cache=True)
def prolong_correction(qc, qc0, j0_kind_c, dqf) -> None:
    """dqf = bilinear prolongation (module docstring) of the coarse correction qc - qc0."""
    nic, njc, nvar = qc.shape
    ni, nj = dqf.shape[0], dqf.shape[1]
    for i in range(ni):
        ic = i // 2
        ia = ic - 1 if i % 2 == 0 else ic + 1
        if ia < 0 or ia >= nic:
            ia = ic
        for j in range(nj):
            jc = j // 2
            jb = jc - 1 if j % 2 == 0 else jc + 1
            if jb >= njc:
                i1, j1, i2, j2 = ic, jc, ia, jc
            elif jb < 0:
                i1, j1 = _below(ic, j0_kind_c, nic)
                i2, j2 = _below(ia, j0_kind_c, nic)
            else:
                i1, j1, i2, j2 = ic, jb, ia, jb
            for k in range(nvar):
                dqf[i, j, k] = (
                    0.5625 * (qc[ic, jc, k] - qc0[ic, jc, k])
                    + 0.1875 * (qc[ia, jc, k] - qc0[ia, jc, k])
                    + 0.1875 * (qc[i1, j1, k] - qc0[i1, j1, k])
                    + 0.0625 * (qc[i2, j2, k] - qc0[i2, j2, k])
                )


@njit(cache=True)
def add_source(res, q, vol_dt, forcing) -> None:
    """res += vol_dt q + forcing (the level's pseudo-time problem, module docstring)."""
    ni, nj, nvar = q.shape
    for i in range(ni):
        for j in range(nj):
            s = vol_dt[i, j]
            for k in range(nvar):
                res[i, j, k] += s * q[i, j, k] + forcing[i, j, k]


@njit(cache=True)
def wall_blocks(q, sj, wj, rj, diag, j0_kind, wall_coef, keep_wall_radius, mat, work, minv) -> None:
    """minv[i] = M_i^-1 of every wall cell (i, 0): the LU-SGS diagonal with the wall face's
    own Jacobian in place of its Rusanov radius,

        M = (diag - r_w / 2) I + 1/2 A(q_c) . S_w + (1 + c_w) e (dp/dq_c)^T,
        e = (0, -S_w, -w_w),   dp/dq = (gamma - 1) (|u|^2 / 2, -u, -v, 1)

    (S_w the wall normal into the cell, c_w the wall pressure extrapolation weight): the
    other faces' averaged fluxes see the cell's normal momentum through 1/2 A . S_w (their
    normals close to -S_w), which the scalar diagonal of LU-SGS drops, and the wall flux is
    p_w (0, -S_w, -w_w) with p_w = (1 + c_w) p_0 - c_w p_1. keep_wall_radius keeps r_w / 2."""
    n = q.shape[2]
    for i in range(j0_kind.shape[0]):
        if j0_kind[i] != WALL:
            continue
        sx, sy = sj[i, 0, 0], sj[i, 0, 1]
        _jacobian_block(q, i, 0, sx, sy, 0.0, 0.0, 0.0, mat)
        d = diag[i, 0] - (0.0 if keep_wall_radius else 0.5 * rj[i, 0])
        rho = q[i, 0, 0]
        u = q[i, 0, 1] / rho
        v = q[i, 0, 2] / rho
        dp0 = GM1 * 0.5 * (u * u + v * v)
        g = 1.0 + wall_coef[i]
        e1, e2, e3 = -g * sx, -g * sy, -g * wj[i, 0]
        mat[1, 0] += e1 * dp0
        mat[1, 1] -= e1 * GM1 * u
        mat[1, 2] -= e1 * GM1 * v
        mat[1, 3] += e1 * GM1
        mat[2, 0] += e2 * dp0
        mat[2, 1] -= e2 * GM1 * u
        mat[2, 2] -= e2 * GM1 * v
        mat[2, 3] += e2 * GM1
        mat[3, 0] += e3 * dp0
        mat[3, 1] -= e3 * GM1 * u
        mat[3, 2] -= e3 * GM1 * v
        mat[3, 3] += e3 * GM1
        for a in range(n):
            mat[a, a] += d
        _invert(mat, minv[i], work)


@njit(cache=True, inline="always")
def _pressure_change(q, dq, i, j) -> float:
    """p(q + dq) - p(q) of cell (i, j)."""
    r0, mx0, my0, e0 = q[i, j, 0], q[i, j, 1], q[i, j, 2], q[i, j, 3]
    r1, mx1, my1, e1 = r0 + dq[i, j, 0], mx0 + dq[i, j, 1], my0 + dq[i, j, 2], e0 + dq[i, j, 3]
    p0 = e0 - 0.5 * (mx0 * mx0 + my0 * my0) / r0
    return GM1 * ((e1 - 0.5 * (mx1 * mx1 + my1 * my1) / r1) - p0)


@njit(cache=True)
def _apply_block(minv, vec, i, out, scale_add) -> None:
    """out[i, 0] = minv[i] vec[i, 0] (scale_add = 0) or out[i, 0] += minv[i] vec[i, 0]."""
    n = vec.shape[2]
    for a in range(n):
        acc = 0.0
        for b in range(n):
            acc += minv[i, a, b] * vec[i, 0, b]
        if scale_add == 0:
            out[i, 0, a] = acc
        else:
            out[i, 0, a] += acc


@njit(cache=True)
def wall_lusgs_serial(
    q, res, dq, diag, si, sj, wi, wj, ri, rj, j0_kind, wall_coef, minv, tmp
) -> None:
    """One LU-SGS pass as `solver.integrators.lusgs_serial`, the wall cells with the block
    diagonal of `wall_blocks` (forward: dq = M^-1 (-R - lower terms); backward:
    dq -= M^-1 upper terms, among them the wall flux's change -c_w e dp_1 with the pressure
    of the second cell)."""
    ni, nj = diag.shape
    nvar = q.shape[2]
    for s in range(ni + nj - 1):
        for i in range(max(0, s - nj + 1), min(ni, s + 1)):
            j = s - i
            if j == 0 and j0_kind[i] == WALL:
                for k in range(nvar):
                    tmp[i, 0, k] = -res[i, 0, k]
                if i > 0:
                    _offdiag(q, dq, i, 0, i - 1, 0, -si[i, 0, 0], -si[i, 0, 1], -wi[i, 0],
                             ri[i, 0], ri[i, 0], 1.0, tmp)  # fmt: skip
                _apply_block(minv, tmp, i, dq, 0)
            else:
                _forward_cell(q, res, dq, diag, si, sj, wi, wj, ri, rj, j0_kind, i, j)
    for s in range(ni + nj - 2, -1, -1):
        for i in range(max(0, s - nj + 1), min(ni, s + 1)):
            j = s - i
            if j == 0 and j0_kind[i] == WALL:
                for k in range(nvar):
                    tmp[i, 0, k] = 0.0
                _offdiag(q, dq, i, 0, i + 1, 0, si[i + 1, 0, 0], si[i + 1, 0, 1], wi[i + 1, 0],
                         ri[i + 1, 0], ri[i + 1, 0], 1.0, tmp)  # fmt: skip
                _offdiag(q, dq, i, 0, i, 1, sj[i, 1, 0], sj[i, 1, 1], wj[i, 1],
                         rj[i, 1], rj[i, 1], 1.0, tmp)  # fmt: skip
                dp1 = _pressure_change(q, dq, i, 1)  # p_w's -c_w p_1 part
                c = wall_coef[i]
                tmp[i, 0, 1] -= c * sj[i, 0, 0] * dp1
                tmp[i, 0, 2] -= c * sj[i, 0, 1] * dp1
                tmp[i, 0, 3] -= c * wj[i, 0] * dp1
                _apply_block(minv, tmp, i, dq, 1)
            else:
                _backward_cell(q, dq, diag, si, sj, wi, wj, ri, rj, j0_kind, i, j)


class WallBlockLuSgs:
    """LU-SGS (`solver.integrators.LuSgs`, scheme "lusgs") with the wall cells' diagonal
    blocks of `wall_blocks`: the multigrid smoother on the airfoil grids."""

    def __init__(self, shape: tuple[int, int], nvar: int, *, omega: float,
                 relaxation: float = 1.0, keep_wall_radius: bool = False) -> None:  # fmt: skip
        ni, nj = shape
        self.omega = omega
        self.relaxation = relaxation
        self.keep_wall_radius = keep_wall_radius
        self.dq = np.zeros((ni, nj, nvar))
        self.tmp = np.zeros((ni, nj, nvar))
        self.diag = np.zeros((ni, nj))
        self.ri = np.zeros((ni + 1, nj))
        self.rj = np.zeros((ni, nj + 1))
        self.minv = np.zeros((ni, nvar, nvar))
        self.mat = np.zeros((nvar, nvar))
        self.work = np.zeros((nvar, 2 * nvar))

    def update(self, q: np.ndarray, res: np.ndarray, w: np.ndarray, geo: FvGeometry,
               cfl: float, vol_dt: np.ndarray) -> int:  # fmt: skip
        """q <- q + dq for the residual `res` and padded primitives `w`; returns the number of
        damped cells (`solver.integrators.apply_update`)."""
        _spectral_radii(w, geo.si, geo.sj, geo.wi, geo.wj, self.omega, self.ri, self.rj)
        _diagonal(geo.vol, self.ri, self.rj, cfl, vol_dt, self.diag)
        wall_blocks(q, geo.sj, geo.wj, self.rj, self.diag, geo.j0_kind, geo.wall_coef,
                    self.keep_wall_radius, self.mat, self.work, self.minv)  # fmt: skip
        wall_lusgs_serial(q, res, self.dq, self.diag, geo.si, geo.sj, geo.wi, geo.wj, self.ri,
                          self.rj, geo.j0_kind, geo.wall_coef, self.minv, self.tmp)  # fmt: skip
        if self.relaxation != 1.0:
            self.dq *= self.relaxation
        return apply_update(q, self.dq)


class _Level:
    """State, forcing, geometry, operator and smoother workspace of one grid level."""

    def __init__(
        self, geo: FvGeometry, op: Residual, nvar: int, settings: PseudoTimeSettings,
        parallel: bool, smoother: str, relaxation: float,
    ) -> None:  # fmt: skip
        shape = geo.shape
        self.geo = geo
        self.op = op
        self.q = np.zeros((*shape, nvar))
        self.q0 = np.zeros_like(self.q)
        self.res = np.zeros_like(self.q)
        self.forcing = np.zeros_like(self.q)
        self.dq = np.zeros_like(self.q)
        self.vol_dt = np.zeros(shape)
        self.smoother: LuSgs | WallBlockLuSgs
        if smoother == "wall-block":
            self.smoother = WallBlockLuSgs(shape, nvar, omega=settings.omega, relaxation=relaxation)
        else:
            self.smoother = LuSgs(
                shape, nvar, omega=settings.omega, parallel=parallel, scheme=settings.implicit
            )

    def residual(self, q: np.ndarray) -> None:
        """self.res = R(q) + vol_dt q + forcing (leaves the primitives of q in op.w)."""
        self.op(q, self.geo, self.res)
        add_source(self.res, q, self.vol_dt, self.forcing)


class FasMultigrid:
    """FAS multigrid hierarchy below a fine level (module docstring).

    Parameters
    ----------
    x, y : fine-level nodes (ni + 1, nj + 1).
    geo : the fine-level geometry (its j0_kind and volumes are read).
    op : the fine-level residual (Euler `Residual`; its far field supplies the free stream).
    settings : pseudo-time settings (smoother scheme, omega).
    mg : cycle settings; `mg.levels` must not exceed `max_levels`.
    parallel : numba threads in the coarse residuals and smoothers.
    """

    def __init__(
        self, x: np.ndarray, y: np.ndarray, geo: FvGeometry, op: Residual,
        settings: PseudoTimeSettings, mg: MultigridSettings, *, parallel: bool = False,
    ) -> None:  # fmt: skip
        if op.implicit_terms is not None:
            raise ConfigError(
                "multigrid supports the Euler model only (no coarse-level viscous and "
                "turbulence terms yet)"
            )
        allowed = max_levels(geo.shape, geo.j0_kind)
        if mg.levels > allowed:
            raise ConfigError(
                f"multigrid levels={mg.levels} is not allowed on a {geo.shape[0]} x "
                f"{geo.shape[1]} grid: its every-other-line coarsening gives {allowed} levels"
            )
        self.mg = mg
        self.settings = settings
        nvar = op.w.shape[2]
        far = op.far
        self.fine = _Level(geo, op, nvar, settings, parallel, mg.smoother, mg.relaxation)
        self.levels = [self.fine]
        self._far = [far]
        self._nodes = [(x, y)]
        kind = geo.j0_kind
        for _ in range(mg.levels - 1):
            xc = np.ascontiguousarray(self._nodes[-1][0][::2, ::2])
            yc = np.ascontiguousarray(self._nodes[-1][1][::2, ::2])
            kind = np.ascontiguousarray(kind[0::2])
            gc = FvGeometry.from_nodes(xc, yc, kind)
            fc = FarField(far_field_points(xc, yc), far.w_inf, far.mach,
                          math.degrees(far.alpha), vortex=far.vortex, x_ref=far.x_ref)  # fmt: skip
            opc = Residual(
                gc.shape, fc, nvar=nvar, limiter=mg.coarse_limiter, entropy_fix=op.fix,
                parallel=parallel,
            )  # fmt: skip
            self.levels.append(
                _Level(gc, opc, nvar, settings, parallel, mg.smoother, mg.relaxation)
            )
            self._far.append(fc)
            self._nodes.append((xc, yc))
        self._sync_volumes()

    def _sync_volumes(self) -> None:
        """Coarse volumes as sums of the fine ones (agglomerated cells)."""
        for fine, coarse in zip(self.levels[:-1], self.levels[1:], strict=True):
            restrict_sum(fine.geo.vol, coarse.geo.vol)

    def update_geometry(self, x: np.ndarray, y: np.ndarray, dt: float | None) -> None:
        """Follow the fine level's nodes x, y (its geometry already updated, e.g. by
        `solver.ale.MovingMesh.set_trial_nodes`): coarse metrics from x[::2, ::2], coarse
        face grid fluxes as sums of their two fine faces (the swept area of the fine faces),
        agglomerated volumes, and the BDF2 time terms s_l = 3 V_l / (2 dt) of every level
        (dt None: steady, s_l = 0 and no fine forcing)."""
        for fine, coarse, nodes in zip(
            self.levels[:-1], self.levels[1:], self._nodes[1:], strict=True
        ):
            xc, yc = nodes
            xc[...] = x[::2, ::2]
            yc[...] = y[::2, ::2]
            coarse.geo.update_nodes(xc, yc)
            restrict_faces_i(fine.geo.wi, coarse.geo.wi)
            restrict_faces_j(fine.geo.wj, coarse.geo.wj)
            restrict_sum(fine.geo.vol, coarse.geo.vol)
            x, y = xc, yc
        for lv in self.levels:
            if dt is None:
                lv.vol_dt[...] = 0.0
            else:
                np.multiply(lv.geo.vol, 1.5 / dt, out=lv.vol_dt)
        if dt is None:
            self.fine.forcing[...] = 0.0

    def update_far_field(self) -> None:
        """Give the coarse far fields the fine level's vortex circulation."""
        cl = self._far[0].cl
        for far in self._far[1:]:
            if far.vortex and far.cl != cl:
                far.update(cl)

    def set_fine_forcing(self, forcing: np.ndarray) -> None:
        """The fine level's forcing P_0 (module docstring; zero for steady runs): the cycle
        then drives R(q) + P_0 to zero."""
        self.fine.forcing[...] = forcing

    def cycle(self, q: np.ndarray, op: Residual, res: np.ndarray, cfl: float) -> None:
        """One multigrid cycle on q (in place). `res` must hold the fine-level residual
        R(q) (+ time source and forcing of the fine level) and `op.w` the primitives of q from
        that evaluation; `op` is the fine-level operator of this cycle (it may differ from the
        construction's, e.g. first order during a start-up)."""
        self.fine.op = op
        self.fine.q = q
        self.fine.res = res
        self._cycle(0, cfl, fresh=True)

    def _smooth(self, lv: _Level, cfl: float, fresh: bool) -> None:
        """One LU-SGS step on level lv; `fresh`: lv.res and lv.op.w already hold the residual
        of the current state."""
        if not fresh:
            lv.residual(lv.q)
        lv.smoother.update(lv.q, lv.res, lv.op.w, lv.geo, cfl, lv.vol_dt)

    def _cycle(self, level: int, cfl: float, fresh: bool) -> None:
        lv = self.levels[level]
        mg = self.mg
        if level == len(self.levels) - 1:
            for k in range(mg.coarsest_smooth):
                self._smooth(lv, cfl, fresh and k == 0)
            return
        for k in range(mg.pre_smooth):
            self._smooth(lv, cfl, fresh and k == 0)
        if mg.pre_smooth > 0 or not fresh:
            lv.residual(lv.q)
        nxt = self.levels[level + 1]
        restrict_state(lv.q, lv.geo.vol, nxt.q)
        nxt.q0[...] = nxt.q
        nxt.op(nxt.q, nxt.geo, nxt.res)
        restrict_sum(lv.res, nxt.forcing)  # I (R_l + s_l q_l + P_l)
        _subtract_source(nxt.forcing, nxt.res, nxt.q, nxt.vol_dt)
        restrict_sum(lv.res, nxt.res)  # the coarse residual of q^0 with its forcing
        gamma = 2 if mg.cycle == "W" else 1
        for k in range(gamma):
            self._cycle(level + 1, cfl, fresh=k == 0)
        prolong_correction(nxt.q, nxt.q0, nxt.geo.j0_kind, lv.dq)
        apply_update(lv.q, lv.dq)
        for _ in range(mg.post_smooth):
            self._smooth(lv, cfl, False)


@njit(cache=True)
def _subtract_source(forcing, res, q, vol_dt) -> None:
    """forcing -= res + vol_dt q: P = I R_fine - (R(q^0) + s q^0) (module docstring)."""
    ni, nj, nvar = q.shape
    for i in range(ni):
        for j in range(nj):
            s = vol_dt[i, j]
            for k in range(nvar):
                forcing[i, j, k] -= res[i, j, k] + s * q[i, j, k]


def solve_steady_multigrid(
    q: np.ndarray,
    geo: FvGeometry,
    op: Residual,
    settings: PseudoTimeSettings,
    mgrid: FasMultigrid,
    *,
    callback: Callable[[int, float], None] | None = None,
    before_iteration: Callable[[int], None] | None = None,
) -> SteadyResult:
    """Iterate q in place to a steady state of R(q) = 0 by FAS multigrid cycles (one
    `FasMultigrid.cycle` per iteration; the CFL ramp, start-up iterations with first-order
    fluxes and the stop at `settings.drop_orders` orders or `settings.max_iter` cycles as in
    `solver.integrators.solve_steady`, whose callbacks it takes). The history holds the
    fine-level density residual at the start of every cycle."""

    def before(it: int) -> None:
        if before_iteration is not None:
            before_iteration(it)
        mgrid.update_far_field()

    def update(current: Residual, res: np.ndarray, it: int) -> None:
        mgrid.cycle(q, current, res, settings.cfl(it))

    return pseudo_time_loop(
        q, geo, op, settings, update,
        messages=("the multigrid iteration diverged at cycle {it}", "multigrid cycle {it}"),
        callback=callback, before_iteration=before,
    )  # fmt: skip


class MultigridDualTime(DualTime):
    """BDF2 dual time stepping (`solver.integrators.DualTime`) whose pseudo-time
    sub-iterations are FAS cycles (Jameson 1991, AIAA 91-1596: multigrid in pseudo time): the
    fine problem R(q) + 3 V q / (2 dt) + P_0 = 0 with the BDF2 history P_0 =
    (-4 (V q)^n + (V q)^{n-1}) / (2 dt), the time term on every level (module docstring),
    coarse metrics and grid fluxes from the moving fine nodes before every sub-iteration
    (`nodes()` gives them after `before_subiteration` moved the grid)."""

    def __init__(
        self, q: np.ndarray, vol: np.ndarray, settings: PseudoTimeSettings, *, parallel: bool,
        mgrid: FasMultigrid, nodes: Callable[[], tuple[np.ndarray, np.ndarray]],
    ) -> None:  # fmt: skip
        super().__init__(q, vol, settings, parallel=parallel)
        self.mgrid = mgrid
        self.nodes = nodes

    def step(
        self,
        q: np.ndarray,
        geo: FvGeometry,
        op: Residual,
        dt: float,
        before_subiteration: Callable[[int], None] | None = None,
        cfl_scale: float = 1.0,
    ) -> StepInfo:
        """Sub-iterate q (in place) to t^{n+1} by FAS cycles; same stop and return as
        `DualTime.step` (a cycle counts as one sub-iteration)."""
        s = self.settings
        mg = self.mgrid
        forcing = mg.fine.forcing
        np.multiply(self.vq_n, -2.0 / dt, out=forcing)
        forcing += (0.5 / dt) * self.vq_nm1
        norm0 = norm = 0.0
        k = 0
        for k in range(s.subiter_max + 1):
            if before_subiteration is not None:
                before_subiteration(k)
            mg.update_geometry(*self.nodes(), dt)
            mg.update_far_field()
            op(q, geo, self.res)
            add_source(self.res, q, mg.fine.vol_dt, forcing)
            norm = density_rms(self.res, geo.vol)
            if not math.isfinite(norm):
                raise DivergenceError(f"the flow diverged in sub-iteration {k}: residual NaN")
            if k == 0:
                norm0 = norm
            if k == s.subiter_max or norm <= norm0 * 10.0 ** (-s.subiter_drop) or norm == 0.0:
                break
            mg.cycle(q, op, self.res, s.cfl_unsteady * cfl_scale)
            check_state(q, f"sub-iteration {k}")
        drop = math.log10(norm0 / norm) if norm > 0.0 and norm0 > 0.0 else float("inf")
        return StepInfo(subiterations=k, drop_orders=drop)
