"""The CFD FMU: validation and parameters (fast); co-simulation with the hinge FMU against the
solver stepped by hand and against the solver's monolithic free-aileron run (slow)."""

import math

import numpy as np
import pytest

from cosim.coupling.fmu_instance import FmuCallError, FmuInstance
from cosim.coupling.hinge_dynamics import hinge_step
from cosim.coupling.master import Connection, FmuSpec, MasterOptions, cosimulate
from cosim.export.fmi import validate
from cosim.export.fmu_build import build_fmu
from tests.fmu_state_check import assert_state_round_trip

DELTA0 = math.radians(4.0)

ONE_DEG = math.radians(1.0)  # rad: the FMU's alpha is SI


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cfd")
    return (
        build_fmu("cfd", folder / "cfd.fmu", parameters={"mach": 0.82, "alpha": -ONE_DEG}),
        build_fmu("hinge", folder / "hinge.fmu"),
    )


def test_cfd_fmu_validates_and_names_its_case(fmus) -> None:
    from fmpy import read_model_description

    cfd, _ = fmus
    assert validate(cfd) == []
    md = read_model_description(str(cfd))
    start = {v.name: v.start for v in md.modelVariables}
    assert start["airfoil"] == "naca651213" and start["grid"] == "coarse"
    assert float(start["mach"]) == 0.82 and float(md.defaultExperiment.stepSize) == 5e-4
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert outputs == ["C_MH", "CL", "CD", "CM"]


def test_a_bad_case_is_an_fmi_error_not_a_crash(fmus) -> None:
    cfd, _ = fmus
    with FmuInstance(cfd, "cfd") as inst:
        inst.set_parameters({"mach": 1.5})
        with pytest.raises(FmuCallError, match=r"fmi2ExitInitializationMode.*status 3.*mach=1\.5"):
            inst.initialize(0.0)


def test_cfd_fmu_with_the_rans_sa_model_validates(tmp_path) -> None:
    from fmpy import read_model_description

    cfd = build_fmu("cfd", tmp_path / "cfd_rans.fmu", parameters={"model": "rans-sa"})
    assert validate(cfd) == []
    md = read_model_description(str(cfd))
    variables = {v.name: v for v in md.modelVariables}
    assert variables["model"].start == "rans-sa" and variables["model"].type == "String"
    assert "skin friction for rans-sa" in variables["CD"].description


@pytest.mark.slow
def test_rans_sa_cfd_fmu_step_is_the_rans_solver_step(tmp_path) -> None:
    # about 3 min: the steady URANS-SA start on the coarse grid, in the FMU and by hand
    from solver.stepper import CfdConfig, CfdStepper

    cfd = build_fmu("cfd", tmp_path / "cfd_rans.fmu", parameters={"model": "rans-sa"})
    with FmuInstance(cfd, "cfd") as inst:
        inst.set_parameters({"delta": DELTA0})
        inst.initialize(0.0)
        inst.set_scalar(inst.vr("delta"), DELTA0 - 1e-3)
        inst.do_step(0.0, 5e-4)
        stepped = inst.get_real([inst.vr(name) for name in ("C_MH", "CL", "CD", "CM")])
    loads = CfdStepper(CfdConfig(model="rans-sa", delta_start=DELTA0)).advance(DELTA0 - 1e-3)
    assert stepped == [loads.CMH, loads.CL, loads.CD, loads.CM]


def test_a_bad_flow_model_is_an_fmi_error_naming_it(fmus) -> None:
    cfd, _ = fmus
    with FmuInstance(cfd, "cfd") as inst:
        inst.set_parameters({"model": "rans-x"})
        with pytest.raises(FmuCallError, match=r"fmi2ExitInitializationMode.*model='rans-x'"):
            inst.initialize(0.0)
        errors = [message for status, message in inst.messages if status == 3]
        assert any("model='rans-x'" in m and "euler, rans-sa" in m for m in errors), errors
        # the instance lives on: a step is refused with the reason, not a crash
        with pytest.raises(FmuCallError, match=r"fmi2DoStep.*model='rans-x'"):
            inst.do_step(0.0, 5e-4)


def buzz(cfd, hinge, q_inf, t_end, step, **hinge_parameters):
    return cosimulate(
        [
            FmuSpec("hinge", hinge, {"delta_start": DELTA0, "q_inf": q_inf, **hinge_parameters}),
            FmuSpec("aero", cfd, {"dt": step}),
        ],
        [Connection("hinge.delta", "aero.delta"), Connection("aero.C_MH", "hinge.C_MH")],
        MasterOptions(t_end=t_end, step=step),
    )


@pytest.mark.slow
def test_cfd_fmu_loop_is_the_solver_stepped_by_hand(fmus) -> None:
    from solver.freestream import FreeStream
    from solver.stepper import CfdConfig, CfdStepper

    cfd, hinge = fmus
    q = FreeStream(0.82).q_inf
    result = buzz(cfd, hinge, q, 0.004, 5e-4)
    assert result.status == "completed", result.message
    st = CfdStepper(CfdConfig(delta_start=DELTA0))
    d, v, c_mh = DELTA0, 0.0, [st.loads.CMH]
    for _ in range(len(result.time) - 1):
        d, v = hinge_step(d, v, c_mh[-1] * q, 0.554, 0.0, 5e-4)
        c_mh.append(st.advance(d).CMH)
    np.testing.assert_array_equal(result["aero.C_MH"], c_mh)


@pytest.mark.slow
def test_cfd_cosimulation_converges_to_the_monolithic_free_run(fmus) -> None:
    # Both are first order in h at the start (co-simulation: the moment held over a step;
    # the monolithic run: BDF2 from a static past), so their gap at t = 5 ms shrinks ~ h.
    from solver.aeroelastic import FreeAileron
    from solver.freestream import FreeStream
    from solver.stepper import CfdConfig, CfdStepper

    cfd, hinge = fmus
    q = FreeStream(0.82).q_inf
    gaps = []
    for h in (5e-4, 2.5e-4):
        n = round(0.005 / h)
        result = buzz(cfd, hinge, q, n * h, h)
        st = CfdStepper(CfdConfig(delta_start=DELTA0, dt=h))
        aileron = FreeAileron(inertia=0.554, stiffness=0.0, delta_start=DELTA0, q_inf=q)
        for _ in range(n):
            st.advance_free(aileron)
        moved = DELTA0 - st.delta
        gaps.append(abs(result["hinge.delta"][-1] - st.delta) / moved)
    assert gaps[1] < 0.7 * gaps[0] and gaps[1] < 0.1, gaps


@pytest.mark.slow
def test_cfd_fmu_state_round_trip_holds_the_flow_field(fmus) -> None:
    cfd, _ = fmus
    with FmuInstance(cfd, "cfd") as inst:
        inst.set_parameters({"delta": DELTA0})
        inst.initialize(0.0)
        d, c = inst.vr("delta"), inst.vr("C_MH")

        def run(n0: int) -> list[float]:
            out = []
            for n in range(n0, n0 + 3):
                inst.set_scalar(d, DELTA0 - 1e-3 * n)
                inst.do_step(n * 5e-4, 5e-4)
                out.append(inst.get_scalar(c))
            return out

        assert_state_round_trip(inst, run, 3)


def test_buzzsim_cosim_passes_the_cfd_model_to_the_fmu(tmp_path, monkeypatch) -> None:
    from typer.testing import CliRunner

    from cosim.cli.main import app

    monkeypatch.setenv("BUZZSIM_CACHE", str(tmp_path / "cache"))
    args = ["cosim", "--aero", "cfd", "--cfd-model", "rans-x", "--t-end", "0.001"]
    result = CliRunner().invoke(app, [*args, "--no-progress", "-o", str(tmp_path / "r.h5")])
    assert result.exit_code == 1
    text = " ".join(result.output.split())  # rich wraps long lines
    assert "model='rans-x'" in text and "choose one of euler, rans-sa" in text
