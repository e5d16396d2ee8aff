"""The CLI of the native ROM FMU, the loop FMU and the SSP export: each command builds a valid
file, and bad input ends with exit code 1 and a message that says what to do."""

import pytest
from native_tiny_rom import train_tiny_rom
from typer.testing import CliRunner

from cosim.cli.main import app
from cosim.export.fmi import validate

runner = CliRunner()


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    folder = tmp_path_factory.mktemp("native_cli")
    train_tiny_rom(folder / "rom.h5")
    return folder / "rom.h5"


def test_build_rom_native_and_loop(model, tmp_path) -> None:
    from fmpy import read_model_description

    native = tmp_path / "rom_native.fmu"
    done = runner.invoke(
        app, ["fmu", "build", "rom", "--model", str(model), "--native", "-o", str(native)]
    )
    assert done.exit_code == 0, done.output
    assert "built and validated native ROM FMU" in done.output
    assert not read_model_description(str(native)).coSimulation.needsExecutionTool
    loop = tmp_path / "buzz.fmu"
    args = ["fmu", "build", "loop", "--aero", "rom", "--rom", str(model), "--delta-start", "2"]
    done = runner.invoke(app, [*args, "-o", str(loop)])
    assert done.exit_code == 0, done.output
    assert validate(loop) == []
    starts = {v.name: v.start for v in read_model_description(str(loop)).modelVariables}
    assert float(starts["delta_start"]) == pytest.approx(0.0349065850398866, rel=1e-15)


def test_build_hinge_native_has_the_options_start_values(tmp_path) -> None:
    import math

    from fmpy import read_model_description

    from solver.freestream import FreeStream

    out = tmp_path / "hinge_native.fmu"
    args = ["fmu", "build", "hinge", "--native", "--delta-start", "4", "--inertia", "0.6"]
    done = runner.invoke(app, [*args, "--mach", "0.8", "-o", str(out)])
    assert done.exit_code == 0, done.output
    assert "built and validated native hinge FMU" in done.output
    md = read_model_description(str(out))
    assert not md.coSimulation.needsExecutionTool
    starts = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    assert starts["delta_start"] == math.radians(4.0) and starts["I_H"] == 0.6
    assert starts["q_inf"] == FreeStream(mach=0.8).q_inf


def test_cosim_export_writes_an_ssp(model, tmp_path) -> None:
    config = tmp_path / "loop.toml"
    config.write_text(
        f'[[fmu]]\nname = "hinge"\nbuild = "hinge"\n[[fmu]]\nname = "aero"\nbuild = "rom"\n'
        f'model = "{model}"\n[[connection]]\nfrom = "hinge.delta"\nto = "aero.delta"\n'
    )
    done = runner.invoke(app, ["cosim", "export", str(config), "-o", str(tmp_path / "b.ssp")])
    assert done.exit_code == 0, done.output
    assert (tmp_path / "b.ssp").is_file()


def _text(result) -> str:
    return " ".join(result.output.split())  # rich wraps long lines


def test_bad_input_exits_with_a_message(model, tmp_path) -> None:
    done = runner.invoke(
        app,
        ["fmu", "build", "rom", "--model", str(tmp_path / "no.h5"), "--native", "-o", "x.fmu"],
    )
    assert done.exit_code == 1 and "does not exist" in _text(done)
    done = runner.invoke(
        app,
        [
            "fmu",
            "build",
            "loop",
            "--aero",
            "cfd",
            "--rom",
            str(model),
            "-o",
            str(tmp_path / "l.fmu"),
        ],
    )
    assert done.exit_code == 1 and "only 'rom'" in _text(done)
    args = ["fmu", "build", "rom", "--model", str(model), "--native", "--compiler", "no-cc"]
    done = runner.invoke(app, [*args, "-o", str(tmp_path / "n.fmu")])
    assert done.exit_code == 1 and "no C compiler found" in _text(done)
