"""Spalart-Allmaras kernels: a NumPy transcription of the TMR equations, the SA-neg branch,
and the log-law equilibrium nu~ = kappa u_tau y (production = destruction - diffusion), both
pointwise and through the finite-volume residual (sources + diffusion + cb2 term)."""

import math

import numpy as np
import pytest

from solver.errors import ConfigError
from solver.fvgeometry import WALL, FvGeometry
from solver.grid import geometric_distribution, turbulent_wall_spacing
from solver.state import Nondim, to_conserved
from solver.stepper import CfdConfig, CfdStepper
from solver.turbulence import (
    CB1,
    CB2,
    CN1,
    CT3,
    CW1,
    KAPPA,
    SIGMA,
    diffusion_coefficient,
    eddy_viscosity,
    production_rate,
    sa_source,
)
from solver.viscous import ViscousResidual


def reference_sa(nut, nu, omega, d, ct3=CT3, comp=0.0):
    """TMR 'SA' (with ft2, note 1(c) S~ limiter) written with NumPy, nu~ >= 0; ct3 = 0 is
    TMR's SA-noft2, comp the SA-comp destruction c5 |grad u|^2 / a^2 (times nu~^2)."""
    cv1, cw2, cw3, ct4, cv2, cv3 = 7.1, 0.3, 2.0, 0.5, 0.7, 0.9
    chi = nut / nu
    fv1 = chi**3 / (chi**3 + cv1**3)
    fv2 = 1 - chi / (1 + chi * fv1)
    sbar = nut * fv2 / (KAPPA**2 * d**2)
    st = np.where(
        sbar >= -cv2 * omega,
        omega + sbar,
        omega + omega * (cv2**2 * omega + cv3 * sbar) / ((cv3 - 2 * cv2) * omega - sbar),
    )
    r = np.minimum(nut / (st * KAPPA**2 * d**2), 10.0)
    g = r + cw2 * (r**6 - r)
    fw = g * ((1 + cw3**6) / (g**6 + cw3**6)) ** (1 / 6)
    ft2 = ct3 * np.exp(-ct4 * chi**2)
    prod = CB1 * (1 - ft2) * st * nut
    dest = (CW1 * fw - CB1 / KAPPA**2 * ft2) * (nut / d) ** 2 + comp * nut**2
    return prod, dest


def test_constants_follow_the_tmr_definition() -> None:
    assert pytest.approx(0.1355 / 0.41**2 + 1.622 / (2 / 3), rel=1e-15) == CW1


@pytest.mark.parametrize(("ct3", "comp"), [(CT3, 0.0), (0.0, 0.0), (CT3, 3.5e2)])
def test_sources_match_a_numpy_transcription(ct3, comp) -> None:
    """SA, SA-noft2 (ct3 = 0) and SA-comp (an extra destruction coefficient)."""
    rng = np.random.default_rng(7)
    n = 400
    nu = 10 ** rng.uniform(-8, -5, n)
    nut = nu * 10 ** rng.uniform(-2, 4, n)
    omega = 10 ** rng.uniform(-2, 4, n)
    d = 10 ** rng.uniform(-7, 0, n)
    p_ref, d_ref = reference_sa(nut, nu, omega, d, ct3, comp)
    for k in range(n):
        p, dest, jac = sa_source(nut[k], nu[k], omega[k], d[k], ct3, comp)
        assert p == pytest.approx(p_ref[k], rel=1e-12)
        assert dest == pytest.approx(d_ref[k], rel=1e-12, abs=1e-300)
        assert jac >= 0.0


def test_noft2_production_ratio_is_the_ft2_factor() -> None:
    """P_SA / P_noft2 = 1 - ct3 exp(-ct4 chi^2) (TMR), at fixed S~: nu~ >= 0 and chi ~ 1."""
    nu, omega, d = 1e-6, 30.0, 1e-3
    for chi in (0.5, 1.0, 2.0):
        p_sa, _, _ = sa_source(chi * nu, nu, omega, d)
        p_noft2, _, _ = sa_source(chi * nu, nu, omega, d, 0.0)
        assert p_sa / p_noft2 == pytest.approx(1 - 1.2 * math.exp(-0.5 * chi**2), rel=1e-13)


@pytest.mark.parametrize(
    ("grad", "expected"),
    [
        ((0.0, 3.0, 0.0, 0.0), 3.0),  # simple shear u = 3 y: S = Omega, SA-R = SA
        ((0.0, -2.0, 2.0, 0.0), -4.0),  # solid-body rotation: S = 0, Omega = 4, S_p = -Omega
        ((1.5, 0.0, 0.0, -1.5), 0.0),  # pure strain: Omega = 0, min(0, S) = 0
        ((0.0, -1.0, 3.0, 0.0), 4.0 + 2.0 * (2.0 - 4.0)),  # S = |uy + vx| = 2, Omega = 4
    ],
)
def test_rotation_correction_closed_forms(grad, expected) -> None:
    """S_p = Omega + 2 min(0, S - Omega) (Dacles-Mariani et al. 1995) on flows whose strain
    S = sqrt(2 S_ij S_ij) and vorticity are known by hand; c_rot = 0 gives Omega."""
    ux, uy, vx, vy = grad
    assert production_rate(ux, uy, vx, vy, 2.0) == pytest.approx(expected, abs=1e-14)
    assert production_rate(ux, uy, vx, vy, 0.0) == pytest.approx(abs(vx - uy), abs=1e-14)


def _linear_flow_sa_residual(variant: str) -> tuple[np.ndarray, np.ndarray, dict]:
    """SA residual / V of a uniform Cartesian grid on a wall (y = 0) carrying the linear
    velocity u = 1 + 0.3 x - 0.5 y, v = 2 x - 0.3 y, constant rho, p, nu~, and the cells
    where Green-Gauss is exact (away from wall and far field)."""
    mach, re = 0.5, 1e6
    ni, nj = 12, 12
    xs, ys = np.linspace(0.0, 0.12, ni + 1), np.linspace(0.0, 0.12, nj + 1)
    x, y = (np.ascontiguousarray(a) for a in np.meshgrid(xs, ys, indexing="ij"))
    geo = FvGeometry.from_nodes(x, y, np.full(ni, WALL, dtype=np.int8))
    fs = Nondim(mach, 0.0)
    op = ViscousResidual(
        geo.shape, fs.primitive(), mach=mach, reynolds=re, t_inf=288.15, turbulence=variant
    )
    xc, yc = geo.metrics.centre[..., 0], geo.metrics.centre[..., 1]
    w = np.zeros((ni, nj, 5))
    w[..., 0] = 1.0
    w[..., 1] = 1.0 + 0.3 * xc - 0.5 * yc
    w[..., 2] = 2.0 * xc - 0.3 * yc
    w[..., 3] = fs.p_inf
    w[..., 4] = 2e-5
    q = to_conserved(w)
    res = np.zeros_like(q)
    op(q, geo, res)
    inner = np.zeros((ni, nj), dtype=bool)
    inner[3:-3, 3:-3] = True
    facts = {"nu": op.mu[2:-2, 2:-2] / 1.0, "d": yc, "a2": 1.4 * fs.p_inf, "nut": 2e-5}
    return res[..., 4] / geo.vol, inner, facts


def test_variants_change_the_residual_by_their_closed_forms() -> None:
    """Through `ViscousResidual` (Green-Gauss gradients exact for a linear field on a uniform
    grid): SA's source is the TMR formula at Omega = |vx - uy| = 2.5; SA-comp's residual
    exceeds SA's by rho c5 nu~^2 |grad u|^2 / a^2 (Spalart 2000, c5 = 3.5); SA-R's is the TMR
    formula at S_p = Omega + 2 min(0, S - Omega), S = sqrt(2 (0.3^2 + 0.3^2) + 1.5^2) < Omega
    (Dacles-Mariani et al. 1995)."""
    base, inner, f = _linear_flow_sa_residual("sa")
    nu, d = f["nu"][inner], f["d"][inner]
    nut = np.full(nu.shape, f["nut"])
    p_ref, d_ref = reference_sa(nut, nu, 2.5, d)
    assert np.allclose(-base[inner], p_ref - d_ref, rtol=1e-9)
    comp, _, _ = _linear_flow_sa_residual("sa-comp")
    grad_sq = 0.3**2 + 0.5**2 + 2.0**2 + 0.3**2
    expected = 3.5 * f["nut"] ** 2 * grad_sq / f["a2"]
    assert np.allclose((comp - base)[inner], expected, rtol=1e-10)
    rot, _, _ = _linear_flow_sa_residual("sa-r")
    s_p = 2.5 + 2.0 * (math.sqrt(2 * (0.3**2 + 0.3**2) + 1.5**2) - 2.5)
    p_ref, d_ref = reference_sa(nut, nu, s_p, d)
    assert np.allclose(-rot[inner], p_ref - d_ref, rtol=1e-9)
    assert np.all(rot[inner] > base[inner])  # less production, larger residual R = -V (P - D)


def test_rotation_correction_lowers_production_in_a_vortex_core() -> None:
    """Solid-body rotation u = -y, v = x (S = 0): SA-R's source is the SA one evaluated at
    S_p = -Omega (production a sink), i.e. below SA's."""
    nu, nut, d = 1e-6, 5e-5, 0.05
    p_sa, d_sa, _ = sa_source(nut, nu, production_rate(0.0, -1.0, 1.0, 0.0, 0.0), d)
    p_r, d_r, _ = sa_source(nut, nu, production_rate(0.0, -1.0, 1.0, 0.0, 2.0), d)
    assert p_sa > 0.0 > p_r
    assert p_r - d_r < p_sa - d_sa


def test_negative_branch_is_sa_neg() -> None:
    nu, omega, d, nut = 1e-6, 50.0, 1e-3, -2e-6
    p, dest, _ = sa_source(nut, nu, omega, d)
    assert p == pytest.approx(CB1 * (1 - CT3) * omega * nut, rel=1e-14)
    assert dest == pytest.approx(-CW1 * (nut / d) ** 2, rel=1e-14)
    assert eddy_viscosity(1.0, nut, nu) == 0.0
    chi = nut / nu
    fn = (CN1 + chi**3) / (CN1 - chi**3)
    assert diffusion_coefficient(1.0, nut, nu) == pytest.approx(nu + nut * fn, rel=1e-14)
    assert diffusion_coefficient(1.0, nu, nu) == pytest.approx(2 * nu, rel=1e-14)


def test_eddy_viscosity_closed_form() -> None:
    # chi = cv1 gives fv1 = 1/2
    assert eddy_viscosity(1.3, 7.1e-5, 1.3e-5) == pytest.approx(1.3 * 7.1e-5 / 2, rel=1e-14)


def test_log_law_is_an_equilibrium_pointwise() -> None:
    """nu~ = kappa u_tau y, Omega = u_tau / (kappa y), chi >> 1: r = 1, fw = 1, and
    P - D + (1/sigma)(nu~'^2 (1 + cb2)) = u_tau^2 (cb1 - cw1 kappa^2 + (1 + cb2)/sigma) = 0."""
    u_tau = 0.04
    for y in (1e-4, 1e-3, 1e-2):
        nut = KAPPA * u_tau * y
        p, dest, _ = sa_source(nut, 1e-12, u_tau / (KAPPA * y), y)
        diffusion = (1 + CB2) / SIGMA * (KAPPA * u_tau) ** 2
        assert p == pytest.approx(CB1 * u_tau**2, rel=1e-5)  # fv2 ~ 1/chi, ft2 ~ 0
        assert p - dest + diffusion == pytest.approx(0.0, abs=1e-5 * p)


def _log_law_residual(nj: int) -> float:
    """Largest |SA residual| / (V cb1 u_tau^2) in the log layer of a stretched wall grid."""
    mach, u_tau, re = 0.3, 0.04, 1e12
    ni = 8
    ys = geometric_distribution(nj, 1e-5, 0.5)
    xs = np.linspace(0.0, 0.2, ni + 1)
    x, y = (np.ascontiguousarray(a) for a in np.meshgrid(xs, ys, indexing="ij"))
    geo = FvGeometry.from_nodes(x, y, np.full(ni, WALL, dtype=np.int8))
    fs = Nondim(mach, 0.0)
    op = ViscousResidual(
        geo.shape, fs.primitive(), mach=mach, reynolds=re, t_inf=288.15, turbulence="sa"
    )
    yc = geo.metrics.centre[..., 1]
    w = np.zeros((ni, nj, 5))
    w[..., 0] = 1.0
    w[..., 1] = u_tau / KAPPA * np.log(yc / 1e-5) + 1.0
    w[..., 3] = fs.p_inf
    w[..., 4] = KAPPA * u_tau * yc
    q = to_conserved(w)
    res = np.zeros_like(q)
    op(q, geo, res)
    sa = res[..., 4] / geo.vol
    layer = (yc > 3e-4) & (yc < 0.05)
    layer[:3] = False  # away from the inflow / outflow far field
    layer[-3:] = False
    assert layer.sum() > 20
    return float(np.max(np.abs(sa[layer])) / (CB1 * u_tau**2))


def test_log_law_is_an_equilibrium_of_the_discrete_residual() -> None:
    """The same balance through `ViscousResidual` (sources from Green-Gauss vorticity, face
    diffusion, cb2 term) with u = u_tau/kappa ln(y / y0) + 1, nu~ = kappa u_tau y and
    nu << nu~: the SA residual relative to the production falls with the wall-normal
    spacing (stretching ratio 1.13 -> 1.06) and is below 1.5 % on the finer grid."""
    coarse, fine = _log_law_residual(96), _log_law_residual(192)
    assert fine < 0.5 * coarse
    assert fine < 0.015


def test_rans_stepper_moves_the_wall_and_restarts_bit_identically(tmp_path) -> None:
    """CfdStepper with model rans-sa: 5 variables, nu~_inf = 3 nu_inf in the far field, a y+ ~ 1
    wall spacing; wall distance follows the deflected aileron; a checkpoint restart continues
    bit-identically."""
    cfg = CfdConfig(
        model="rans-sa", grid="coarse", steady_max_iter=8, subiter_max=3, implicit="line",
        cfl_start=1.0, cfl_max=5.0,
    )  # fmt: skip
    st = CfdStepper(cfg)
    assert st.q.shape[2] == 5
    assert st.far.w[0, 4] == pytest.approx(3.0 / cfg.reynolds, rel=1e-14)
    g, i = st.grid, st.grid.i_le
    first = math.hypot(g.x[i, 1] - g.x[i, 0], g.y[i, 1] - g.y[i, 0])
    assert first == pytest.approx(turbulent_wall_spacing(cfg.reynolds), rel=1e-6)
    d0 = st.op.wall_distance.distance.copy()
    st.advance(math.radians(2.0))
    assert not np.array_equal(d0, st.op.wall_distance.distance)
    path = tmp_path / "rans.h5"
    st.save_checkpoint(path)
    restored = CfdStepper.from_checkpoint(path)
    a = [st.advance(math.radians(d)).CMH for d in (3.0, 4.0)]
    b = [restored.advance(math.radians(d)).CMH for d in (3.0, 4.0)]
    assert a == b
    assert np.array_equal(st.q, restored.q)


def test_sa_variant_is_checked() -> None:
    """An unknown variant names itself and the known ones; a variant needs the RANS model."""
    with pytest.raises(ConfigError, match="'sa-foo' is not known: choose one of sa, sa-noft2"):
        CfdConfig(model="rans-sa", sa_variant="sa-foo")
    with pytest.raises(ConfigError, match="needs model 'rans-sa'"):
        CfdConfig(model="euler", sa_variant="sa-noft2")
