"""The master on the hinge FMU + linear aerodynamics C_MH = -a delta - b delta_dot against the
closed-form damped oscillator

    I delta'' + c delta' + K delta = 0,  c = b q c_ref^2,  K = k + a q c_ref^2,
    delta(t) = delta_0 e^(-zeta w t) (cos w_d t + zeta w / w_d sin w_d t)

and the observed order of the coupling error in the step h (the hinge integrates exactly for
the moment held over a step, so all error is coupling error): holding the latest moment is
first order (error ~ h) for Gauss-Seidel, Jacobi and the iterated coupling; holding the
moment predicted at mid-step is second order for Gauss-Seidel and the iterated coupling."""

import numpy as np
import pytest

from cosim.coupling.hinge_dynamics import damped_free_response
from cosim.coupling.master import Connection, FmuSpec, MasterOptions, cosimulate
from cosim.export.fmu_build import build_fmu

I_H, Q, A, B, D0 = 0.554, 47.5e3, 0.05, 1e-4, 0.07
STEPS = (4e-4, 2e-4, 1e-4)
T_END = 0.2


def closed_form(t: np.ndarray) -> np.ndarray:
    return damped_free_response(t, D0, I_H, B * Q, A * Q)


@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    folder = tmp_path_factory.mktemp("linear")
    hinge = build_fmu("hinge", folder / "hinge.fmu")
    aero = build_fmu("linear-aero", folder / "aero.fmu")
    fmus = [
        FmuSpec("hinge", hinge, {"delta_start": D0, "q_inf": Q, "I_H": I_H}),
        FmuSpec("aero", aero, {"a": A, "b": B}),
    ]
    connections = [
        Connection("hinge.delta", "aero.delta"),
        Connection("hinge.delta_dot", "aero.delta_dot"),
        Connection("aero.C_MH", "hinge.C_MH"),
    ]
    return fmus, connections


def errors(
    loop, scheme: str, iterate: bool = False, hold: str = "value", steps=STEPS, t_end=T_END
) -> np.ndarray:
    fmus, connections = loop
    connections = [*connections[:2], Connection("aero.C_MH", "hinge.C_MH", hold=hold)]
    out = []
    for h in steps:
        result = cosimulate(
            fmus,
            connections,
            MasterOptions(
                t_end=t_end,
                step=h,
                scheme=scheme,
                iterate=iterate,
                tolerance=1e-13,
                max_iterations=50,
            ),
        )
        assert result.status == "completed", result.message
        out.append(np.max(np.abs(result["hinge.delta"] - closed_form(result.time))))
    return np.array(out)


def test_linear_aero_fmu_validates(loop) -> None:
    from cosim.export.fmi import validate

    fmus, _ = loop
    assert [validate(f.path) for f in fmus] == [[], []]


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_coupling_error_is_first_order_in_the_step(loop, scheme: str) -> None:
    err = errors(loop, scheme)
    order = np.log2(err[:-1] / err[1:])
    assert np.all((order > 0.9) & (order < 1.2)), order
    assert err[-1] < 0.05 * D0


def test_jacobi_lags_more_than_gauss_seidel(loop) -> None:
    # Jacobi feeds the hinge the moment of delta(t_{n-1}): one more step of delay
    assert errors(loop, "jacobi")[-1] > 2.0 * errors(loop, "gauss-seidel")[-1]


def test_iterated_coupling_converges_and_removes_the_jacobi_lag(loop) -> None:
    fmus, connections = loop
    options = MasterOptions(
        t_end=0.05, step=2e-4, scheme="jacobi", iterate=True, tolerance=1e-13, max_iterations=30
    )
    jacobi = cosimulate(fmus, connections, options)
    gauss = cosimulate(
        fmus, connections, MasterOptions(**{**options.__dict__, "scheme": "gauss-seidel"})
    )
    assert jacobi.status == gauss.status == "completed"
    assert np.all(jacobi.iterations >= 2) and np.all(jacobi.iterations < 30)
    # converged iterates are the same fixed point whatever the sweep order
    np.testing.assert_allclose(jacobi["hinge.delta"], gauss["hinge.delta"], atol=1e-12)
    err = np.max(np.abs(jacobi["hinge.delta"] - closed_form(jacobi.time)))
    plain = cosimulate(fmus, connections, MasterOptions(t_end=0.05, step=2e-4, scheme="jacobi"))
    assert err < 0.5 * np.max(np.abs(plain["hinge.delta"] - closed_form(plain.time)))


@pytest.mark.parametrize(("scheme", "iterate"), [("gauss-seidel", False), ("jacobi", True)])
def test_midpoint_hold_of_the_moment_is_second_order(loop, scheme: str, iterate: bool) -> None:
    # the hinge holds C_MH at t_n + h/2 (extrapolated, or averaged with the iterate at t_n+1)
    t_end = 0.05 if iterate else T_END  # iterations cost passes: a shorter run
    err = errors(loop, scheme, iterate, hold="midpoint", t_end=t_end)
    order = np.log2(err[:-1] / err[1:])
    assert np.all((order > 1.9) & (order < 2.2)), order
    assert err[-1] < 0.05 * errors(loop, scheme, iterate, steps=STEPS[-1:], t_end=t_end)[-1]


def test_midpoint_hold_cannot_mend_the_jacobi_lag(loop) -> None:
    err = errors(loop, "jacobi", hold="midpoint")
    assert np.all(np.log2(err[:-1] / err[1:]) < 1.3)
