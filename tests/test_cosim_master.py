"""Master mechanics: exact communication grid, clean stops (Ctrl-C, FMU error) with results
kept, HDF5/CSV results with provenance, TOML configuration, the signal FMU, the CLI."""

import json
import math

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from cosim.cli.main import app
from cosim.coupling import signals
from cosim.coupling.config import load_config, parse_config
from cosim.coupling.master import Connection, FmuSpec, MasterOptions, cosimulate
from cosim.coupling.results import read_hdf5, write_csv, write_hdf5
from cosim.export.fmi import validate
from cosim.export.fmu_build import build_fmu
from solver.errors import ConfigError


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("master")
    return {
        "hinge": build_fmu("hinge", folder / "hinge.fmu"),
        "aero": build_fmu("linear-aero", folder / "aero.fmu"),
        "harmonic": build_fmu(
            "signal",
            folder / "harmonic.fmu",
            parameters={"kind": "harmonic", "amplitude": 0.05, "frequency": 30.0, "offset": 0.01},
        ),
        "aprbs": build_fmu(
            "signal",
            folder / "aprbs.fmu",
            parameters={"kind": "aprbs", "delta_min": -0.2, "delta_max": 0.15, "seed": 3.0},
        ),
        "folder": folder,
    }


def loop(fmus, **hinge_parameters):
    return (
        [
            FmuSpec("hinge", fmus["hinge"], {"delta_start": 0.05, **hinge_parameters}),
            FmuSpec("aero", fmus["aero"]),
        ],
        [Connection("hinge.delta", "aero.delta"), Connection("aero.C_MH", "hinge.C_MH")],
    )


def test_communication_points_are_t0_plus_n_h(fmus) -> None:
    options = MasterOptions(t_start=0.1, t_end=0.4, step=1e-3)
    result = cosimulate(*loop(fmus), options)
    n = np.arange(301)
    np.testing.assert_array_equal(result.time, 0.1 + n * 1e-3)  # no accumulated drift
    assert result.units["hinge.delta"] == "rad"


def test_ctrl_c_stops_cleanly_with_the_steps_done(fmus) -> None:
    def interrupt(done: int, total: int) -> None:
        if done == 25:
            raise KeyboardInterrupt

    result = cosimulate(*loop(fmus), MasterOptions(t_end=0.5, step=1e-3), on_step=interrupt)
    assert result.status == "interrupted"
    assert len(result.time) == 26 and np.all(np.isfinite(result["hinge.delta"]))


def test_an_fmu_error_ends_the_run_and_keeps_the_results(fmus, tmp_path) -> None:
    # a finite C_MH of -5e306 is an infinite hinge moment: the hinge's first step fails
    specs, connections = loop(fmus)
    specs[1] = FmuSpec("aero", fmus["aero"], {"a": 1e308})
    result = cosimulate(specs, connections, MasterOptions(t_end=0.01, step=1e-3))
    assert result.status == "failed"
    assert "fmi2DoStep" in result.message and "need a finite hinge moment" in result.message
    assert len(result.time) == 1
    path = write_hdf5(result, tmp_path / "failed.h5")
    assert read_hdf5(path).status == "failed"


def test_results_round_trip_with_provenance(fmus, tmp_path) -> None:
    result = cosimulate(*loop(fmus), MasterOptions(t_end=0.05, step=1e-3))
    path = write_hdf5(result, tmp_path / "r.h5", settings={"note": "test"})
    back = read_hdf5(path)
    np.testing.assert_array_equal(back.time, result.time)
    np.testing.assert_array_equal(back["aero.C_MH"], result["aero.C_MH"])
    with h5py.File(path) as f:
        settings = json.loads(f.attrs["settings"])
        assert settings["options"]["step"] == 1e-3 and settings["note"] == "test"
        assert f.attrs["code_version"] and f["values/hinge.delta"].attrs["unit"] == "rad"
    table = np.loadtxt(write_csv(result, tmp_path / "r.csv"), delimiter=",", skiprows=1)
    np.testing.assert_array_equal(table[:, 0], result.time)


def test_signal_fmu_laws(fmus) -> None:
    assert validate(fmus["harmonic"]) == []
    result = cosimulate([FmuSpec("s", fmus["harmonic"])], [], MasterOptions(t_end=0.05, step=5e-4))
    t = result.time
    np.testing.assert_allclose(
        result["s.delta"], 0.01 + 0.05 * np.sin(2 * np.pi * 30 * t), atol=1e-15
    )
    np.testing.assert_allclose(
        result["s.delta_dot"], 2 * np.pi * 30 * 0.05 * np.cos(2 * np.pi * 30 * t), rtol=1e-12
    )
    aprbs = cosimulate([FmuSpec("s", fmus["aprbs"])], [], MasterOptions(t_end=0.5, step=5e-4))
    levels = np.unique(aprbs["s.delta"])
    assert np.all((levels >= -0.2) & (levels <= 0.15)) and 5 < len(levels) < 100


def test_table_signal_interpolates_and_checks_its_input(tmp_path) -> None:
    times, values = np.array([0.0, 0.1, 0.3]), np.array([0.0, 0.02, -0.02])
    assert signals.table(0.05, times, values) == pytest.approx((0.01, 0.2))
    assert signals.table(0.5, times, values) == (pytest.approx(-0.02), 0.0)
    bad = tmp_path / "bad.csv"
    bad.write_text("time,delta\n0,0\n0,1\n")
    with pytest.raises(ConfigError, match="increase strictly"):
        signals.read_table(str(bad))


def test_config_errors_name_the_bad_key() -> None:
    with pytest.raises(ConfigError, match=r"unknown keys \['stepsize'\]"):
        parse_config({"experiment": {"stepsize": 1e-3}, "fmu": [{"name": "a", "path": "a"}]})
    with pytest.raises(ConfigError, match="exactly one of path, build"):
        parse_config({"fmu": [{"name": "a"}]})
    with pytest.raises(ConfigError, match="scheme='newton'"):
        parse_config({"experiment": {"scheme": "newton"}, "fmu": [{"name": "a", "path": "a"}]})


def test_cosim_run_toml_from_the_cli(fmus, tmp_path) -> None:
    config = tmp_path / "loop.toml"
    config.write_text(f"""
[experiment]
t_end = 0.3
step = 5e-4
[[fmu]]
name = "hinge"
path = "{fmus["hinge"]}"
parameters = {{ delta_start = 0.0698 }}
[[fmu]]
name = "aero"
path = "{fmus["aero"]}"
[[connection]]
from = "hinge.delta"
to = "aero.delta"
[[connection]]
from = "aero.C_MH"
to = "hinge.C_MH"
[output]
hdf5 = "out/run.h5"
plot = "out/run.png"
[analysis]
delta = "hinge.delta"
c_mh = "aero.C_MH"
transient = 0.0
""")
    assert load_config(config).options.t_end == 0.3
    result = CliRunner().invoke(app, ["cosim", "run", str(config), "--no-progress"])
    assert result.exit_code == 0, result.output
    # damped oscillator of the default a = 0.05, b = 1e-4: f_d = w sqrt(1 - zeta^2) / 2 pi
    stiff, damp = 0.05 * 47.5e3, 1e-4 * 47.5e3
    zeta = damp / (2 * math.sqrt(stiff * 0.554))
    f_expected = math.sqrt(stiff / 0.554 * (1 - zeta**2)) / (2 * math.pi)
    assert "buzz frequency" in result.output
    back = read_hdf5(tmp_path / "out" / "run.h5")
    assert back.status == "completed" and (tmp_path / "out" / "run.png").stat().st_size > 1000
    with h5py.File(tmp_path / "out" / "run.h5") as f:
        assert f["analysis"].attrs["frequency_zero_crossings"] == pytest.approx(
            f_expected, rel=0.01
        )


def test_checkpoint_and_resume_give_the_uninterrupted_run(fmus, tmp_path) -> None:
    options = MasterOptions(t_end=0.1, step=1e-3)
    full = cosimulate(*loop(fmus), options)
    ckpt = tmp_path / "run.ckpt.h5"

    def interrupt(done: int, total: int) -> None:
        if done == 40:
            raise KeyboardInterrupt

    first = cosimulate(
        *loop(fmus), options, on_step=interrupt, checkpoint=ckpt, checkpoint_every=15
    )
    assert first.status == "interrupted" and "resume from checkpoint" in first.message
    resumed = cosimulate(*loop(fmus), options, checkpoint=ckpt, resume=True)
    assert resumed.status == "completed"
    np.testing.assert_array_equal(resumed["hinge.delta"], full["hinge.delta"])
    np.testing.assert_array_equal(resumed["aero.C_MH"], full["aero.C_MH"])
    with pytest.raises(ConfigError, match="another run"):
        from cosim.coupling.checkpoint import read_checkpoint

        other = cosimulate(*loop(fmus, I_H=0.6), MasterOptions(t_end=0.002, step=1e-3))
        read_checkpoint(ckpt, other.settings)


def test_first_ctrl_c_finishes_the_step_then_stops(fmus) -> None:
    import os
    import signal

    def ctrl_c(done: int, total: int) -> None:
        if done == 10:
            os.kill(os.getpid(), signal.SIGINT)

    result = cosimulate(*loop(fmus), MasterOptions(t_end=0.5, step=1e-3), on_step=ctrl_c)
    assert result.status == "interrupted" and len(result.time) == 11


def test_a_non_finite_coupled_value_stops_the_run(fmus) -> None:
    # a huge aerodynamic stiffness overflows C_MH after the first step (the FMUs refuse
    # non-finite parameters and moments themselves)
    specs, connections = loop(fmus)
    specs[1] = FmuSpec("aero", fmus["aero"], {"a": 1e300})
    result = cosimulate(specs, connections, MasterOptions(t_end=0.01, step=1e-3))
    assert result.status == "failed" and "non-finite" in result.message
    assert len(result.time) == 1
