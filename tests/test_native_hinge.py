"""The native (C) hinge FMU: the exact held-moment step of eq. 4 (`cosim.coupling.hinge_dynamics`),
outputs already defined in initialization mode, bad parameters as FMI errors, and the buzz
loop with it equal to the loop with the pythonfmu hinge FMU."""

import numpy as np
import pytest
from native_tiny_rom import train_tiny_rom

from cosim.coupling.buzz import run_buzz
from cosim.coupling.fmu_instance import FmuCallError, FmuInstance
from cosim.coupling.hinge_dynamics import hinge_step
from cosim.export.fmi import validate
from cosim.export.fmu_build import build_fmu
from cosim.export.native_hinge import build_native_hinge_fmu
from cosim.export.native_rom import build_native_rom_fmu
from solver.errors import ConfigError


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("native_hinge")
    hinge = build_native_hinge_fmu(folder / "hinge_native.fmu", parameters={"delta_start": 0.05})
    return hinge, folder


@pytest.mark.parametrize("stiffness", [0.0, 250.0])
def test_steps_are_the_exact_held_moment_solution(fmus, stiffness) -> None:
    hinge, _ = fmus
    assert validate(hinge) == []
    h, q, inertia = 5e-4, 47.5e3, 0.554
    moments = 0.01 * np.sin(np.arange(300) * 0.05)
    with FmuInstance(hinge, "hinge") as inst:
        inst.set_parameters({"k": stiffness, "q_inf": q, "delta_dot_start": 0.3})
        inst.setup_experiment(0.0)
        inst.enter_initialization_mode()
        # defined before the initialization ends: a container FMU reads them there
        assert inst.get_real([inst.vr("delta"), inst.vr("delta_dot")]) == [0.05, 0.3]
        inst.exit_initialization_mode()
        d, v = 0.05, 0.3
        for n, c_mh in enumerate(moments):
            inst.set_scalar(inst.vr("C_MH"), c_mh)
            inst.do_step(n * h, h)
            d, v = hinge_step(d, v, c_mh * q, inertia, stiffness, h)
            got = inst.get_real([inst.vr("delta"), inst.vr("delta_dot"), inst.vr("M_H")])
            np.testing.assert_allclose(got, [d, v, c_mh * q], rtol=1e-14, atol=1e-300)


def test_bad_parameters_are_errors(fmus) -> None:
    hinge, _ = fmus
    with FmuInstance(hinge, "hinge") as inst:
        inst.set_parameters({"I_H": 0.0})
        with pytest.raises(FmuCallError, match=r"I_H=0 kg m\^2 is not allowed: need I_H > 0"):
            inst.initialize(0.0)
    with pytest.raises(ConfigError, match="not known"):
        build_native_hinge_fmu(fmus[1] / "x.fmu", parameters={"mass": 1.0})


def test_buzz_loop_equals_the_loop_with_the_pythonfmu_hinge(fmus) -> None:
    hinge, folder = fmus
    train_tiny_rom(folder / "rom.h5")
    aero = build_native_rom_fmu(folder / "rom.h5", folder / "rom_native.fmu")
    python_hinge = build_fmu("hinge", folder / "hinge.fmu")
    for scheme in ("gauss-seidel", "jacobi"):
        a = run_buzz(aero, t_end=0.05, scheme=scheme, hinge_fmu=python_hinge)
        b = run_buzz(aero, t_end=0.05, scheme=scheme, hinge_fmu=hinge)
        assert a.status == b.status == "completed"
        for name in a.values:
            np.testing.assert_allclose(b[name], a[name], rtol=1e-13, atol=1e-300)
