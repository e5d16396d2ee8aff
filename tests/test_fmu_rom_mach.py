"""The ROM FMU's `mach` parameter: a Mach-scheduled ROM runs at the loop's Mach number
(exactly its stepper at that schedule value), and a Mach number outside the training record is
refused through the FMI status and log, by the FMU itself (fmpy simulate) and by the loop."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

import rom
from cosim.coupling.buzz import run_buzz
from cosim.export.fmu_build import build_fmu
from rom.validity import RomValidityError
from rom.workflows import train_file
from tests.test_rom_schedule import scheduled_hammerstein

MACHS = (0.80, 0.82, 0.84)


#: fmpy simulate of a ROM FMU at a Mach number, in a process of its own (a pythonfmu FMU that
#: failed its initialization can crash a later load in the same process)
SIMULATE = """
import sys
from fmpy import simulate_fmu
mach, extrapolate = float(sys.argv[2]), sys.argv[3] == "1"
log = []
try:
    out = simulate_fmu(sys.argv[1], stop_time=0.005, logger=lambda *a: log.append(a[-1]),
                       start_values={"mach": mach, "allow_extrapolation": extrapolate})
    print("ran", bool((abs(out["C_MH"]) < 1).all()))
except Exception as exc:
    print("refused", type(exc).__name__)
print(" ".join(m.decode() for m in log), flush=True)
"""


def simulate(fmu, mach: float, extrapolate: bool) -> str:
    """stdout of SIMULATE: 'ran <outputs finite>' or 'refused ...', then the FMU's log."""
    args = [sys.executable, "-c", SIMULATE, str(fmu), str(mach), str(int(extrapolate))]
    return subprocess.run(args, capture_output=True, text=True, timeout=120).stdout


@pytest.fixture(scope="module")
def scheduled_fmu(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mach")
    files = []
    for i, mach in enumerate(MACHS):
        delta = np.radians(6.0) * rom.aprbs(2000, -1.0, 1.0, 3, 40, seed=i)
        # a restoring moment, so the free aileron stays within the trained range
        cmh = -0.002 * scheduled_hammerstein(delta / np.radians(6.0), (mach - 0.80) / 0.04)
        path = folder / f"m{mach}.h5"
        with h5py.File(path, "w") as f:
            g = f.create_group("history")
            g["t"], g["delta"], g["CMH"] = 5e-4 * np.arange(delta.size), delta, cmh
            f.attrs["settings"] = json.dumps({"cfd": {"mach": mach}})
        files.append(path)
    model_path = folder / "rom_mach.h5"
    train_file(files, model_path, input_delays=2, output_delays=2, n_monte_carlo=2,
               mlp_hidden=None, schedule="mach")  # fmt: skip
    fmu = build_fmu("rom", folder / "rom_mach.fmu", resources={"rom_model.h5": model_path})
    return rom.NfmMlpRom.load(model_path), fmu


def test_loop_runs_the_scheduled_rom_at_its_mach(scheduled_fmu) -> None:
    """Gauss-Seidel [hinge, aero], value hold: the ROM answers delta(t_n+1), so its C_MH is
    the model's stepper at the loop's Mach number fed the hinge's delta."""
    model, fmu = scheduled_fmu
    result = run_buzz(fmu, mach=0.83, delta_start_deg=2.0, t_end=0.02, moment_hold="value")
    assert result.status == "completed", result.message
    stepper = model.stepper(schedule=0.83)
    expected = [stepper.step(d)[0] for d in result["hinge.delta"]]
    np.testing.assert_allclose(result["aero.C_MH"], expected, rtol=0, atol=1e-15)
    other = model.stepper(schedule=0.81)
    assert abs(other.step(result["hinge.delta"][0])[0] - expected[0]) > 1e-6


def test_mach_outside_the_scheduled_range_is_refused(scheduled_fmu) -> None:
    _, fmu = scheduled_fmu
    with pytest.raises(RomValidityError, match=r"mach=0\.86.*0\.8\.\.0\.84"):
        run_buzz(fmu, mach=0.86, t_end=0.01)
    refused = simulate(fmu, 0.86, extrapolate=True)  # a scheduled ROM does not extrapolate
    assert refused.startswith("refused") and "mach=0.86" in refused and "0.8..0.84" in refused
    assert simulate(fmu, 0.81, extrapolate=False).startswith("ran True")


@pytest.mark.parametrize("native", [False, True])
def test_rom_trained_at_one_mach_refuses_another(scheduled_fmu, tmp_path, native) -> None:
    """Both ROM FMUs: the trained Mach number (+- 0.005) runs, another is fmi2Error at
    initialization with the trained one in the log; allow_extrapolation lets it run."""
    from cosim.export.native_rom import build_native_rom_fmu

    folder = scheduled_fmu[1].parent
    model_path = tmp_path / "rom_082.h5"
    train_file([folder / "m0.82.h5"], model_path, input_delays=2, output_delays=2,
               n_monte_carlo=1, mlp_hidden=None)  # fmt: skip
    fmu = tmp_path / "rom.fmu"
    if native:
        build_native_rom_fmu(model_path, fmu)
    else:
        build_fmu("rom", fmu, resources={"rom_model.h5": model_path})

    assert simulate(fmu, 0.824, False).startswith("ran True")
    refused = simulate(fmu, 0.9, False)
    assert refused.startswith("refused"), refused
    assert "mach=0.9" in refused and "0.82" in refused
    assert simulate(fmu, 0.9, True).startswith("ran True")
