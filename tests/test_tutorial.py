"""The README tutorial at a reduced size, end to end through the CLI (issue 20): from the
spring estimate to a ROM FMU whose recorded validity guards the co-simulation."""

from __future__ import annotations

import re

import pytest
from typer.testing import CliRunner

from cosim.cli.main import app

runner = CliRunner(env={"COLUMNS": "400"})
FAST = ["--steady-iter", "100", "--subiter", "5"]


def _run(*args) -> str:
    res = runner.invoke(app, [str(a) for a in args])
    assert res.exit_code == 0, res.output
    return res.output


@pytest.mark.slow
def test_tutorial_from_spring_to_a_guarded_rom_fmu(tmp_path) -> None:
    out = _run("signal", "spring", "--mach", "0.81", "--inertia", "0.8", "--steady-iter", "300")
    k_buzz = float(re.search(r"k = ([0-9.]+)", out).group(1))
    assert 0.2 < k_buzz < 1.0
    aprbs = tmp_path / "aprbs.csv"
    _run("signal", "aprbs", "--buzz-k", k_buzz, "--steps", "600", "--delta-max", "3", "-o", aprbs)
    train = tmp_path / "train_m081.h5"
    _run("cfd", "forced", "--signal", aprbs, "--t-end", "0.3", "--mach", "0.81", "-o", train,
         *FAST)  # fmt: skip
    out = _run("rom", "orders", train, "--max-order", "4")
    m, n = (int(v) for v in re.search(r"m = (\d+) \(input\), n = (\d+)", out).groups())
    model = tmp_path / "rom_m081.h5"
    _run("rom", "train", train, "-o", model, "--input-delays", m, "--output-delays", n,
         "--n-monte-carlo", "2", "--max-local-models", "4")  # fmt: skip
    info = _run("rom", "info", model)
    assert "Mach: 0.81" in info and "train_m081.h5" in info
    guard = float(re.search(r"guard \|delta\| <= ([0-9.]+) deg", info).group(1))
    assert 0.5 < guard <= 3.0  # the largest |delta| the APRBS of +-3 deg reached
    fmu = tmp_path / "rom_m081.fmu"
    _run("fmu", "build", "rom", "--model", model, "-o", fmu)
    run = tmp_path / "buzz_rom.h5"
    res = runner.invoke(app, ["cosim", "--rom", str(fmu), "--mach", "0.81", "--inertia", "0.8",
                              "--delta-start", "2", "--t-end", "0.1", "-o", str(run),
                              "--no-progress"])  # fmt: skip
    assert res.exit_code in (0, 1), res.output  # completed, or stopped at the training range
    assert run.is_file()
    # the guard: another Mach number is refused, a start beyond the range stops at once
    res = runner.invoke(app, ["cosim", "--rom", str(fmu), "--mach", "0.83", "-o",
                              str(tmp_path / "r2.h5"), "--no-progress"])  # fmt: skip
    assert res.exit_code == 2 and "trained at Mach 0.81" in res.output
    res = runner.invoke(app, ["cosim", "--rom", str(fmu), "--mach", "0.81", "--delta-start", "6",
                              "-o", str(tmp_path / "r3.h5"), "--no-progress"])  # fmt: skip
    assert res.exit_code == 1  # the master's bound or the FMU's own guard, whichever is first
    assert "left its operating range" in res.output or "training range" in res.output
