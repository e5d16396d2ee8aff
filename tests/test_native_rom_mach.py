"""The native (C) ROM FMU runs a Mach-scheduled ROM: at several Mach numbers of its trained range
its outputs are `rom.NfmMlpRom.simulate` at that schedule value (to round-off, on a chirp), its
`mach` parameter starts at the training record's default Mach and is declared as the pythonfmu
ROM FMU's, and a Mach number outside the trained range is fmi2Error with a message naming the
value and the range (also with allow_extrapolation: a scheduled ROM does not extrapolate)."""

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from test_rom_schedule import scheduled_hammerstein

import rom
from cosim.coupling.fmu_instance import FmuCallError, FmuInstance
from cosim.export.fmi import validate
from cosim.export.fmu_build import build_fmu
from cosim.export.native_build import NativeBuildError
from cosim.export.native_rom import build_native_rom_fmu
from rom.signals import chirp_signal
from rom.validity import TrainingRecord
from rom.workflows import train_file

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

DT = 5e-4  # s
TRAINED_MACHS = (0.80, 0.82, 0.84)
DELTA_MAX = np.radians(6.0)  # rad, the training amplitude


def training_files(folder: Path) -> list[Path]:
    """Forced-motion histories at the trained Mach numbers: an APRBS of +-6 deg and a restoring
    moment whose gain, offset and poles move with Mach (`scheduled_hammerstein`)."""
    files = []
    for i, mach in enumerate(TRAINED_MACHS):
        delta = DELTA_MAX * rom.aprbs(2000, -1.0, 1.0, 3, 40, seed=i)
        cmh = -0.002 * scheduled_hammerstein(delta / DELTA_MAX, (mach - 0.80) / 0.04)
        path = folder / f"m{mach}.h5"
        with h5py.File(path, "w") as f:
            g = f.create_group("history")
            g["t"], g["delta"], g["CMH"] = DT * np.arange(delta.size), delta, cmh
            f.attrs["settings"] = json.dumps({"cfd": {"mach": mach}})
        files.append(path)
    return files


@pytest.fixture(scope="module")
def scheduled(tmp_path_factory):
    """A tiny Mach-scheduled ROM with an MLP (trains in a few seconds) and its native FMU."""
    folder = tmp_path_factory.mktemp("native_mach")
    path = folder / "rom_mach.h5"
    train_file(training_files(folder), path, input_delays=2, output_delays=2, max_local_models=4,
               mlp_hidden=(3, 2), mlp_delays=1, n_monte_carlo=2, schedule="mach")  # fmt: skip
    fmu = build_native_rom_fmu(path, folder / "rom_mach_native.fmu")
    return rom.NfmMlpRom.load(path), path, fmu


def run_native(fmu: Path, u: np.ndarray, mach: float | None = None) -> np.ndarray:
    """(C_MH, C_MH_std) per sample, delta_k set before the step that ends at sample k; mach
    set before initialization (None: its start value)."""
    out = np.empty((u.size, 2))
    with FmuInstance(fmu, "rom") as inst:
        if mach is not None:
            inst.set_parameters({"mach": mach})
        inst.set_real([inst.vr("delta")], [u[0]])
        inst.initialize(0.0)
        out[0] = inst.get_real([inst.vr("C_MH"), inst.vr("C_MH_std")])
        for k in range(1, u.size):
            inst.set_scalar(0, u[k])
            inst.do_step((k - 1) * DT, DT)
            out[k] = inst.get_scalar(1), inst.get_scalar(2)
    return out


def chirp() -> np.ndarray:
    """Chirps of 1, 3 and 5 deg, k 0.2 .. 1: inside the training range."""
    return chirp_signal(3999, amplitudes_deg=(1.0, 3.0, 5.0))


@pytest.mark.parametrize("mach", [0.80, 0.813, 0.84])
def test_native_outputs_equal_rom_simulate_at_the_mach_number(scheduled, mach) -> None:
    """<= 1e-12 of the output scale (round-off: the C sums run in another order), and the
    Mach number really changes the outputs."""
    model, _, fmu = scheduled
    u = chirp()
    mean, std = model.simulate(u, return_std=True, schedule=mach)
    out = run_native(fmu, u, mach)
    scale = np.max(np.abs(mean))
    assert np.max(np.abs(out[:, 0] - mean)) <= 1e-12 * scale
    assert np.max(np.abs(out[:, 1] - std)) <= 1e-12 * scale
    other = model.simulate(u, schedule=0.82 if mach != 0.82 else 0.80)
    assert np.max(np.abs(other - mean)) > 1e-3 * scale


def test_the_default_mach_is_the_training_records(scheduled) -> None:
    from fmpy import read_model_description

    model, path, fmu = scheduled
    default = TrainingRecord.read(path).default_mach
    start = {v.name: v.start for v in read_model_description(str(fmu)).modelVariables}
    assert float(start["mach"]) == default
    u = chirp()[:500]
    np.testing.assert_allclose(
        run_native(fmu, u)[:, 0], model.simulate(u, schedule=default), rtol=0,
        atol=1e-12 * np.max(np.abs(model.simulate(u, schedule=default))),
    )  # fmt: skip


def test_mach_is_declared_as_in_the_pythonfmu_fmu_and_validates(scheduled) -> None:
    from fmpy import read_model_description

    _, path, fmu = scheduled
    python_fmu = build_fmu("rom", fmu.with_name("rom_mach.fmu"), resources={"rom_model.h5": path})

    def declared(f: Path) -> list[tuple]:
        return [
            (v.name, v.valueReference, v.causality, v.variability, v.initial, v.unit,
             v.description, float(v.start) if v.type == "Real" and v.start else v.start)
            for v in read_model_description(str(f)).modelVariables
        ]  # fmt: skip

    assert declared(fmu) == declared(python_fmu)
    assert validate(fmu) == []


@pytest.mark.parametrize("mach", [0.79, 0.86, float("nan")])
@pytest.mark.parametrize("extrapolate", [False, True])
def test_a_mach_outside_the_trained_range_is_an_fmi_error(scheduled, mach, extrapolate) -> None:
    """fmi2Error at fmi2ExitInitializationMode, logged as an error with the value and the range;
    the process goes on (a C FMU that refuses does not crash its host): the range's ends run."""
    _, _, fmu = scheduled
    with FmuInstance(fmu, "rom") as inst:
        inst.set_parameters({"mach": mach, "allow_extrapolation": extrapolate})
        with pytest.raises(FmuCallError, match=r"fmi2ExitInitializationMode.*status 3"):
            inst.initialize(0.0)
        errors = [text for status, text in inst.messages if status == 3]
    assert any(f"mach={mach:.6g}" in e and "Mach 0.8 .. 0.84" in e for e in errors), errors
    for edge in TRAINED_MACHS[0], TRAINED_MACHS[-1]:
        assert np.all(np.abs(run_native(fmu, chirp()[:20], edge)) < 1.0)


def test_a_rom_scheduled_on_an_unrecorded_variable_is_refused_at_build(scheduled, tmp_path):
    _, path, _ = scheduled
    copy = tmp_path / "unrecorded.h5"
    copy.write_bytes(path.read_bytes())
    with h5py.File(copy, "r+") as f:
        del f.attrs["training_schedule"]
    with pytest.raises(NativeBuildError, match=r"scheduled ROM.*--schedule mach"):
        build_native_rom_fmu(copy, tmp_path / "n.fmu")
