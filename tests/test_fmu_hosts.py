"""The buzzsim FMUs in third-party hosts (issue 13): libcosim (libcosimpy), ecos (ecospy, in
process and with each FMU in a proxyfmu process), fmpy, fmu-manipulation-toolbox's checker;
pythonfmu and native variants.

* the hinge + ROM loop gives our master's Jacobi delta(t) and C_MH(t) from the first step
  (libcosim and ecos step every FMU with the inputs of the step's start, as Jacobi does) within
  1e-12: the FMUs' outputs in initialization mode are the values their first step starts from;
* hostile calls give the documented FMI status and the host process ends normally.

Every host run is a subprocess (tests/fmu_hosts_driver.py), so a crash fails a test instead of
killing pytest. The importers are the ``hosts`` extra (pip install -e ".[hosts]"); a missing
one skips its tests with the reason. cofmupy is not in the extra: cofmupy 1.0.0 pins
fmpy==0.3.20 and pythonfmu==0.6.3 and installs a top-level ``tests`` package that shadows
this folder's modules.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

import numpy as np
import pytest
from native_tiny_rom import SAMPLE_TIME as DT
from native_tiny_rom import train_tiny_rom

from cosim.coupling.master import Connection, FmuSpec, MasterOptions, cosimulate
from cosim.export.fmu_build import build_fmu
from cosim.export.native_hinge import build_native_hinge_fmu
from cosim.export.native_rom import build_native_rom_fmu

DRIVER = Path(__file__).with_name("fmu_hosts_driver.py")
STEPS = 200
DELTA_START, Q_INF = math.radians(4.0), 47486.53513685887


def _tbb_dir() -> Path | None:
    """The folder of the libtbb.so.12 that ecos needs (pip's tbb puts it in the prefix lib)."""
    folder = Path(sysconfig.get_config_var("LIBDIR") or sys.prefix)
    return folder if (folder / "libtbb.so.12").is_file() else None


def _libpython() -> str:
    return str(Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("INSTSONAME"))


def _host_missing(host: str) -> str | None:
    """Why `host` cannot run here (None: it can)."""
    if host == "libcosim":
        if importlib.util.find_spec("libcosimpy") is None:
            return "libcosimpy is not installed (pip install -e '.[hosts]')"
        return None
    if importlib.util.find_spec("ecospy") is None:
        return "ecospy is not installed (pip install -e '.[hosts]')"
    if _tbb_dir() is None:
        return "ecos needs libtbb.so.12 (pip install tbb)"
    if host == "ecos-proxy":
        proxy = Path(importlib.util.find_spec("ecospy").origin).parent / "binaries" / "proxyfmu"
        if not os.access(proxy, os.X_OK):
            return f"{proxy} is not executable (ecospy 0.7.2's wheel drops the bit: chmod +x)"
    return None


def _environment(host: str) -> dict[str, str]:
    env = dict(os.environ)
    if host.startswith("ecos"):
        tbb = str(_tbb_dir())
        env["LD_LIBRARY_PATH"] = os.pathsep.join(filter(None, [tbb, env.get("LD_LIBRARY_PATH")]))
    if host == "ecos-proxy":  # the proxy process embeds Python for the pythonfmu FMUs
        env["LD_PRELOAD"] = _libpython()
    return env


def _drive(*args: str, env: dict[str, str] | None = None) -> dict:
    with tempfile.TemporaryDirectory(prefix="buzzsim_host_") as cwd:  # ecos writes logs/ here
        run = subprocess.run(
            [sys.executable, str(DRIVER), *args],
            capture_output=True,
            text=True,
            timeout=300,
            env=env,
            cwd=cwd,
        )
    assert run.returncode == 0, f"host process ended with {run.returncode}:\n{run.stderr[-3000:]}"
    line = next(x for x in run.stdout.splitlines()[::-1] if x.startswith("RESULT "))
    return json.loads(line.removeprefix("RESULT "))


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> dict[str, tuple[Path, Path]]:
    folder = tmp_path_factory.mktemp("hosts")
    model = folder / "rom.h5"
    train_tiny_rom(model)
    return {
        "pythonfmu": (
            build_fmu("hinge", folder / "hinge.fmu"),
            build_fmu("rom", folder / "rom.fmu", resources={"rom_model.h5": model}),
        ),
        "native": (
            build_native_hinge_fmu(folder / "hinge_native.fmu"),
            build_native_rom_fmu(model, folder / "rom_native.fmu"),
        ),
    }


def _master(hinge: Path, rom: Path):
    result = cosimulate(
        [FmuSpec("hinge", hinge, {"delta_start": DELTA_START, "q_inf": Q_INF}),
         FmuSpec("rom", rom)],
        [Connection("hinge.delta", "rom.delta"), Connection("rom.C_MH", "hinge.C_MH")],
        MasterOptions(t_end=STEPS * DT, step=DT, scheme="jacobi"),
    )  # fmt: skip
    assert result.status == "completed", result.message
    return result


@pytest.mark.parametrize("variant", ["pythonfmu", "native"])
@pytest.mark.parametrize("host", ["libcosim", "ecos", "ecos-proxy"])
def test_the_loop_in_the_host_is_our_masters_jacobi_run_from_the_first_step(
    fmus, host: str, variant: str
) -> None:
    reason = _host_missing(host)
    if reason:
        pytest.skip(reason)
    hinge, rom = fmus[variant]
    out = _drive(
        "loop", host, str(hinge), str(rom), str(STEPS), repr(DELTA_START), repr(Q_INF),
        env=_environment(host),
    )  # fmt: skip
    master = _master(hinge, rom)
    for name, ours in (("delta", master["hinge.delta"]), ("C_MH", master["rom.C_MH"])):
        theirs = np.asarray(out[name])
        assert theirs.shape == (STEPS,)
        # the host's values after steps 1 .. STEPS are the master's points 1 .. STEPS
        np.testing.assert_allclose(theirs, ours[1:], rtol=0, atol=1e-12 * np.max(np.abs(ours)))
    assert abs(out["delta"][0] - DELTA_START) < 0.01 * DELTA_START  # started from delta_start


ERROR = 3


@pytest.mark.parametrize("variant", ["pythonfmu", "native"])
def test_hostile_calls_on_the_rom_are_fmi_errors_and_the_host_lives(fmus, variant) -> None:
    statuses = _drive("hostile", "rom", str(fmus[variant][1]))
    assert statuses == {
        "unknown value reference": ERROR,
        "get after it": 0,  # the instance stays usable
        "h = 0": ERROR,
        "h = 0.7 T_s": ERROR,
        "terminate after 4": 0,
        "NaN delta": ERROR,
        "terminate after 6": 0,
        "state bytes that are no state": ERROR,
        "terminate after 8": 0,
    }


@pytest.mark.parametrize("variant", ["pythonfmu", "native"])
def test_hostile_calls_on_the_hinge_are_fmi_errors_and_the_host_lives(fmus, variant) -> None:
    statuses = _drive("hostile", "hinge", str(fmus[variant][0]))
    errors = {k: v for k, v in statuses.items() if not k.startswith("terminate")}
    assert errors == {
        "unknown value reference": ERROR,
        "NaN moment": ERROR,
        "inf moment": ERROR,
        "h < 0": ERROR,
        "I_H=0.0": ERROR,
        "k=-1.0": ERROR,
        "q_inf=nan": ERROR,
        "c_ref=0.0": ERROR,
    }
    assert all(v <= ERROR for v in statuses.values())  # never fmi2Fatal


def test_a_native_state_with_a_ring_position_out_of_range_is_refused(fmus) -> None:
    statuses = _drive("hostile", "rom-native-state", str(fmus["native"][1]))
    assert statuses["a state of this FMU"] == 0
    assert statuses["ring position 10**9"] == ERROR
    assert statuses["step after it"] == 0  # the refused state was not taken


SSP_CASE = """
[experiment]
t_end = 0.05
step = 5e-4
scheme = "jacobi"

[[fmu]]
name = "hinge"
build = "hinge"
[fmu.parameters]
delta_start = 0.0698

[[fmu]]
name = "aero"
build = "rom"
model = "rom.h5"

[[connection]]
from = "hinge.delta"
to = "aero.delta"

[[connection]]
from = "aero.C_MH"
to = "hinge.C_MH"
"""


def test_libcosim_runs_our_ssp_without_being_given_a_step(fmus, tmp_path) -> None:
    from cosim.coupling.ssp_export import export_ssp

    reason = _host_missing("libcosim")
    if reason:
        pytest.skip(reason)
    rom_h5 = Path(fmus["native"][1]).with_name("rom.h5")
    (tmp_path / "rom.h5").write_bytes(rom_h5.read_bytes())
    (tmp_path / "buzz.toml").write_text(SSP_CASE)
    ssp = export_ssp(tmp_path / "buzz.toml", tmp_path / "buzz.ssp")
    out = _drive("ssp", str(ssp), "0.01")
    assert out["slaves"] == 2 and out["time"] == pytest.approx(0.01, abs=1e-12)


@pytest.mark.parametrize("variant", ["pythonfmu", "native"])
def test_fmu_manipulation_toolbox_finds_no_semantic_error(fmus, variant) -> None:
    import shutil

    fmutool = shutil.which("fmutool")
    if fmutool is None:
        pytest.skip("fmu-manipulation-toolbox is not installed (pip install -e '.[hosts]')")
    for fmu in fmus[variant]:
        run = subprocess.run(
            [fmutool, "-input", str(fmu), "-check"], capture_output=True, text=True, timeout=120
        )
        assert run.returncode == 0, run.stdout + run.stderr
        assert "No semantic error against the FMI-2 standard" in run.stdout + run.stderr
