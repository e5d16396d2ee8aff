"""`buzzsim rom train` / `evaluate` on a small synthetic CFD-like history file."""

import re

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import rom
from cosim.cli.main import app
from rom import systems

runner = CliRunner()
SMALL = ["--input-delays", "3", "--output-delays", "3", "--n-monte-carlo", "2",
         "--max-local-models", "6"]  # fmt: skip


def _history(path, t, delta, cmh):
    with h5py.File(path, "w") as f:
        g = f.create_group("history")
        g["t"], g["delta"], g["CMH"] = t, delta, cmh
    return path


@pytest.fixture
def data(tmp_path):
    delta = np.radians(12.0) * rom.aprbs(3000, -1.0, 1.0, 3, 40, seed=1)
    t = 5e-4 * np.arange(delta.size)
    return _history(tmp_path / "forced.h5", t, delta, 0.02 * systems.hammerstein(delta / 0.2))


def test_train_then_evaluate(data, tmp_path):
    model_path = tmp_path / "rom.h5"
    result = runner.invoke(app, ["rom", "train", str(data), "-o", str(model_path), *SMALL])
    assert result.exit_code == 0, result.output
    assert "wrote" in result.output
    assert not (tmp_path / "rom.checkpoint.h5").exists()  # removed once the model is written
    model = rom.NfmMlpRom.load(model_path)
    assert model.sample_time_ == pytest.approx(5e-4, rel=1e-12)
    assert model.n_monte_carlo == 2
    png = tmp_path / "cmp.png"
    result = runner.invoke(app, ["rom", "evaluate", str(model_path), str(data), "--plot", str(png)])
    assert result.exit_code == 0, result.output
    q = float(re.search(r"Q\(C_MH\) = ([-\d.]+) %", result.output).group(1))
    assert q > 95.0
    assert png.stat().st_size > 10_000


def test_train_rejects_bad_files(tmp_path):
    t = 5e-4 * np.arange(500.0)
    t[100:] += 1e-4  # one uneven step
    bad = _history(tmp_path / "uneven.h5", t, np.sin(t), np.cos(t))
    result = runner.invoke(app, ["rom", "train", str(bad), "-o", str(tmp_path / "m.h5"), *SMALL])
    assert result.exit_code == 2
    assert "time step must be uniform" in " ".join(result.output.split())
    empty = tmp_path / "empty.h5"
    h5py.File(empty, "w").close()
    result = runner.invoke(app, ["rom", "train", str(empty), "-o", str(tmp_path / "m.h5")])
    assert result.exit_code == 2
    assert "no group 'history'" in " ".join(result.output.split())
