"""`buzzsim cfd`: a tiny forced and free run with the results layout, resume, and clear
errors (exit code 2, one line, no traceback) for bad input."""

import json

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from solver.cli import app

runner = CliRunner()
FAST = ["--steady-iter", "20", "--subiter", "3"]


def test_forced_run_writes_history_and_resumes(tmp_path) -> None:
    out = tmp_path / "forced.h5"
    args = ["forced", "--signal", "harmonic", "--k", "0.76", "--t-end", "0.0015", "-o", str(out)]
    res = runner.invoke(app, [*args, *FAST, "--checkpoint-every", "2"])
    assert res.exit_code == 0, res.output
    assert res.output.strip().splitlines()[-1].startswith("t = 0.0015 s")
    with h5py.File(out) as f:
        h = f["history"]
        for key in ("t", "delta", "CL", "CD", "CM", "CMH", "subiterations", "residual_drop"):
            assert h[key].shape == (4,)
        np.testing.assert_allclose(h["t"][...], [0.0, 5e-4, 1e-3, 1.5e-3])
        assert f.attrs["CMH"] == h["CMH"][-1]
        assert "settings" in f.attrs and "q_inf" in f.attrs["settings"]
    # resume the checkpoint of step 2 to 2.5e-3 s: the overlapping steps repeat exactly
    ck = tmp_path / "forced.checkpoint.h5"
    out2 = tmp_path / "resumed.h5"
    args2 = ["forced", "--t-end", "0.0025", "--resume", str(ck), "-o", str(out2), *FAST]
    res = runner.invoke(app, args2)
    assert res.exit_code == 0, res.output
    with h5py.File(out) as f, h5py.File(out2) as g:
        np.testing.assert_array_equal(g["history"]["CMH"][:4], f["history"]["CMH"][...])
        assert g["history"]["t"].shape == (6,)


def test_free_run(tmp_path) -> None:
    out = tmp_path / "free.h5"
    args = ["free", "--delta-start", "4", "--t-end", "0.001", "-o", str(out), *FAST]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    with h5py.File(out) as f:
        delta = f["history"]["delta"][...]
    assert delta[0] == pytest.approx(np.radians(4.0)) and delta[-1] != delta[0]
    table = np.loadtxt(out.with_suffix(".csv"), delimiter=",", skiprows=1)
    np.testing.assert_array_equal(table[:, 1], delta)  # the CSV is the history
    assert "sub-iteration cap" in res.output  # 3 sub-iterations never reach 3 orders
    assert "steady start stopped" in res.output


def test_free_run_prints_the_buzz_analysis_and_plots(tmp_path) -> None:
    out = tmp_path / "free.h5"
    res = runner.invoke(app, ["free", "--t-end", "0.02", "-o", str(out), *FAST])
    assert res.exit_code == 0, res.output
    assert "no oscillation detected" in res.output or "buzz frequency" in res.output
    assert out.with_suffix(".png").stat().st_size > 1000


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["steady", "--mach", "1.7"], "mach=1.7"),
        (["steady", "--grid", "huge"], "'huge' is not known"),
        (["steady", "--airfoil", "naca12"], "naca12"),
        (["forced", "--signal", "missing.csv", "--t-end", "1"], "does not exist"),
        (["forced", "--signal", "chirp", "--t-end", "1"], "harmonic, step or a FILE.csv"),
        (["forced", "--signal", "harmonic"], "--periods or --t-end"),
        (["forced", "--delta-min", "5", "--delta-max", "1", "--periods", "1"], "delta_min"),
        (["free", "--inertia", "-1"], "inertia=-1"),
        (["forced", "--delta-max", "20", "--periods", "1"], "allows |delta| <= 15 deg"),
        (["free", "--delta-start", "20"], "15 deg"),
        (["forced", "--t-end", "1", "--resume", "nope.h5"], "does not exist"),
        (["steady", "--model", "rans-sa", "--sa-variant", "sa-x"], "'sa-x' is not known"),
        (["steady", "--sa-variant", "sa-noft2"], "needs model 'rans-sa'"),
        (["free", "--time-scheme", "bdf3"], "'bdf3' is not known: choose one of bdf2, bdf1"),
    ],
)
def test_bad_input_is_one_clear_error(args: list[str], match: str, tmp_path) -> None:
    res = runner.invoke(app, [*args, "-o", str(tmp_path / "x.h5")])
    assert res.exit_code == 2
    assert match in res.output
    assert "Traceback" not in res.output


def test_bad_csv_signal_is_named(tmp_path) -> None:
    bad = tmp_path / "sig.csv"
    bad.write_text("t,delta_deg\n0,1\n0.001,nan\n")
    res = runner.invoke(app, ["forced", "--signal", str(bad), "-o", str(tmp_path / "x.h5")])
    assert res.exit_code == 2 and "not finite" in res.output


def test_divergence_stops_with_last_good_state_saved(tmp_path, monkeypatch) -> None:
    """A DivergenceError in step 2 ends the run: the state after step 1 is the checkpoint and
    the history so far is written; the error names both files."""
    from solver.errors import DivergenceError
    from solver.motion import Harmonic
    from solver.runs import read_history, run_forced
    from solver.stepper import CfdConfig, CfdStepper

    real_advance = CfdStepper.advance

    def failing(self, delta):
        if self.step_count == 1:
            self.q[0, 0, 0] = float("nan")  # leaves a broken state behind, as a blow-up does
            raise DivergenceError("the flow diverged in sub-iteration 3: residual NaN")
        return real_advance(self, delta)

    monkeypatch.setattr(CfdStepper, "advance", failing)
    cfg = CfdConfig(steady_max_iter=20, subiter_max=3)
    out, ck = tmp_path / "r.h5", tmp_path / "ck.h5"
    motion = Harmonic.from_min_max(-0.1, 0.1, 0.76)
    with pytest.raises(DivergenceError, match=r"last good state saved to .*ck\.h5"):
        run_forced(cfg, motion, 0.002, out, checkpoint=ck)
    assert read_history(out)["t"].tolist() == [0.0, 5e-4]
    monkeypatch.setattr(CfdStepper, "advance", real_advance)
    restored = CfdStepper.from_checkpoint(ck)
    assert restored.step_count == 1 and np.isfinite(restored.q).all()


def test_reduced_frequency_of_a_sampled_sine() -> None:
    from solver.runs import dominant_reduced_frequency

    u_inf, k = 270.0, 0.76
    t = np.arange(0.0, 0.2, 5e-4)
    omega = k * u_inf  # c_ref = 1 m
    growing = 0.1 + np.exp(20.0 * t) * np.sin(omega * t)
    assert dominant_reduced_frequency(t, np.sin(omega * t), u_inf) == pytest.approx(k, rel=1e-3)
    assert dominant_reduced_frequency(t, growing, u_inf) == pytest.approx(k, rel=2e-2)
    assert np.isnan(dominant_reduced_frequency(t[:50], np.sin(omega * t[:50]), u_inf))


def test_limiter_and_sub_iteration_drop_reach_the_run(tmp_path) -> None:
    out = tmp_path / "forced.h5"
    args = ["forced", "--t-end", "0.001", "-o", str(out), *FAST,
            "--limiter", "van_albada_smooth", "--subiter-drop", "2.5"]  # fmt: skip
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    with h5py.File(out) as f:
        settings = json.loads(f.attrs["settings"])
    assert settings["cfd"]["limiter"] == "van_albada_smooth"
    assert settings["cfd"]["subiter_drop"] == 2.5
    assert "van_albada_smooth lets them converge" not in res.output  # the hint is for van_albada


def test_time_scheme_reaches_the_run(tmp_path) -> None:
    """--time-scheme bdf1 is the run's setting (stored in its provenance)."""
    out = tmp_path / "free.h5"
    res = runner.invoke(app, ["free", "--t-end", "0.001", "-o", str(out), *FAST,
                              "--time-scheme", "bdf1"])  # fmt: skip
    assert res.exit_code == 0, res.output
    with h5py.File(out) as f:
        assert json.loads(f.attrs["settings"])["cfd"]["time_scheme"] == "bdf1"


def test_unknown_limiter_is_named_with_the_known_ones(tmp_path) -> None:
    res = runner.invoke(app, ["steady", "--limiter", "superbee", "-o", str(tmp_path / "s.h5")])
    assert res.exit_code == 2
    assert "superbee" in res.output and "van_albada_smooth" in res.output
