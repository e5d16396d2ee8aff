"""Moving mesh: swept areas close on every cell, and the BDF2 (BDF1) GCL keeps a uniform flow
uniform on a moving, deforming grid to round-off (and fails without the GCL-consistent grid
fluxes); the hinge equation's BDF2 and BDF1 integrators against closed forms."""

import math

import numpy as np
import pytest

from solver.aeroelastic import FreeAileron
from solver.ale import MovingMesh, swept_areas_into
from solver.integrators import DualTime, PseudoTimeSettings
from solver.metrics import compute_metrics
from solver.residual import Residual
from solver.state import Nondim
from tests.cfd_testgrids import box_geometry, distorted_box

FS = Nondim(mach=0.6, alpha_deg=10.0)


def moved(x, y, t):
    """A smooth, non-rigid motion of all nodes (boundaries included)."""
    return (
        x + 0.08 * math.sin(3.0 * t) * np.sin(np.pi * y) + 0.02 * t,
        y + 0.05 * math.sin(2.0 * t + 1.0) * np.sin(0.5 * np.pi * x),
    )


def test_swept_areas_add_up_to_volume_change() -> None:
    x0, y0 = distorted_box(12, 9)
    x1, y1 = moved(x0, y0, 0.7)
    ni, nj = 12, 9
    ai, aj = np.zeros((ni + 1, nj)), np.zeros((ni, nj + 1))
    swept_areas_into(x0, y0, x1, y1, ai, aj)
    dv = compute_metrics(x1, y1).area - compute_metrics(x0, y0).area
    np.testing.assert_allclose(ai[1:] - ai[:-1] + aj[:, 1:] - aj[:, :-1], dv, atol=1e-15)
    # a pure translation along +x sweeps +dx * face height on i-faces of a box
    xs, ys = np.meshgrid(np.linspace(0, 1, 4), np.linspace(0, 1, 3), indexing="ij")
    ai, aj = np.zeros((4, 2)), np.zeros((3, 3))
    swept_areas_into(xs, ys, xs + 0.1, ys, ai, aj)
    np.testing.assert_allclose(ai, 0.05)
    np.testing.assert_allclose(aj, 0.0, atol=1e-16)


def run_uniform_flow(gcl: bool, scheme: str = "bdf2") -> float:
    x0, y0 = distorted_box(20, 12)
    geo = box_geometry(x0, y0)
    q = FS.uniform_state(*geo.shape)
    op = Residual(geo.shape, FS.primitive())
    settings = PseudoTimeSettings(subiter_max=5)
    dual = DualTime(q, geo.vol, settings, parallel=False, scheme=scheme)
    mesh = MovingMesh(x0, y0, scheme)
    dt = 0.135
    for n in range(1, 8):
        x1, y1 = moved(x0, y0, n * dt)
        mesh.set_trial_nodes(x1, y1, dt, geo)
        if not gcl:  # the other scheme's swept fluxes: violates this scheme's discrete GCL
            if scheme == "bdf2":
                geo.wi[...] = mesh.ai_new / dt
                geo.wj[...] = mesh.aj_new / dt
            else:
                geo.wi[...] = (3.0 * mesh.ai_new - mesh.ai_old) / (2.0 * dt)
                geo.wj[...] = (3.0 * mesh.aj_new - mesh.aj_old) / (2.0 * dt)
        dual.step(q, geo, op, dt)
        dual.accept(q, geo.vol)
        mesh.accept(x1, y1)
    return float(np.max(np.abs(q - FS.conserved()) / np.abs(FS.conserved())))


@pytest.mark.parametrize("scheme", ["bdf2", "bdf1"])
def test_gcl_uniform_flow_stays_uniform_on_moving_mesh(scheme) -> None:
    assert run_uniform_flow(gcl=True, scheme=scheme) < 1e-12
    assert run_uniform_flow(gcl=False, scheme=scheme) > 1e-5


def test_free_aileron_bdf1_is_implicit_euler() -> None:
    """BDF1 on I delta'' + k delta = 0: implicit Euler multiplies w = omega delta + i delta'
    by 1 / (1 + i omega dt) per step (w_1 (1 + i omega dt) = w_0 from delta_1 - dt delta'_1 =
    delta_0, delta'_1 + dt omega^2 delta_1 = delta'_0), so the energy omega^2 delta^2 +
    delta'^2 falls by exactly 1 / (1 + omega^2 dt^2) per step; its error is first order."""
    inertia, k, dt = 0.554, 2.0e4, 5e-4
    omega = math.sqrt(k / inertia)
    a = FreeAileron(inertia=inertia, stiffness=k, delta_start=0.05, q_inf=4.0e4, scheme="bdf1")
    for _ in range(200):
        a.accept(a.delta_next(0.0, dt), dt)
    energy = (omega * a.delta_n) ** 2 + a.omega_n**2
    expected = (omega * 0.05) ** 2 * (1.0 + (omega * dt) ** 2) ** -200
    assert energy == pytest.approx(expected, rel=1e-11)

    def error(step: float) -> float:
        b = FreeAileron(inertia=inertia, stiffness=k, delta_start=0.05, q_inf=4.0e4, scheme="bdf1")
        for _ in range(round(0.02 / step)):
            b.accept(b.delta_next(0.0, step), step)
        return abs(b.delta_n - 0.05 * math.cos(omega * 0.02))

    assert 1.7 < error(1e-4) / error(5e-5) < 2.3


def test_free_aileron_bdf2_oscillator_converges_at_second_order() -> None:
    """I delta'' + k delta = M with M = -K_a delta (an aerodynamic spring): delta(t) =
    delta0 cos(omega t), omega^2 = (k + K_a) / I; the BDF2 error falls by ~4 per halving when
    the history level t = -dt is the exact solution (a static past, the default start, is a
    held aileron released at t = 0 and costs one first-order start-up error)."""
    ka = 2.0e4
    omega = math.sqrt((1000.0 + ka) / 0.554)

    def error(dt: float) -> float:
        a = FreeAileron(inertia=0.554, stiffness=1000.0, delta_start=0.05, q_inf=4.0e4)
        a.delta_nm1 = 0.05 * math.cos(omega * dt)
        a.omega_nm1 = 0.05 * omega * math.sin(omega * dt)
        t_end = 0.02
        n = round(t_end / dt)
        for _ in range(n):  # fixed point over the coupling as in the sub-iterations
            d = a.delta_n
            for _ in range(60):
                d = a.delta_next(-ka * d, dt)
            a.accept(d, dt)
        return abs(a.delta_n - 0.05 * math.cos(omega * t_end))

    e1, e2, e3 = error(2e-4), error(1e-4), error(5e-5)
    assert 3.0 < e1 / e2 < 5.0 and 3.5 < e2 / e3 < 4.5
