"""`buzzsim signal aprbs|spring` and `buzzsim rom orders` (issue 20: training data designed
for the case): the hold times follow the buzz period, the spring gives the quasi-steady
frequency of eq. 4, the orders are those of a system with known memory."""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import rom
from cosim.cli.main import app
from rom.signals import holds_for_buzz

runner = CliRunner(env={"COLUMNS": "400"})


def test_holds_follow_the_buzz_period() -> None:
    # the paper's k = 0.76 at dt 5e-4 s, U 270 m/s: T_B = 2 pi / (0.76 * 270 * 5e-4) = 61.2
    assert holds_for_buzz(0.76) == (15, 122, 61)
    period = 2 * math.pi / (0.42 * 270 * 5e-4)  # the tutorial case's k ~ 0.42: 111 steps
    assert holds_for_buzz(0.42) == (round(period / 4), round(2 * period), round(period))
    with pytest.raises(rom.RomInputError, match="k_red"):
        holds_for_buzz(0.0)


def test_aprbs_csv_has_the_designed_levels_holds_and_rate(tmp_path) -> None:
    out = tmp_path / "aprbs.csv"
    res = runner.invoke(app, ["signal", "aprbs", "-o", str(out), "--steps", "3000", "--buzz-k",
                              "0.45", "--center", "1.3", "--delta-max", "3", "--max-rate", "0.5"])
    assert res.exit_code == 0, res.output
    t, d = np.loadtxt(out, delimiter=",", skiprows=1).T
    np.testing.assert_allclose(np.diff(t), 5e-4)
    _, _, start = holds_for_buzz(0.45)
    assert np.all(d[:start] == 1.3)  # first hold at the centre (the steady start)
    assert d.min() >= 1.3 - 3 - 1e-9 and d.max() <= 1.3 + 3 + 1e-9
    assert np.max(np.abs(np.diff(d))) <= 0.5 + 1e-9
    assert runner.invoke(app, ["signal", "aprbs", "-o", str(out)]).exit_code == 2  # exists


def test_spring_gives_the_quasi_steady_frequency_of_eq_4(monkeypatch) -> None:
    """With C_MH = -a (delta - 1.3 deg) the free aileron rests at 1.3 deg and oscillates at
    omega^2 = q c^2 a / I_H."""
    import solver.stepper as stepper

    a = 0.5

    class LinearSpring:
        def __init__(self, cfg) -> None:
            self.loads = type("Loads", (), {"CMH": -a * (cfg.delta_start - math.radians(1.3))})()
            self.steady_result = type("Steady", (), {"history": [1.0, 1e-6]})()

    monkeypatch.setattr(stepper, "CfdStepper", LinearSpring)
    res = runner.invoke(app, ["signal", "spring", "--mach", "0.82", "--inertia", "0.554"])
    assert res.exit_code == 0, res.output
    fs = stepper.CfdConfig(mach=0.82).freestream()
    k_expected = math.sqrt(fs.q_inf * a / 0.554) / fs.u_inf
    assert f"k = {k_expected:.3f}" in res.output
    assert "dC_MH/d delta = -0.5000" in res.output
    assert "equilibrium (C_MH = 0 on the secant): delta = +1.30 deg" in res.output
    assert "signal chirp --center 1.30" in res.output


def test_rom_orders_finds_the_memory_of_a_known_system(tmp_path) -> None:
    u = rom.aprbs(4000, -1.0, 1.0, 1, 6, seed=1)
    y = np.zeros_like(u)  # nonlinear NARX with m = 1, n = 2 (as tests/test_rom_basics.py)
    for k in range(2, u.size):
        y[k] = 0.6 * y[k - 1] - 0.3 * y[k - 2] + np.tanh(u[k]) + 0.4 * u[k - 1] ** 2
    data = tmp_path / "narx.h5"
    with h5py.File(data, "w") as f:
        f["history/t"], f["history/delta"], f["history/CMH"] = np.arange(u.size) * 5e-4, u, y
    res = runner.invoke(app, ["rom", "orders", str(data), "--max-order", "6"])
    assert res.exit_code == 0, res.output
    assert "m = 1 (input), n = 2 (output)" in res.output
    assert "--input-delays 1 --output-delays 2" in res.output


def test_chirp_sweeps_the_buzz_range_at_each_amplitude(tmp_path) -> None:
    """Each part sweeps k linearly from k0 to k1: its phase advances by U dt N (k0 + k1) / 2,
    so it crosses the centre that many times over pi; its peak is the part's amplitude."""
    out = tmp_path / "chirp.csv"
    res = runner.invoke(app, ["signal", "chirp", "-o", str(out), "--steps", "4000",
                              "--center", "1.3", "--amplitudes", "0.5,1,3,6"])  # fmt: skip
    assert res.exit_code == 0, res.output
    d = np.loadtxt(out, delimiter=",", skiprows=1)[:, 1]
    assert np.all(d[:60] == 1.3)
    body = d[60:] - 1.3
    part = body.size // 4
    for j, amp in enumerate((0.5, 1.0, 3.0, 6.0)):
        seg = body[j * part + part // 10 : (j + 1) * part]  # after the amplitude ramp
        assert np.max(np.abs(seg)) == pytest.approx(amp, rel=0.01)
        crossings = np.count_nonzero(np.diff(np.signbit(body[j * part : (j + 1) * part])))
        expected = 270.0 * 5e-4 * part * (0.2 + 1.0) / 2 / math.pi
        assert abs(crossings - expected) <= 2
    # continuous: no step beyond A omega_max dt of the largest sweep (deg)
    assert np.max(np.abs(np.diff(d))) <= 6.0 * (1.0 * 270.0) * 5e-4 * 1.01


#: sweep -> (phase over a sweep per U T, fraction of the sweep at the split, what it splits):
#: period: 1/k linear, phi = U T ln(k1/k0) / (1/k0 - 1/k1), the octaves 0.2-0.4 and 0.4-0.8
#: (1/k = 2.5 a third of the way from 5 to 1.25) hold the same cycles (dN ~ dk / k);
#: log: k = k0 (k1/k0)^(t/T), phi = U T (k1 - k0) / ln(k1/k0), k 0.2-0.5 and 0.5-0.8 (equal
#: widths, k = 0.5 at t/T = ln 2.5 / ln 4) hold the same cycles (dN ~ dk)
SWEEPS = {
    "period": (math.log(4.0) / (1 / 0.2 - 1 / 0.8), (5 - 2.5) / (5 - 1.25)),
    "log": ((0.8 - 0.2) / math.log(4.0), math.log(2.5) / math.log(4.0)),
}


@pytest.mark.parametrize("sweep", sorted(SWEEPS))
def test_sweep_puts_its_cycles_where_its_law_says(tmp_path, sweep) -> None:
    """The zero crossings of one sweep of k 0.2 -> 0.8 number phi / pi, and split in two
    equal halves at the k the law predicts (SWEEPS); a k-linear sweep gives the slow octave
    a third of the fast one's."""
    out = tmp_path / "chirp.csv"
    res = runner.invoke(app, ["signal", "chirp", "-o", str(out), "--steps", "8060",
                              "--amplitudes", "1", "--k-min", "0.2", "--k-max", "0.8",
                              "--sweep", sweep])  # fmt: skip
    assert res.exit_code == 0, res.output
    body = np.loadtxt(out, delimiter=",", skiprows=1)[60:, 1]
    phase_per_ut, split_fraction = SWEEPS[sweep]
    crossings = np.flatnonzero(np.diff(np.signbit(body)))
    assert abs(crossings.size - 270.0 * 5e-4 * body.size * phase_per_ut / math.pi) <= 2
    split = body.size * split_fraction
    slow, fast = np.count_nonzero(crossings < split), np.count_nonzero(crossings >= split)
    assert abs(slow - fast) <= 2


def test_chirp_refuses_an_unknown_sweep(tmp_path) -> None:
    res = runner.invoke(app, ["signal", "chirp", "-o", str(tmp_path / "c.csv"), "--sweep", "cos"])
    assert res.exit_code != 0
    assert "sweep='cos'" in res.output and "'period' or 'log'" in res.output


def test_steady_holds_reach_each_offset_at_the_rate_and_hold_it(tmp_path) -> None:
    from rom.signals import holds_signal

    offsets = (2.5, -2.5, 4.0)
    delta = np.degrees(holds_signal(660, offsets_deg=offsets, center_deg=1.3, start_hold=60))
    assert delta.size == 661 and np.all(delta[:60] == 1.3)
    assert np.max(np.abs(np.diff(delta))) <= 1.0 + 1e-12  # at most 1 deg per step
    for j, level in enumerate(offsets):  # 200 steps per level; reached after <= 7 steps
        part = delta[60 + 200 * j + 7 : 60 + 200 * (j + 1)]
        np.testing.assert_allclose(part, 1.3 + level, rtol=0, atol=1e-12)
    with pytest.raises(rom.RomInputError, match="n_steps"):
        holds_signal(70, offsets_deg=offsets)
    out = tmp_path / "holds.csv"
    res = runner.invoke(app, ["signal", "holds", "--center", "1.3", "--steps", "660",
                              "--offsets", "2.5,-2.5,4", "-o", str(out)])  # fmt: skip
    assert res.exit_code == 0, res.output
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 1], delta, rtol=0, atol=1e-9)
    again = runner.invoke(app, ["signal", "holds", "--center", "1.3", "-o", str(out)])
    assert again.exit_code == 2 and "exists" in again.output
