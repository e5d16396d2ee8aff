"""The native (C) ROM FMU against `rom` in Python and against the pythonfmu ROM FMU: equal
outputs on a long APRBS, the same interface, the sample-time rule as an FMI error, full FMU
state, fmpy validate/simulate, the shipped sources rebuild, and clear build errors."""

import shutil
import subprocess
import zipfile
from pathlib import Path

import h5py
import numpy as np
import pytest
from native_tiny_rom import SAMPLE_TIME as DT
from native_tiny_rom import train_tiny_rom

import rom
from cosim.coupling.fmu_instance import FmuCallError, FmuInstance
from cosim.export.fmi import validate
from cosim.export.fmu_build import build_fmu
from cosim.export.native_build import NativeBuildError
from cosim.export.native_rom import build_native_rom_fmu


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("native_rom")
    model = train_tiny_rom(folder / "rom.h5")
    fmu = build_native_rom_fmu(folder / "rom.h5", folder / "rom_native.fmu")
    return model, fmu, folder


def _run_fmu(fmu, u: np.ndarray, step_samples: int = 1) -> np.ndarray:
    """delta_k set before the step that ends at sample k (the master's Gauss-Seidel order)."""
    out = np.empty((u.size, 2))
    with FmuInstance(fmu, "rom") as inst:
        inst.set_real([inst.vr("delta")], [u[0]])
        inst.initialize(0.0)
        out[0] = inst.get_real([inst.vr("C_MH"), inst.vr("C_MH_std")])
        for k in range(1, u.size):
            inst.set_scalar(0, u[k])
            inst.do_step((k - 1) * step_samples * DT, step_samples * DT)
            out[k] = inst.get_scalar(1), inst.get_scalar(2)
    return out


def test_native_outputs_equal_rom_simulate_on_a_long_aprbs(built) -> None:
    model, fmu, _ = built
    u = rom.aprbs(20000, -0.25, 0.25, 2, 80, seed=11)  # beyond the training range too
    mean, std = model.simulate(u, return_std=True)
    out = _run_fmu(fmu, u)
    scale = np.max(np.abs(mean))
    np.testing.assert_allclose(out[:, 0], mean, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(out[:, 1], std, rtol=1e-12, atol=1e-12 * scale)
    assert np.ptp(mean) > 0.01  # the signal really moves the model


def test_a_step_of_several_samples_holds_the_input(built) -> None:
    model, fmu, _ = built
    u = rom.aprbs(200, -0.2, 0.2, 1, 5, seed=3)
    out = _run_fmu(fmu, u, step_samples=3)
    held = np.r_[u[0], np.repeat(u[1:], 3)]  # each step: 3 samples of its input
    expected = model.simulate(held)[::3]
    np.testing.assert_allclose(out[:, 0], expected, rtol=1e-12, atol=1e-15)


def test_same_interface_as_the_pythonfmu_rom_fmu(built) -> None:
    from fmpy import read_model_description

    _, fmu, folder = built
    python_fmu = build_fmu("rom", folder / "rom.fmu", resources={"rom_model.h5": folder / "rom.h5"})

    def interface(path):
        md = read_model_description(str(path))
        variables = [
            (v.name, v.valueReference, v.causality, v.variability, v.initial, v.unit, v.description)
            for v in md.modelVariables
        ]
        e = md.defaultExperiment
        return variables, (float(e.startTime), float(e.stopTime), float(e.stepSize))

    assert interface(fmu) == interface(python_fmu)
    native = read_model_description(str(fmu))
    assert not native.coSimulation.needsExecutionTool
    assert native.coSimulation.canGetAndSetFMUstate and native.coSimulation.canSerializeFMUstate


def test_fmpy_validate_is_clean_and_fmpy_simulate_equals_the_python_fmu(built) -> None:
    from fmpy import simulate_fmu

    model, fmu, folder = built
    assert validate(fmu) == []
    t = np.arange(400) * DT
    u = 0.15 * np.sin(2 * np.pi * 30 * t) - 0.02
    signal = np.array(list(zip(t, u, strict=True)), dtype=[("time", float), ("delta", float)])
    out = simulate_fmu(str(fmu), input=signal, stop_time=t[-1], output_interval=DT)
    # fmpy sets delta(t_n) before the step t_n -> t_n+1: the FMU sees u0, u0, u1, ...
    expected = model.simulate(np.r_[u[0], u[:-1]])
    np.testing.assert_array_equal(out["time"], t)
    np.testing.assert_allclose(out["C_MH"], expected, rtol=1e-12, atol=1e-15)
    # and the command line runs it
    done = subprocess.run(
        ["fmpy", "simulate", str(fmu), "--stop-time", "0.05", "--output-file",
         str(folder / "out.csv")],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert (folder / "out.csv").read_text().splitlines()[0].replace('"', "") == "time,C_MH,C_MH_std"


def test_a_step_that_is_not_a_multiple_of_the_sample_time_is_an_fmi_error(built) -> None:
    _, fmu, _ = built
    with FmuInstance(fmu, "rom") as inst:
        inst.initialize(0.0)
        inst.do_step(0.0, 2 * DT)  # a multiple is fine
        with pytest.raises(FmuCallError, match=r"fmi2DoStep.*not a whole multiple of the ROM"):
            inst.do_step(2 * DT, 1.5 * DT)
        with pytest.raises(FmuCallError, match="failed earlier"):  # until reset or set state
            inst.do_step(2 * DT, DT)


def test_a_non_finite_input_is_an_fmi_error(built) -> None:
    _, fmu, _ = built
    with FmuInstance(fmu, "rom") as inst:
        inst.initialize(0.0)
        inst.set_scalar(0, float("nan"))
        with pytest.raises(FmuCallError, match="delta = nan rad is not finite"):
            inst.do_step(0.0, DT)


def test_fmu_state_round_trip_holds_the_delay_lines(built) -> None:
    _, fmu, _ = built
    with FmuInstance(fmu, "rom") as inst, FmuInstance(fmu, "other") as other:
        inst.initialize(0.0)
        other.initialize(0.0)

        def run(fmu_inst, n0: int) -> list[float]:
            out = []
            for n in range(n0, n0 + 20):
                fmu_inst.set_scalar(0, 0.1 * np.sin(0.7 * n))
                fmu_inst.do_step(n * DT, DT)
                out.append(fmu_inst.get_scalar(1))
            return out

        run(inst, 0)
        state = inst.get_state()
        blob = inst.serialize_state(state)
        first = run(inst, 20)
        inst.set_state(state)
        assert run(inst, 20) == first
        restored = other.deserialize_state(blob)  # another instance takes the bytes
        other.set_state(restored)
        assert run(other, 20) == first
        inst.free_state(state)
        other.free_state(restored)
        with pytest.raises(FmuCallError, match="not a state of this FMU"):
            other.deserialize_state(b"x" * len(blob))


def test_the_shipped_sources_rebuild_the_binary(built, tmp_path) -> None:
    from lxml import etree

    _, fmu, _ = built
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        z.extractall(tmp_path)
    src = tmp_path / "sources"
    for header in ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
        assert f"sources/{header}" in names
    assert "BSD" in (src / "LICENSE_FMI_HEADERS.txt").read_text()
    import fmpy

    schema_file = f"{fmpy.__path__[0]}/schema/fmi3/fmi3BuildDescription.xsd"
    schema = etree.XMLSchema(etree.parse(schema_file))
    assert schema.validate(etree.parse(str(src / "buildDescription.xml"))), schema.error_log
    done = subprocess.run(["sh", str(src / "build.sh")], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    ldd = subprocess.run(["ldd", str(src / "BuzzsimRomNative.so")], capture_output=True, text=True)
    assert "python" not in ldd.stdout


def test_a_corrupt_rom_file_is_a_clear_error(built, tmp_path) -> None:
    bad = tmp_path / "corrupt.h5"
    bad.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(200))
    with pytest.raises(NativeBuildError, match=r"cannot be opened as HDF5.*train it again"):
        build_native_rom_fmu(bad, tmp_path / "x.fmu")
    with pytest.raises(NativeBuildError, match="does not exist"):
        build_native_rom_fmu(tmp_path / "missing.h5", tmp_path / "x.fmu")


def test_an_incompatible_rom_file_is_a_clear_error(built, tmp_path) -> None:
    _, _, folder = built
    for attr, value, match in (
        ("format_version", 99, "format_version 99 is not supported"),
        ("format", "something-else", "format 'something-else'"),
    ):
        path = tmp_path / f"{attr}.h5"
        path.write_bytes((folder / "rom.h5").read_bytes())
        with h5py.File(path, "r+") as f:
            f.attrs[attr] = value
        with pytest.raises(NativeBuildError, match=rf"{match}.*incompatible buzzsim version"):
            build_native_rom_fmu(path, tmp_path / "x.fmu")


def test_an_out_of_range_premise_delay_is_refused(built, tmp_path) -> None:
    _, _, folder = built
    path = tmp_path / "bad_delay.h5"
    path.write_bytes((folder / "rom.h5").read_bytes())
    with h5py.File(path, "r+") as f:
        delays = f["premise_delay"][()]
        delays[-1] = 99  # y(k-99) with n = 2
        f["premise_delay"][...] = delays
    with pytest.raises(NativeBuildError, match=r"premise entry 1 has delay 99, allowed 1 \.\. 2"):
        build_native_rom_fmu(path, tmp_path / "x.fmu")


def test_a_missing_or_failing_compiler_is_a_clear_error(built, tmp_path) -> None:
    _, _, folder = built
    with pytest.raises(NativeBuildError, match=r"no C compiler found.*install one"):
        build_native_rom_fmu(folder / "rom.h5", tmp_path / "x.fmu", compiler="no-such-cc")
    broken = tmp_path / "broken-cc"
    broken.write_text("#!/bin/sh\necho 'error: this compiler is broken' >&2\nexit 1\n")
    broken.chmod(0o755)
    failed = r"(?s)compiling the native FMU failed.*is broken.*kept in"
    with pytest.raises(NativeBuildError, match=failed):
        build_native_rom_fmu(folder / "rom.h5", tmp_path / "x.fmu", compiler=str(broken))
    assert not (tmp_path / "x.fmu").exists()
    assert (tmp_path / "x_sources" / "build.sh").is_file()


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("cmake") is None, reason="fmpy compile needs cmake")
def test_fmpy_compile_rebuilds_the_binary_from_the_sources(built, tmp_path) -> None:
    model, fmu, _ = built
    source_fmu = tmp_path / "source_only.fmu"
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(source_fmu, "w") as zout:
        for info in zin.infolist():
            if not info.filename.startswith("binaries/"):
                zout.writestr(info, zin.read(info))
    done = subprocess.run(
        ["fmpy", "compile", str(source_fmu)], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stdout + done.stderr
    u = rom.aprbs(3000, -0.25, 0.25, 2, 80, seed=2)
    mean = model.simulate(u)
    out = _run_fmu(source_fmu, u)
    np.testing.assert_allclose(out[:, 0], mean, rtol=1e-12, atol=1e-12 * np.abs(mean).max())


@pytest.mark.parametrize(
    "variant",
    [
        {"mlp_hidden": None},  # no MLP: the C arrays of the MLP are padded, unused
        {"mlp_delays": 0},  # the MLP sees u_k and yhat_k only
        {"premise": ("u(k)", "u(k-2)", "y(k-2)")},  # premise entries with delays
    ],
)
def test_model_variants_compile_and_agree(variant, tmp_path) -> None:
    from native_tiny_rom import lead_response

    u = rom.aprbs(3000, -0.2, 0.2, 3, 60, seed=1)
    params = {"mlp_hidden": (3, 2), "mlp_delays": 1} | variant
    model = rom.NfmMlpRom(
        input_delays=3, output_delays=2, max_local_models=3, n_monte_carlo=2, random_state=0,
        **params,
    ).fit(u, lead_response(u), sample_time=DT)  # fmt: skip
    model.save(tmp_path / "v.h5")
    fmu = build_native_rom_fmu(tmp_path / "v.h5", tmp_path / "v.fmu")
    u_test = rom.aprbs(3000, -0.25, 0.25, 2, 50, seed=5)
    mean = model.simulate(u_test)
    out = _run_fmu(fmu, u_test)
    np.testing.assert_allclose(out[:, 0], mean, rtol=1e-12, atol=1e-12 * np.abs(mean).max())


@pytest.fixture(scope="module")
def ranged_fmu(built, tmp_path_factory) -> Path:
    """The native FMU of the test ROM with a recorded training range |delta| <= 0.2 rad."""
    _, _, folder = built
    out = tmp_path_factory.mktemp("ranged")
    path = out / "ranged.h5"
    path.write_bytes((folder / "rom.h5").read_bytes())
    with h5py.File(path, "r+") as f:
        f.attrs["training_delta_max"] = 0.2  # rad, as rom/data's shipped model records it
    return build_native_rom_fmu(path, out / "ranged.fmu")


def test_leaving_the_training_range_is_an_fmi_error(ranged_fmu) -> None:
    with FmuInstance(ranged_fmu, "rom") as inst:
        inst.initialize(0.0)
        for n, delta in enumerate([0.1, 0.19]):
            inst.set_scalar(0, delta)
            inst.do_step(n * DT, DT)
        inst.set_scalar(0, -0.25)
        with pytest.raises(FmuCallError, match=r"status 3.*delta=-0\.25 rad at t=0\.001 s is "
                           r"outside the training range.*allow_extrapolation=true"):
            inst.do_step(2 * DT, DT)


def test_a_start_beyond_the_training_range_is_refused_at_initialization(ranged_fmu) -> None:
    with FmuInstance(ranged_fmu, "rom") as inst:
        inst.setup_experiment(0.0)
        inst.enter_initialization_mode()
        inst.set_scalar(0, 0.3)
        with pytest.raises(FmuCallError, match=r"delta=0\.3 rad at initialization is outside"):
            inst.exit_initialization_mode()


def test_allow_extrapolation_makes_it_one_fmi_warning(ranged_fmu) -> None:
    with FmuInstance(ranged_fmu, "rom") as inst:
        inst.set_parameters({"allow_extrapolation": True})
        inst.initialize(0.0)
        for n, delta in enumerate([0.1, 0.19, 0.25, 0.3, -0.4, 0.0]):
            inst.set_scalar(0, delta)
            inst.do_step(n * DT, DT)  # a warning is not an error: the run goes on
        warnings = [text for status, text in inst.messages if status == 1]
    assert len(warnings) == 1
    assert "delta=0.25 rad at t=0.0015 s is outside the training range" in warnings[0]
