"""CfdStepper: state copies and HDF5 checkpoints restart bit-identically; bad input is named."""

import dataclasses
import math

import numpy as np
import pytest

from solver.aeroelastic import FreeAileron
from solver.errors import ConfigError, DivergenceError
from solver.stepper import WAKE_SPACING_GROWTH, CfdConfig, CfdStepper, DeflectionRangeError

CFG = CfdConfig(grid="coarse", steady_max_iter=30, subiter_max=4)


@pytest.fixture(scope="module")
def stepper() -> CfdStepper:
    return CfdStepper(CFG)


def deltas(n0: int, n: int) -> list[float]:
    return [math.radians(6.0) * math.sin(0.3 * k) for k in range(n0, n0 + n)]


def test_get_set_state_is_deep_and_exact(stepper: CfdStepper) -> None:
    s0 = stepper.get_state()
    first = [stepper.advance(d).CMH for d in deltas(1, 3)]
    assert stepper.step_count == s0["step_count"] + 3
    assert not np.array_equal(stepper.q, s0["q"])  # the copy was not aliased
    stepper.set_state(s0)
    again = [stepper.advance(d).CMH for d in deltas(1, 3)]
    assert first == again


def test_checkpoint_of_another_grid_is_refused_by_name(stepper: CfdStepper, tmp_path) -> None:
    """A checkpoint whose mesh is not the grid the current code builds for its settings (here:
    one node moved by 1e-6 chords, as a change of the grid code would) is refused with a
    ConfigError naming the file, instead of resuming on the old mesh."""
    import h5py

    path = tmp_path / "ck.h5"
    stepper.save_checkpoint(path)
    CfdStepper.from_checkpoint(path)  # the untouched file loads
    with h5py.File(path, "r+") as f:
        f["mesh/x_n"][5, 5] += 1e-6
    with pytest.raises(ConfigError, match=r"ck\.h5.*another grid"):
        CfdStepper.from_checkpoint(path)


def test_checkpoint_restart_is_bit_identical(stepper: CfdStepper, tmp_path) -> None:
    stepper.advance(math.radians(2.0))
    path = tmp_path / "ck.h5"
    stepper.save_checkpoint(path)
    ref = [stepper.advance(d) for d in deltas(5, 3)]
    restored = CfdStepper.from_checkpoint(path)
    assert restored.config == stepper.config
    out = [restored.advance(d) for d in deltas(5, 3)]
    assert out == ref
    np.testing.assert_array_equal(restored.q, stepper.q)
    assert restored.t == stepper.t and restored.delta == stepper.delta


def test_free_aileron_moves_with_the_hinge_moment(stepper: CfdStepper) -> None:
    """From rest the aileron accelerates with M_H: delta_1 - delta_0 has the sign of C_MH."""
    s0 = stepper.get_state()
    cmh0 = stepper.loads.CMH
    aileron = FreeAileron(
        inertia=0.554, stiffness=0.0, delta_start=stepper.delta, q_inf=stepper.fs.q_inf
    )
    stepper.advance_free(aileron)
    assert aileron.delta_n == stepper.delta
    assert np.sign(stepper.delta - s0["delta"]) == np.sign(cmh0)
    stepper.set_state(s0)


def test_free_aileron_needs_the_flows_time_scheme(stepper: CfdStepper) -> None:
    """A BDF1 hinge equation on a BDF2 flow would be inconsistent in time: refused."""
    aileron = FreeAileron(
        inertia=0.554, stiffness=0.0, delta_start=stepper.delta, q_inf=stepper.fs.q_inf,
        scheme="bdf1",
    )  # fmt: skip
    with pytest.raises(ConfigError, match="'bdf1', the flow with 'bdf2'"):
        stepper.advance_free(aileron)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mach": 1.5}, "mach=1.5"),
        ({"grid": "huge"}, "huge"),
        ({"limiter": "superbee"}, "van_albada"),
        ({"model": "les"}, "euler, rans-sa"),
        ({"delta_start": 0.5}, "15 deg"),
        ({"deflection_limit_deg": 31.0}, "deflection_limit_deg=31.0"),
        ({"delta_start": 0.5, "deflection_limit_deg": 25.0}, "25 deg"),
        ({"dt": -1.0}, "dt=-1.0"),
        ({"model": "rans-sa", "wake_spacing_growth": 2.0}, "wake_spacing_growth=2.0"),
        ({"time_scheme": "crank"}, "time_scheme='crank' is not known: choose one of bdf2, bdf1"),
        ({"time_scheme": "bdf1", "multigrid_levels": 3}, "not available with multigrid"),
    ],
)
def test_bad_config_is_named(kwargs: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        CfdConfig(**kwargs)


def test_wake_spacing_growth_keeps_the_levels_one_refinement_family() -> None:
    """CfdConfig's wake_spacing_growth is per coarse-level wake cell: on every level the first
    wall-normal step at a given wake station is half the next coarser level's, like the wall
    spacing (a q applied per cell of the finer levels' 2x, 4x as many wake cells would make the
    fine wake coarser than the coarse one a fraction of a chord behind the TE)."""
    from solver.grid import geometric_distribution, make_grid, normal_steps

    stations = np.array([1.01, 1.05, 1.2, 1.5, 3.0])
    steps = []
    for level in ("coarse", "medium", "fine"):
        spec = CfdConfig(model="rans-sa", grid=level, wake_spacing_growth=1.3).grid_spec()
        wake = 1.0 + geometric_distribution(spec.n_wake, spec.te_spacing, spec.farfield_radius)
        first = normal_steps(spec)[spec.n_wake :: -1, 0]  # TE node, then down the lower cut
        steps.append(np.interp(stations, wake, first))
        make_grid("naca651213", spec)  # and no level folds (per-cell q folded medium and fine)
    steps = np.array(steps)
    np.testing.assert_allclose(steps[:-1] / steps[1:], 2.0, rtol=0.1)
    assert np.all(np.diff(steps[0]) > 0.0)  # and the step does grow down the wake


def test_deflection_outside_deformation_range_is_refused(stepper: CfdStepper) -> None:
    with pytest.raises(DeflectionRangeError, match="15 deg"):
        stepper.advance(math.radians(20.0))


def test_a_wider_deflection_limit_admits_larger_deflections() -> None:
    # 0.4 rad = 22.9 deg: refused by the default 15 deg range, accepted within 25 deg
    with pytest.raises(ConfigError, match="15 deg"):
        CfdConfig(delta_start=0.4)
    assert CfdConfig(delta_start=0.4, deflection_limit_deg=25.0).delta_max == pytest.approx(
        math.radians(25.0)
    )
    assert CfdConfig(deflection_limit_deg=30.0).delta_max == pytest.approx(math.radians(30.0))


def test_missing_checkpoint_is_named(tmp_path) -> None:
    with pytest.raises(ConfigError, match="does not exist"):
        CfdStepper.from_checkpoint(tmp_path / "nope.h5")


def test_rans_defaults_are_line_implicit_with_a_gentle_ramp_and_explicit_values_win() -> None:
    """rans-sa without pseudo-time options takes the line-implicit scheme and the CFL ramp
    1 -> 20 (`PSEUDO_TIME_DEFAULTS`); given values override; the first 150 steady iterations
    at M 0.82 on the y+ ~ 1 grid stay stable (the Euler ramp 5 -> 200 diverged there at
    iteration 122) and lower the residual."""
    rans = CfdConfig(model="rans-sa")
    assert rans.pseudo_time().implicit == "line"
    assert rans.pseudo_time().cfl(0) < CfdConfig().pseudo_time().cfl(0)
    assert CfdConfig(model="rans-sa", cfl_max=7.0).pseudo_time().cfl_max == 7.0
    assert rans.grid_spec().wake_spacing_growth == WAKE_SPACING_GROWTH["rans-sa"] > 1.0
    assert CfdConfig().grid_spec().wake_spacing_growth == 1.0  # Euler keeps its wake cut
    assert CfdConfig(model="rans-sa", wake_spacing_growth=1.0).grid_spec().wake_spacing_growth == 1
    st = CfdStepper(CfdConfig(model="rans-sa", steady_max_iter=150))
    assert st.steady_result.iterations == 149
    assert st.steady_result.drop_orders > 1.0


def test_a_diverging_step_is_retried_from_its_start_with_a_lower_cfl() -> None:
    """When the sub-iterations of a step diverge, the step restarts from its own initial state
    with the pseudo-time CFL lowered: the result equals, bit for bit, a run configured with
    that lower CFL (so the failed try left nothing behind: flow, time levels, mesh)."""
    from solver.stepper import RETRY_CFL_SCALES

    line = dataclasses.replace(CFG, implicit="line")
    failing = CfdStepper(line)
    lower = CfdStepper(dataclasses.replace(line, cfl_unsteady=50.0 * RETRY_CFL_SCALES[1]))
    tries: list[float] = []
    plain_step = failing.dual.step

    def spoil_then_fail(*args):
        tries.append(args[-1])
        info = plain_step(*args)  # changes the state, then the try fails
        if args[-1] == RETRY_CFL_SCALES[0]:
            raise DivergenceError("forced divergence of the first try")
        return info

    failing.dual.step = spoil_then_fail
    for d in deltas(1, 3):
        assert failing.advance(d).CMH == lower.advance(d).CMH
    assert tries == [RETRY_CFL_SCALES[0], RETRY_CFL_SCALES[1]] * 3
    np.testing.assert_array_equal(failing.q, lower.q)


def test_a_turbulence_run_away_is_a_divergence() -> None:
    """A state whose SA variable ran away (|nu~| of 1e70, rho and p still fine: seen in a
    free-aileron run) is refused like a NaN, naming the cell."""
    from solver.integrators import check_state

    q = np.ones((4, 3, 5))
    q[..., 3] = 3.0
    q[..., 4] = 1e-4
    check_state(q, "a test")
    q[2, 1, 4] = -1e70
    with pytest.raises(DivergenceError, match=r"ran away .* cell \(2, 1\)"):
        check_state(q, "a test")


def test_differentiable_limiter_lets_the_buzz_sub_iterations_converge() -> None:
    """The buzz case's dual-time sub-iterations (M 0.82, alpha -1, coarse, harmonic aileron
    motion 1.3 +- 1 deg at k 0.45 from the steady state at 0 deg): with the switched van
    Albada limiter the pseudo-time residual stalls (a limit cycle of the limiter's switches);
    with the differentiable form (`solver.reconstruction`, Anderson, Thomas & van Leer 1986)
    LU-SGS drives it down (measured: 5.1 / 4.8 against 2.7 / 2.3 orders in 200)."""
    k, u_inf, dt = 0.45, 270.0, 5e-4
    omega = k * u_inf

    def drops(limiter: str) -> list[float]:
        cfg = CfdConfig(limiter=limiter, steady_max_iter=1500, subiter_max=200, subiter_drop=6.0)
        st = CfdStepper(cfg)
        out = []
        for n in (1, 2):
            st.advance(math.radians(1.3 + math.sin(omega * n * dt)))
            out.append(st.last_step.drop_orders)
        return out

    smooth, switched = drops("van_albada_smooth"), drops("van_albada")
    assert min(smooth) >= 4.0, smooth
    assert max(switched) < 3.0, switched
