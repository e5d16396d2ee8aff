"""Hinge dynamics (eq. 4): the exact step against closed forms and an independent ODE solve;
the hinge FMU: fmpy validate, units, full state round trip, bad parameters via FMI status."""

import math
import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cosim.coupling.fmu_instance import FmuCallError, FmuInstance
from cosim.coupling.hinge_dynamics import hinge_step
from cosim.export.fmi import validate
from cosim.export.fmu_build import build_fmu
from solver.errors import ConfigError

I_H = 0.554  # kg m^2, Zahn & Breitsamter 2020, Section 4.2.2


def test_free_rotation_is_the_constant_acceleration_polynomial() -> None:
    # k = 0: delta(h) = delta0 + v0 h + M h^2 / (2 I), v(h) = v0 + M h / I
    d0, v0, moment, h = 0.07, -1.3, 125.0, 3e-3
    d, v = hinge_step(d0, v0, moment, I_H, 0.0, h)
    assert d == pytest.approx(d0 + v0 * h + moment * h**2 / (2 * I_H), rel=1e-14)
    assert v == pytest.approx(v0 + moment * h / I_H, rel=1e-14)


@pytest.mark.parametrize("stiffness", [1e-9, 50.0, 4.0e4])
def test_spring_step_matches_an_independent_ode_solution(stiffness: float) -> None:
    d0, v0, moment, h = 0.05, 2.0, -300.0, 0.02

    def rhs(t, x):
        return [x[1], (moment - stiffness * x[0]) / I_H]

    ref = solve_ivp(rhs, (0.0, h), [d0, v0], method="DOP853", rtol=1e-13, atol=1e-15).y[:, -1]
    d, v = hinge_step(d0, v0, moment, I_H, stiffness, h)
    assert d == pytest.approx(ref[0], rel=1e-10, abs=1e-14)
    assert v == pytest.approx(ref[1], rel=1e-10, abs=1e-12)


def test_exact_steps_compose_and_conserve_energy() -> None:
    # exactness: 1000 steps of h/1000 give the one step of h; with M = 0 the energy
    # I v^2 / 2 + k d^2 / 2 is conserved to round-off.
    k, h = 900.0, 0.3
    state = (0.1, 0.0)
    for _ in range(1000):
        state = hinge_step(*state, 0.0, I_H, k, h / 1000)
    one = hinge_step(0.1, 0.0, 0.0, I_H, k, h)
    assert state == pytest.approx(one, rel=1e-11, abs=1e-13)
    energy = 0.5 * I_H * state[1] ** 2 + 0.5 * k * state[0] ** 2
    assert energy == pytest.approx(0.5 * k * 0.1**2, rel=1e-12)


def test_small_stiffness_joins_the_free_rotation_smoothly() -> None:
    free = hinge_step(0.02, 0.5, 40.0, I_H, 0.0, 5e-4)
    soft = hinge_step(0.02, 0.5, 40.0, I_H, 1e-12, 5e-4)
    assert soft == pytest.approx(free, rel=1e-11)


@pytest.fixture(scope="module")
def hinge_fmu(tmp_path_factory) -> str:
    path = tmp_path_factory.mktemp("hinge") / "hinge.fmu"
    return str(build_fmu("hinge", path, parameters={"delta_start": 0.07, "q_inf": 47.5e3}))


def test_hinge_fmu_validates_and_declares_si_units(hinge_fmu: str) -> None:
    from fmpy import read_model_description

    assert validate(hinge_fmu) == []
    md = read_model_description(hinge_fmu)
    units = {v.name: v.unit for v in md.modelVariables}
    assert units == {
        "I_H": "kg.m2",
        "k": "N.m/rad",
        "delta_start": "rad",
        "delta_dot_start": "rad/s",
        "q_inf": "Pa",
        "c_ref": "m",
        "C_MH": "1",
        "delta": "rad",
        "delta_dot": "rad/s",
        "M_H": "N.m/m",
    }
    start = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    assert float(start["delta_start"]) == pytest.approx(0.07)
    assert float(md.defaultExperiment.stepSize) == pytest.approx(5e-4)


def test_hinge_fmu_steps_exactly_and_restores_its_state(hinge_fmu: str) -> None:
    with FmuInstance(hinge_fmu, "hinge") as fmu:
        fmu.initialize(0.0)
        vr = {n: fmu.vr(n) for n in ("C_MH", "delta", "delta_dot", "M_H")}
        assert fmu.get_scalar(vr["delta"]) == pytest.approx(0.07)
        fmu.set_scalar(vr["C_MH"], -0.01)
        fmu.do_step(0.0, 1e-3)
        moment = -0.01 * 47.5e3
        d, v = hinge_step(0.07, 0.0, moment, I_H, 0.0, 1e-3)
        assert fmu.get_scalar(vr["delta"]) == pytest.approx(d, rel=1e-14)
        assert fmu.get_scalar(vr["M_H"]) == pytest.approx(moment, rel=1e-14)
        state = fmu.get_state()
        blob = fmu.serialize_state(state)
        fmu.do_step(1e-3, 1e-3)
        after = [fmu.get_scalar(vr["delta"]), fmu.get_scalar(vr["delta_dot"])]
        fmu.set_state(state)
        assert fmu.get_scalar(vr["delta"]) == pytest.approx(d, rel=1e-15)
        fmu.do_step(1e-3, 1e-3)
        assert [fmu.get_scalar(vr["delta"]), fmu.get_scalar(vr["delta_dot"])] == after
        restored = fmu.deserialize_state(blob)
        fmu.set_state(restored)
        assert fmu.get_scalar(vr["delta_dot"]) == pytest.approx(v, rel=1e-15)
        fmu.free_state(state)
        fmu.free_state(restored)


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("I_H", -1.0, r"I_H=-1\.0 kg m\^2 .* need I_H > 0"),
        ("I_H", 0.0, r"I_H=0\.0 .* need I_H > 0"),
        ("k", -2.0, r"k=-2\.0 N m/rad .* need k >= 0"),
        ("q_inf", math.nan, r"q_inf=nan Pa .* need a finite q_inf >= 0"),
        ("c_ref", 0.0, r"c_ref=0\.0 m .* need a finite c_ref > 0"),
    ],
)
def test_bad_parameter_is_an_fmi_error_at_initialization_naming_the_value(
    hinge_fmu: str, name: str, value: float, message: str
) -> None:
    with FmuInstance(hinge_fmu, "hinge") as fmu:
        fmu.set_parameters({name: value})
        with pytest.raises(FmuCallError, match=r"fmi2ExitInitializationMode.*status 3") as info:
            fmu.initialize(0.0)
        assert re.search(message, str(info.value))


def test_check_of_parameters_names_the_allowed_range() -> None:
    from cosim.coupling.hinge_dynamics import check_hinge_parameters

    with pytest.raises(ConfigError, match=r"k=-2\.0 N m/rad .* need k >= 0"):
        check_hinge_parameters(I_H, -2.0)
    with pytest.raises(ConfigError, match="I_H=nan"):
        check_hinge_parameters(math.nan, 0.0)
    assert np.isfinite(hinge_step(0.0, 0.0, 1.0, I_H, 0.0, 0.0)).all()


def test_damped_closed_form_solves_its_ode() -> None:
    from cosim.coupling.hinge_dynamics import damped_free_response

    inertia, damping, stiffness = 0.554, 4.75, 2375.0
    t = np.linspace(0.0, 0.3, 30001)
    d = damped_free_response(t, 0.07, inertia, damping, stiffness)
    dt = t[1] - t[0]
    v, acc = np.gradient(d, dt), np.gradient(np.gradient(d, dt), dt)
    residual = inertia * acc + damping * v + stiffness * d
    assert np.max(np.abs(residual[5:-5])) < 1e-4 * stiffness * 0.07
    assert d[0] == 0.07 and abs(v[1]) < 2.0 * stiffness * 0.07 / inertia * dt  # v(0) = 0
    with pytest.raises(ConfigError, match="not underdamped"):
        damped_free_response(t, 0.07, inertia, 1e3, stiffness)


def test_slave_class_never_raises_from_its_callbacks() -> None:
    # pythonfmu frees the instance twice when do_step raises: errors go to the FMI log
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fmu_sources"))
    from buzzsim_hinge_fmu import BuzzsimHinge

    slave = BuzzsimHinge(instance_name="h")
    slave.I_H = -1.0
    slave.exit_initialization_mode()
    assert slave.do_step(0.0, 5e-4) is False
    messages = [m.msg for m in slave.log_queue]
    assert any("I_H=-1.0" in m for m in messages)
    slave.I_H, slave._error = 0.554, None
    slave.exit_initialization_mode()
    slave.C_MH = "not a number"  # a failure inside the step itself
    assert slave.do_step(0.0, 5e-4) is False
    assert "TypeError" in slave.log_queue[-1].msg
