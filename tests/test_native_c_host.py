"""The native ROM FMU runs in a plain C host (tests/c_host/fmu_host.c: dlopen, no Python in
the process) and gives the numbers of `rom` in Python; its FMU state survives serialization
into another instance; a step that is not a multiple of the sample time is fmi2Error."""

import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from native_tiny_rom import SAMPLE_TIME as DT
from native_tiny_rom import train_tiny_rom

import rom
from cosim.export.native_build import fmi_headers_dir
from cosim.export.native_rom import MODEL_IDENTIFIER, build_native_rom_fmu

HOST_SOURCE = Path(__file__).parent / "c_host" / "fmu_host.c"

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


def compile_host(folder: Path) -> Path:
    """Compile the C host against fmpy's FMI 2.0 headers (types only)."""
    exe = folder / "fmu_host"
    subprocess.run(
        ["gcc", "-std=c99", "-O2", "-Wall", "-Werror", f"-I{fmi_headers_dir()}", "-o", str(exe),
         str(HOST_SOURCE), "-ldl"],
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    return exe


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    folder = tmp_path_factory.mktemp("c_host")
    model = train_tiny_rom(folder / "rom.h5")
    fmu = build_native_rom_fmu(folder / "rom.h5", folder / "rom_native.fmu")
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder / "unzipped")
        guid = z.read("modelDescription.xml").decode().split('guid="')[1].split('"')[0]
    lib = folder / "unzipped" / "binaries" / "linux64" / f"{MODEL_IDENTIFIER}.so"
    return model, compile_host(folder), lib, guid, folder


def _host(exe: Path, *args: str) -> subprocess.CompletedProcess:
    # an environment without Python variables: nothing of Python reaches the host
    return subprocess.run(
        [str(exe), *args], capture_output=True, text=True, timeout=120, env={"PATH": "/usr/bin"}
    )


def test_the_c_host_loads_no_python_and_equals_rom_simulate(host) -> None:
    model, exe, lib, guid, folder = host
    u = rom.aprbs(20000, -0.25, 0.25, 2, 80, seed=5)
    np.savetxt(folder / "u.txt", u, fmt="%.17g")
    done = _host(exe, "run", str(lib), guid, repr(DT), str(folder / "u.txt"), str(folder / "y.txt"))
    assert done.returncode == 0, done.stderr
    assert "libpython: no" in done.stdout
    y = np.loadtxt(folder / "y.txt")
    mean, std = model.simulate(u, return_std=True)
    scale = np.max(np.abs(mean))
    np.testing.assert_allclose(y[:, 0], mean, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(y[:, 1], std, rtol=1e-12, atol=1e-12 * scale)
    needed = subprocess.run(["ldd", str(lib)], capture_output=True, text=True).stdout
    assert "python" not in needed


def test_serialized_state_restores_in_another_instance(host) -> None:
    _, exe, lib, guid, folder = host
    np.savetxt(folder / "u_state.txt", rom.aprbs(2000, -0.2, 0.2, 2, 30, seed=8))
    done = _host(exe, "state", str(lib), guid, repr(DT), str(folder / "u_state.txt"))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "mismatches after restore: 0 of 1000" in done.stdout
    assert "corrupt state refused: yes" in done.stdout


def test_bad_step_and_wrong_guid_are_errors_through_the_logger(host) -> None:
    _, exe, lib, guid, _ = host
    done = _host(exe, "bad", str(lib), guid, repr(DT))
    assert done.returncode == 0, done.stderr
    assert "status of a 0.7-sample step: 3" in done.stdout  # fmi2Error
    assert "not a whole multiple of the ROM sample time" in done.stderr
    assert "wrong GUID refused: yes" in done.stdout
    assert "does not match this binary" in done.stderr
