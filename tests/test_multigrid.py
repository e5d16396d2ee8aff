"""FAS multigrid (solver.multigrid): transfer operators, level counts of the C-grids, the FAS
fixed point, and convergence against single-grid LU-SGS where the cycle works (far-field
box grids; on the airfoil C-grids it does not converge yet, see solver.multigrid)."""

import math

import numpy as np
import pytest

from solver.errors import ConfigError
from solver.fvgeometry import CUT, FvGeometry, c_grid_j0_kind
from solver.grid import GridSpec, make_grid
from solver.integrators import LuSgs, PseudoTimeSettings, density_rms
from solver.multigrid import (
    FasMultigrid,
    MultigridSettings,
    max_levels,
    prolong_correction,
    restrict_state,
    restrict_sum,
)
from solver.residual import Residual
from solver.state import Nondim
from solver.stepper import CfdConfig, CfdStepper
from tests.cfd_testgrids import box_geometry, distorted_box

RNG = np.random.default_rng(16)
SETTINGS = PseudoTimeSettings(implicit="lusgs")


def test_restriction_of_a_constant_state_is_that_constant() -> None:
    vol = RNG.uniform(0.5, 2.0, (12, 8))
    q = np.broadcast_to(np.array([1.2, 0.3, -0.1, 2.5]), (12, 8, 4)).copy()
    qc = np.zeros((6, 4, 4))
    restrict_state(q, vol, qc)
    np.testing.assert_allclose(qc, np.broadcast_to(q[0, 0], qc.shape), rtol=1e-15)


def test_restricted_state_conserves_the_integral_and_residual_sums_the_total() -> None:
    vol = RNG.uniform(0.5, 2.0, (12, 8))
    q = RNG.uniform(0.5, 2.0, (12, 8, 4))
    qc, vc, rc = np.zeros((6, 4, 4)), np.zeros((6, 4)), np.zeros((6, 4, 4))
    restrict_state(q, vol, qc)
    restrict_sum(vol, vc)
    restrict_sum(q, rc)  # q as a residual field
    np.testing.assert_allclose((vc[..., None] * qc).sum((0, 1)), (vol[..., None] * q).sum((0, 1)))
    np.testing.assert_allclose(rc.sum((0, 1)), q.sum((0, 1)))
    np.testing.assert_allclose(rc[2, 1], q[4:6, 2:4].sum((0, 1)))


def test_bilinear_prolongation_is_exact_for_a_linear_field_inside() -> None:
    """On a uniform grid the coarse centres are (2I + 1) h: a correction linear in the cell
    centres comes back linear at the fine centres (the boundary ring is clamped)."""
    ni, nj = 16, 12
    f = lambda x, y: 0.3 + 2.0 * x - 0.7 * y  # noqa: E731
    ic, jc = np.meshgrid(np.arange(ni // 2) * 2.0 + 1.0, np.arange(nj // 2) * 2.0 + 1.0,
                         indexing="ij")  # fmt: skip
    qc = np.repeat(f(ic, jc)[..., None], 4, axis=2)
    dq = np.zeros((ni, nj, 4))
    kind = np.full(ni // 2, 2, dtype=np.int8)  # far field below: clamped
    prolong_correction(qc, np.zeros_like(qc), kind, dq)
    i, j = np.meshgrid(np.arange(ni) + 0.5, np.arange(nj) + 0.5, indexing="ij")
    np.testing.assert_allclose(dq[1:-1, 1:-1, 2], f(i, j)[1:-1, 1:-1], rtol=1e-13)
    assert not np.allclose(dq[0, :, 2], f(i, j)[0, :])  # the clamped ring is not linear


def test_prolongation_reads_the_partner_across_the_wake_cut() -> None:
    """A correction living on one upper-wake coarse cell reaches the lower-wake fine cells
    across the cut (weight 3/16 at the partner column's j = 0 cells), nothing on the wall."""
    nic, njc = 8, 4
    kind = np.full(nic, CUT, dtype=np.int8)
    kind[2:6] = 1  # wall
    qc = np.zeros((nic, njc, 4))
    qc[6, 0] = 1.0  # upper wake, partner of coarse column 1
    dq = np.zeros((2 * nic, 2 * njc, 4))
    prolong_correction(qc, np.zeros_like(qc), kind, dq)
    assert dq[2, 0, 0] == pytest.approx(3 / 16)  # fine column 2 lies in coarse column 1
    assert dq[3, 0, 0] == pytest.approx(3 / 16)
    assert dq[2, 1, 0] == 0.0
    assert dq[4, 0, 0] == pytest.approx(1 / 16)  # the corner cell's diagonal neighbour
    assert np.all(dq[5:11, :, 0] == 0.0)  # the wall columns do not see across the cut


@pytest.mark.parametrize(("level", "expected"), [("coarse", 4), ("medium", 5), ("fine", 6)])
def test_c_grid_levels_coarsen_to_n_wake_odd(level: str, expected: int) -> None:
    """Every level halves ni, nj and n_wake; it stops when n_wake is odd (the wall would end
    inside a coarse cell): coarse 176 x 32 -> 22 x 4 with n_wake 3."""
    spec = GridSpec.level(level)
    ni = spec.n_wall + 2 * spec.n_wake
    kind = np.full(ni, CUT, dtype=np.int8)
    kind[spec.n_wake : spec.n_wake + spec.n_wall] = 1
    assert max_levels((ni, spec.n_normal), kind) == expected
    assert (spec.n_wake >> (expected - 1)) % 2 == 1


def test_coarse_level_nodes_keep_the_wake_cut_coincident_and_the_cells_valid() -> None:
    grid = make_grid("naca0012", "coarse")
    geo = FvGeometry.from_grid(grid)
    op = Residual(geo.shape, Nondim(0.8, 1.25).primitive())
    mg = FasMultigrid(grid.x, grid.y, geo, op, SETTINGS, MultigridSettings(levels=4))
    for lv in mg.levels[1:]:
        ni, nj = lv.geo.shape
        cut = np.flatnonzero(lv.geo.j0_kind == CUT)
        assert cut.size == 2 * (grid.spec.n_wake * ni // grid.ni)
        assert lv.geo.vol.min() > 0.0 and nj >= 4
    total = sum(lv.geo.vol.sum() for lv in mg.levels[1:])
    np.testing.assert_allclose(total, 3 * geo.vol.sum(), rtol=1e-12)  # agglomerated volumes
    with pytest.raises(ConfigError, match="gives 4 levels"):
        FasMultigrid(grid.x, grid.y, geo, op, SETTINGS, MultigridSettings(levels=5))


def test_a_solution_of_the_fine_problem_is_a_fixed_point_of_the_cycle() -> None:
    """FAS: for a state q that solves the fine problem R(q) + P_0 = 0 (P_0 = -R(q), a
    manufactured forcing on a non-uniform transonic state of the airfoil grid), every coarse
    problem is solved by the restricted state and the V and W cycles leave q unchanged."""
    grid = make_grid("naca0012", "coarse")
    geo = FvGeometry.from_grid(grid)
    nd = Nondim(0.8, 1.25)
    op = Residual(geo.shape, nd.primitive())
    q = nd.uniform_state(*geo.shape)
    x = geo.metrics.centre
    q[..., 0] *= 1.0 + 0.1 * np.exp(-((x[..., 0] - 0.5) ** 2 + x[..., 1] ** 2) / 0.1)
    res = np.zeros_like(q)
    op(q, geo, res)
    assert density_rms(res, geo.vol) > 1e-2  # a state far from any steady solution
    for cycle in ("V", "W"):
        mg = FasMultigrid(grid.x, grid.y, geo, op, SETTINGS, MultigridSettings(4, cycle=cycle))
        mg.set_fine_forcing(-res)
        q1 = q.copy()
        r1 = np.zeros_like(q)
        op(q1, geo, r1)
        r1 -= res
        mg.cycle(q1, op, r1, 200.0)
        np.testing.assert_array_equal(q1, q)


def _box(ni: int = 64, nj: int = 32):
    x, y = distorted_box(ni, nj, amp=0.1, seed=3)
    x, y = 5.0 * x, 5.0 * y
    geo = box_geometry(x, y)
    nd = Nondim(0.5, 1.25)
    op = Residual(geo.shape, nd.primitive())
    q = nd.uniform_state(*geo.shape)
    c = geo.metrics.centre
    bump = 0.1 * np.exp(-((c[..., 0] - 5.0) ** 2 + (c[..., 1] - 2.5) ** 2))
    q[..., 0] *= 1.0 + bump
    q[..., 3] *= 1.0 + bump
    return x, y, geo, op, q


def _orders_reached(history: list[float], orders: float) -> int:
    return next(k for k, r in enumerate(history) if r <= history[0] * 10.0**-orders)


def test_multigrid_beats_single_grid_on_a_far_field_box_and_reaches_its_solution() -> None:
    """A density/energy bump in a far-field box (64 x 32 distorted cells), CFL 100: V cycles
    on 2 levels reach 6 orders in fewer than half the single-grid LU-SGS iterations (measured
    154 against 437; 8 orders: 215 against 591; a cycle costs about two iterations), and both
    reach the same discrete steady state to round-off."""
    x, y, geo, op, q0 = _box()
    res = np.zeros_like(q0)
    single, lu = q0.copy(), LuSgs(geo.shape, 4, omega=1.0, parallel=False, scheme="lusgs")
    zero = np.zeros(geo.shape)
    h_single: list[float] = []
    for _ in range(1200):
        op(single, geo, res)
        h_single.append(density_rms(res, geo.vol))
        lu.update(single, res, op.w, geo, 100.0, zero)
    mg = FasMultigrid(x, y, geo, op, SETTINGS, MultigridSettings(levels=2))
    multi, h_multi = q0.copy(), []
    for _ in range(500):
        op(multi, geo, res)
        h_multi.append(density_rms(res, geo.vol))
        mg.cycle(multi, op, res, 100.0)
    assert _orders_reached(h_multi, 6.0) < 0.5 * _orders_reached(h_single, 6.0)
    assert h_multi[-1] < 1e-13 and h_single[-1] < 1e-13
    np.testing.assert_allclose(multi, single, rtol=0.0, atol=1e-11)


def test_multigrid_is_opt_in_and_euler_only() -> None:
    assert CfdConfig().multigrid_levels == 0
    with pytest.raises(ConfigError, match="multigrid_levels=1"):
        CfdConfig(multigrid_levels=1)
    with pytest.raises(ConfigError, match="euler only"):
        CfdConfig(model="rans-sa", multigrid_levels=3)
    st = CfdStepper(CfdConfig(grid="coarse", steady_max_iter=3, multigrid_levels=4))
    assert st.steady_result.iterations == 2 and len(st.steady_result.history) == 3
    assert np.all(np.isfinite(st.q))


def test_c_grid_kind_pairs_are_what_the_coarsening_needs() -> None:
    """The wall of every named level starts and ends at even i (n_wake even)."""
    grid = make_grid("naca0012", "coarse")
    kind = c_grid_j0_kind(grid)
    assert np.array_equal(kind[0::2], kind[1::2])


def test_wall_block_carries_the_wall_flux_jacobian() -> None:
    """`wall_blocks`: M - (diag - r_w / 2) - 1/2 A . S_w is the Jacobian of the wall flux
    p_w (0, -S_w, -w_w) with respect to the wall cell's own state, checked against central
    finite differences of the wall pressure the residual uses (`solver.residual`), on a
    non-uniform state of the airfoil grid."""
    from solver.integrators import _jacobian_block
    from solver.multigrid import wall_blocks
    from solver.residual import wall_pressures

    grid = make_grid("naca0012", "coarse")
    geo = FvGeometry.from_grid(grid)
    q = Nondim(0.5, 2.0).uniform_state(*geo.shape)
    q[..., 3] *= 1.0 + 0.05 * RNG.uniform(size=geo.shape)
    q[..., 1] *= 1.0 + 0.2 * RNG.uniform(size=geo.shape)
    i = grid.i_te_lower + 20
    w = np.zeros((geo.shape[0] + 4, geo.shape[1] + 4, 4))
    sw = geo.sj[i, 0]

    def flux(qq: np.ndarray) -> np.ndarray:
        return wall_pressures(qq, w, geo.j0_kind, geo.wall_coef)[i] * -sw

    fd = np.zeros((2, 4))
    for b in range(4):
        dq = np.zeros_like(q)
        dq[i, 0, b] = 1e-6 * abs(q[i, 0, b])
        fd[:, b] = (flux(q + dq) - flux(q - dq)) / (2.0 * dq[i, 0, b])
    diag = np.full(geo.shape, 3.0)
    rj = np.full((geo.shape[0], geo.shape[1] + 1), 0.4)
    minv = np.zeros((geo.shape[0], 4, 4))
    wall_blocks(q, geo.sj, geo.wj, rj, diag, geo.j0_kind, geo.wall_coef, False,
                np.zeros((4, 4)), np.zeros((4, 8)), minv)  # fmt: skip
    half_a = np.zeros((4, 4))
    _jacobian_block(q, i, 0, sw[0], sw[1], 0.0, 0.0, 0.0, half_a)
    wall = np.linalg.inv(minv[i]) - (3.0 - 0.2) * np.eye(4) - half_a
    np.testing.assert_allclose(wall[1:3], fd, rtol=1e-6, atol=1e-9 * np.abs(fd).max())
    np.testing.assert_allclose(wall[[0, 3]], 0.0, atol=1e-12)  # no mass, no work (static)


def test_dual_time_cycles_reach_two_orders_in_20_and_beyond_the_single_grid() -> None:
    """Dual time (BDF2 source on every level, coarse metrics and grid fluxes from the moving
    nodes): forced aileron steps on the coarse grid from one steady state. 20 cycles per step
    give >= 2 orders (measured 2.7-3.1; 30 single-grid LU-SGS sub-iterations 1.9-2.5); asked
    for 6 orders, 60 cycles get further than 200 single-grid sub-iterations (measured 3.4
    against 2.8 orders, 400 give 1.9: both stall), to the same hinge moment within their
    iteration error."""
    deltas = [math.radians(d) for d in (0.5, 1.2, 2.0)]
    mg_cfg = CfdConfig(grid="coarse", steady_max_iter=200, multigrid_levels=4, subiter_max=20)
    start = CfdStepper(mg_cfg)
    state0 = start.get_state()
    for delta in deltas:
        start.advance(delta)
        assert start.last_step.drop_orders >= 2.0
    tight = {"subiter_drop": 6.0, "steady_max_iter": 200}
    runs = {}
    for name, cfg in {
        "mg": CfdConfig(grid="coarse", multigrid_levels=4, subiter_max=60, **tight),
        "single": CfdConfig(grid="coarse", subiter_max=200, **tight),
    }.items():
        st = CfdStepper(cfg, steady=False)
        st.set_state(state0)
        for delta in deltas[:2]:
            st.advance(delta)
        runs[name] = st
    assert runs["mg"].last_step.drop_orders >= 3.0
    assert runs["mg"].last_step.drop_orders > runs["single"].last_step.drop_orders + 0.5
    assert abs(runs["mg"].loads.CMH - runs["single"].loads.CMH) < 1e-5


def test_multigrid_checkpoint_restart_is_bit_identical(tmp_path) -> None:
    """The coarse levels hold no state a restart needs: they follow the fine nodes and state
    in every cycle, so a checkpointed multigrid run resumes bit-identically."""
    cfg = CfdConfig(grid="coarse", steady_max_iter=20, multigrid_levels=3, subiter_max=4)
    st = CfdStepper(cfg)
    st.advance(math.radians(1.0))
    path = tmp_path / "mg.h5"
    st.save_checkpoint(path)
    ref = [st.advance(math.radians(d)).CMH for d in (1.5, 2.0)]
    restored = CfdStepper.from_checkpoint(path)
    assert restored.config.multigrid_levels == 3
    assert [restored.advance(math.radians(d)).CMH for d in (1.5, 2.0)] == ref
    np.testing.assert_array_equal(restored.q, st.q)
