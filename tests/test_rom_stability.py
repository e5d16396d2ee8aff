"""rom.stability: work per cycle and first harmonic against closed forms (issue 19)."""

import math

import h5py
import numpy as np
import pytest

from rom import stability
from rom.errors import RomFileError, RomInputError

K, A, D0 = 0.45, math.radians(2.0), math.radians(1.3)


def _linear_response(t, delta, a_s, b_d, omega, amp=A):
    """C_MH = c0 - a_s (delta - D0) - b_d delta_dot for the harmonic of eq. H1."""
    delta_dot = amp * omega * np.cos(omega * t)
    return 0.001 - a_s * (delta - D0) - b_d * delta_dot


class LinearAero:
    """C_MH = -a_s (delta - D0) - b_d delta_dot with delta_dot by central differences."""

    def __init__(self, a_s, b_d, dt):
        self.a_s, self.b_d, self.dt = a_s, b_d, dt

    def simulate(self, u):
        return -self.a_s * (u - D0) - self.b_d * np.gradient(u, self.dt)


def test_signal_is_eq_h1_with_the_reduced_frequency():
    t, delta = stability.harmonic_signal(K, A, D0, n_periods=3.0, dt=5e-4)
    f = K * 270.0 / (2.0 * math.pi * 1.0)  # k = 2 pi f c / U
    assert t[1] - t[0] == pytest.approx(5e-4)
    assert t[-1] == pytest.approx(3.0 / f, abs=5e-4)
    assert delta[0] == pytest.approx(D0)
    assert delta[1] > delta[0]  # rising
    assert delta.max() == pytest.approx(D0 + A, rel=1e-4)


@pytest.mark.parametrize("b_d", [2e-4, -3e-4])
def test_damper_gives_minus_pi_b_omega_a_squared(b_d):
    omega = stability.omega_of(K)
    t, delta = stability.harmonic_signal(K, A, D0, n_periods=4.0, dt=2e-5)
    cmh = _linear_response(t, delta, 0.3, b_d, omega)
    exact = -math.pi * b_d * omega * A**2
    w = stability.work_per_cycle(t, delta, cmh, 2 * math.pi / omega, skip_periods=1)
    assert w.per_period.size == 3
    np.testing.assert_allclose(w.per_period, exact, rtol=2e-3)
    assert math.copysign(1, w.mean) == -math.copysign(1, b_d)  # a damper (b > 0) takes energy
    h = stability.first_harmonic(t, delta, cmh, omega)
    assert h.work == pytest.approx(exact, rel=1e-3)
    assert h.magnitude == pytest.approx(A * math.hypot(0.3, b_d * omega), rel=1e-3)
    assert h.phase == pytest.approx(math.atan2(-b_d * omega, -0.3) % (2 * math.pi), abs=1e-3)
    assert h.offset == pytest.approx(0.001, rel=1e-3)
    assert h.delta_amplitude == pytest.approx(A, rel=1e-4)
    assert h.delta_mean == pytest.approx(D0, rel=1e-4)


def test_pure_spring_does_no_work_and_lags_half_a_turn():
    omega = stability.omega_of(0.6)
    t, delta = stability.harmonic_signal(0.6, A, D0, n_periods=3.5, dt=5e-4)
    cmh = -0.5 * (delta - D0)
    w = stability.work_per_cycle(t, delta, cmh, 2 * math.pi / omega)
    assert abs(w.mean) < 1e-6 * math.pi * 0.5 * A**2
    assert w.per_period.size == 2  # 3 whole periods, the first skipped
    assert stability.first_harmonic(t, delta, cmh, omega).phase == pytest.approx(math.pi, 1e-9)


def test_trapezoid_converges_at_second_order_in_the_step():
    omega = stability.omega_of(K)
    exact = -math.pi * 1e-3 * omega * A**2
    errors = []
    for dt in (1e-3, 5e-4):
        t, delta = stability.harmonic_signal(K, A, D0, n_periods=3.0, dt=dt)
        w = stability.work_per_cycle(t, delta, _linear_response(t, delta, 0.3, 1e-3, omega),
                                     2 * math.pi / omega)  # fmt: skip
        errors.append(abs(w.mean - exact))
    assert 3.0 < errors[0] / errors[1] < 5.0


def test_too_short_a_record_is_refused():
    t, delta = stability.harmonic_signal(K, A, n_periods=1.5)
    with pytest.raises(RomInputError, match="whole period"):
        stability.work_per_cycle(t, delta, delta, 2 * math.pi / stability.omega_of(K))
    with pytest.raises(RomInputError, match="finite"):
        stability.work_per_cycle(t, delta, delta * np.nan, 0.01)


def _run(k, amp, dt=5e-4, b_d=1e-4, a_s=0.3):
    t, delta = stability.harmonic_signal(k, amp, D0, n_periods=4.0, dt=dt)
    cmh = _linear_response(t, delta, a_s, b_d, stability.omega_of(k), amp)
    return stability.HarmonicRun(k, amp, D0, t, delta, cmh, name=f"k{k}_A{amp}")


def test_compare_flags_a_model_that_feeds_where_the_cfd_damps():
    runs = [_run(k, amp) for k in (0.3, 0.6) for amp in (A, 2 * A)]
    same = stability.compare(LinearAero(0.3, 1e-4, 5e-4), runs)
    assert [r.amplitude for r in same] == [A, A, 2 * A, 2 * A]  # sorted by amplitude, then k
    assert all(r.same_verdict and abs(r.rel_error) < 0.01 and r.significant for r in same)
    assert stability.summarize(same).met
    wrong = stability.compare(LinearAero(0.3, -1e-4, 5e-4), runs)
    assert not any(r.same_verdict for r in wrong)
    assert all(r.rel_error == pytest.approx(2.0, abs=0.02) for r in wrong)
    s = stability.summarize(wrong)
    assert not s.met and s.n_same_verdict == 0 and s.max_abs_rel_error > 1.9
    md = stability.markdown_table(wrong)
    assert md.count("**opposite**") == 4


def test_noise_makes_a_row_insignificant():
    run = _run(0.45, A, b_d=0.0)  # W = 0 exactly: only noise is left
    rng = np.random.default_rng(0)
    noisy = stability.HarmonicRun(run.k, run.amplitude, D0, run.t, run.delta,
                                  run.cmh + 1e-4 * rng.standard_normal(run.t.size))  # fmt: skip
    (row,) = stability.compare(LinearAero(0.3, 0.0, 5e-4), [noisy])
    assert row.cfd.work_spread > 0
    assert not row.significant


def test_read_harmonic_run_from_attributes_and_from_cfd_provenance(tmp_path):
    run = _run(0.45, A)
    p1 = tmp_path / "a.h5"
    with h5py.File(p1, "w") as f:
        g = f.create_group("history")
        g["t"], g["delta"], g["CMH"] = run.t, run.delta, run.cmh
        f.attrs.update({"k": 0.45, "amplitude": A, "delta_0": D0})
    got = stability.read_harmonic_run(p1)
    assert (got.k, got.amplitude, got.delta_0, got.name) == (0.45, A, D0, "a.h5")
    np.testing.assert_array_equal(got.cmh, run.cmh)
    p2 = tmp_path / "b.h5"
    motion = {"type": "Harmonic", "k_red": 0.45, "amplitude": A, "mean": D0, "u_inf": 250.0,
              "c_ref": 1.0}  # fmt: skip
    with h5py.File(p2, "w") as f:
        g = f.create_group("history")
        g["t"], g["delta"], g["CMH"] = run.t, run.delta, run.cmh
        f.attrs["settings"] = stability.json.dumps({"run": {"motion": motion}})
    got = stability.read_harmonic_run(p2)
    assert got.u_inf == 250.0 and got.omega == pytest.approx(0.45 * 250.0)
    p3 = tmp_path / "c.h5"
    with h5py.File(p3, "w") as f:
        f.create_group("history")
    with pytest.raises(RomFileError, match="history/t"):
        stability.read_harmonic_run(p3)


def _fir_damper(delta, sign, dt=5e-4):
    """C_MH_k = -0.3 (delta_k - D0) - sign 1e-4 (delta_k - delta_{k-1}) / dt: a spring and a
    (sign = +1) damper or (-1) negative damper, exact for a ROM with one input delay."""
    rate = np.diff(delta, prepend=delta[0]) / dt
    return -0.3 * (delta - D0) - sign * 1e-4 * rate


def test_cli_stability_on_a_linear_system(tmp_path):
    import re

    from typer.testing import CliRunner

    import rom
    from cosim.cli.main import app

    u = D0 + math.radians(4.0) * rom.aprbs(3000, -1.0, 1.0, 5, 60, seed=3)
    t = 5e-4 * np.arange(u.size)
    train = tmp_path / "train.h5"
    with h5py.File(train, "w") as f:
        g = f.create_group("history")
        g["t"], g["delta"], g["CMH"] = t, u, _fir_damper(u, +1)
    runner = CliRunner()
    model = tmp_path / "rom.h5"
    small = ["--input-delays", "2", "--output-delays", "2", "--n-monte-carlo", "2",
             "--max-local-models", "3", "--mlp-hidden", "none"]  # fmt: skip
    result = runner.invoke(app, ["rom", "train", str(train), "-o", str(model), *small])
    assert result.exit_code == 0, result.output
    files = {}
    for sign in (+1, -1):
        for k in (0.3, 0.6):
            th, dh = stability.harmonic_signal(k, A, D0, n_periods=3.0)
            path = tmp_path / f"h_{sign:+d}_{k}.h5"
            with h5py.File(path, "w") as f:
                g = f.create_group("history")
                g["t"], g["delta"], g["CMH"] = th, dh, _fir_damper(dh, sign)
                f.attrs.update({"k": k, "amplitude": A, "delta_0": D0})
            files.setdefault(sign, []).append(str(path))
    png, table = tmp_path / "w.png", tmp_path / "w.h5"
    args = ["rom", "stability", str(model), *files[+1], "--plot", str(png), "--table", str(table)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "2 of 2 rows above the noise within 20 %" in result.output
    assert "goal met" in result.output
    assert png.stat().st_size > 10_000
    with h5py.File(table) as f:
        np.testing.assert_allclose(f["k"][()], [0.3, 0.6])
        assert np.all(f["W_cfd"][()] < 0) and np.all(np.abs(f["rel_err"][()]) < 0.05)
        assert "code_version" in f.attrs
    md = tmp_path / "w.md"
    result = runner.invoke(app, ["rom", "stability", str(model), *files[-1], "--markdown", str(md)])
    assert result.exit_code == 0, result.output
    assert "goal NOT met" in result.output
    assert len(re.findall(r"\*\*opposite\*\*", md.read_text())) == 2
    assert (tmp_path / "rom_stability.png").is_file()  # the default beside the model
    result = runner.invoke(app, ["rom", "stability", str(model), str(train), "--overwrite"])
    assert result.exit_code == 2
    assert "not a forced harmonic run" in " ".join(result.output.split())
    # an existing output is kept unless --overwrite; the model is never an output
    again = runner.invoke(app, ["rom", "stability", str(model), *files[-1]])
    assert again.exit_code == 2 and "rom_stability" in again.output
    replaced = runner.invoke(app, ["rom", "stability", str(model), *files[-1], "--overwrite"])
    assert replaced.exit_code == 0, replaced.output
    clash = runner.invoke(app, ["rom", "stability", str(model), *files[-1], "--table", str(model),
                                "--overwrite"])  # fmt: skip
    assert clash.exit_code == 2 and str(model.name) in clash.output
