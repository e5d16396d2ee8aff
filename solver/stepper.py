"""The CFD stepping object: one flow state advanced one physical step at a time.

    cfg = CfdConfig(airfoil="naca651213", mach=0.82, alpha_deg=-1.0, grid="coarse", dt=5e-4)
    st = CfdStepper(cfg)              # grid, deformer, steady solution at cfg.delta_start
    loads = st.advance(delta_next)    # forced: one BDF2 step to t + dt with delta(t + dt) [rad]
    loads = st.advance_free(aileron)  # free: eq. 4 solved inside the sub-iterations
    st.get_state() / st.set_state(s) # deep copies of everything that defines the future
    st.save_checkpoint(path); CfdStepper.from_checkpoint(path)   # bit-identical restart

Time is SI outside (t, dt in s; delta in rad) and nondimensional inside (`solver.state`:
tau = t U_inf / c_ref, so dt_nd = dt U_inf / c_ref, 0.135 for the defaults). The grid moves
with delta only (`solver.deform`); `solver.ale` keeps the BDF2 GCL.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from solver.aeroelastic import FreeAileron
from solver.ale import MovingMesh
from solver.boundary import FarField, far_field_points
from solver.deform import DELTA_LIMIT, AileronDeformer
from solver.errors import ConfigError, DivergenceError
from solver.flux import HARTEN_EPS
from solver.freestream import FreeStream
from solver.fvgeometry import FvGeometry
from solver.grid import GridSpec, StructuredGrid, check_wake_spacing_growth, make_grid
from solver.integrators import (
    DualTime,
    PseudoTimeSettings,
    SteadyResult,
    StepInfo,
    check_state,
    check_time_scheme,
    solve_steady,
)
from solver.loads import Loads, compute_loads, hinge_point
from solver.multigrid import (
    FasMultigrid,
    MultigridDualTime,
    MultigridSettings,
    solve_steady_multigrid,
)
from solver.reconstruction import limiter_id
from solver.residual import Residual
from solver.state import Nondim
from solver.turbulence import NUT_FREESTREAM_RATIO, sa_variant
from solver.viscous import ViscousResidual, friction_loads

MODELS = ("euler", "rans-sa")


class DeflectionRangeError(DivergenceError):
    """The aileron left the allowed range (|delta| <= deflection_limit_deg, 15 deg by default);
    for a free aileron this ends the run like a divergence (state and history saved)."""


RETRY_CFL_SCALES = (1.0, 0.25, 0.0625)  # pseudo-time CFL factors of a step's tries
DEFLECTION_LIMIT_DEG = 15.0  # default range; the mesh deformation itself stays valid to 30 deg
CHECKPOINT_FORMAT = "buzzsim-cfd-checkpoint-1"
GRID_MATCH_TOL = 1e-10  # chords: a checkpoint's nodes against the grid the code builds
PSEUDO_TIME_DEFAULTS: dict[str, dict[str, Any]] = {
    "euler": {
        "cfl_start": 5.0, "cfl_max": 200.0, "cfl_growth": 1.1, "cfl_unsteady": 50.0,
        "implicit": "lusgs",
    },
    "rans-sa": {
        "cfl_start": 1.0, "cfl_max": 20.0, "cfl_growth": 1.05, "cfl_unsteady": 50.0,
        "implicit": "line",
    },
}  # fmt: skip
# wake_spacing_growth per coarse-level wake cell when not given (`CfdConfig`): RANS-SA grids
# relax their y+ ~ 1 first step along the wake cut (steady RAE 2822: 7.3 instead of 5.7 orders,
# coefficients unchanged to 4 digits; docs/validation/rans/README.md, item 8.2); Euler grids,
# with 1e3 times the wall spacing, keep it
WAKE_SPACING_GROWTH: dict[str, float] = {"euler": 1.0, "rans-sa": 1.3}


@dataclass(frozen=True)
class CfdConfig:
    """Every setting of a CFD run (stored in every output).

    Flow: airfoil (naca651213, rae2822, any NACA 4-digit), mach, alpha_deg, u_inf (m/s),
    reynolds (sets rho_inf, q_inf via `FreeStream`; and the viscosity for rans-sa), model
    ("euler", or "rans-sa": Navier-Stokes with Spalart-Allmaras, `solver.viscous`), sa_variant
    (rans-sa only: "sa", the validated default, or "sa-noft2", "sa-r", "sa-comp",
    `solver.turbulence.SA_VARIANTS`).
    Grid: grid level (coarse/medium/fine), farfield_radius (chords, None = GridSpec default),
    wake_spacing_growth q: growth of the first wall-normal step along the wake cut per wake cell
    of the coarse level (1 keeps the wall spacing along the cut; None: the model's default,
    `WAKE_SPACING_GROWTH`, 1.3 for rans-sa); level L (0, 1, 2) takes
    q^(1/2^L) per cell of its 2^L times as many wake cells (`solver.grid.GridSpec`), so the
    step at a given wake station halves from level to level like the wall spacing: the three
    levels stay one refinement family,
    farfield_vortex (point-vortex correction of the far-field state, `solver.boundary.FarField`).
    Time: dt (s), delta_start (rad, the steady initial deflection), time_scheme ("bdf2", the
    default, or "bdf1": implicit Euler, the paper's Fluent setting; flow, mesh GCL and hinge
    equation alike, `solver.integrators`, `solver.ale`, `solver.aeroelastic`).
    Motion: deflection_limit_deg, the largest |delta| a run may reach (default 15 deg, the
    range issue 3 asks the mesh deformation to keep valid; it stays valid to 30 deg).
    Numerics: limiter, entropy_fix, parallel (numba threads), and the pseudo-time settings
    (`solver.integrators.PseudoTimeSettings`) steady_* / subiter_* / cfl_* / implicit; those
    left at None take the model's defaults, `PSEUDO_TIME_DEFAULTS` (rans-sa: the line-implicit
    scheme and a gentle CFL ramp 1 -> 20, with which the y+ ~ 1 grids converge; the Euler
    ramp 5 -> 200 diverges there within ~100 iterations).
    Multigrid: multigrid_levels 0 = single-grid pseudo-time iterations (the default); n >= 2 =
    FAS multigrid V cycles on n levels of the grid's own coarsening (`solver.multigrid`; Euler
    only, at most `solver.multigrid.max_levels` of the grid: coarse 4, medium 5, fine 6) for
    the steady solution and the dual-time sub-iterations; steady_max_iter and subiter_max then
    count cycles. Not the default: on the airfoil grids the steady residual stalls near 4
    orders (`solver.multigrid`, "Measured").
    """

    airfoil: str = "naca651213"
    mach: float = 0.82
    alpha_deg: float = -1.0
    grid: str = "coarse"
    dt: float = 5e-4
    time_scheme: str = "bdf2"
    delta_start: float = 0.0
    u_inf: float = 270.0
    reynolds: float = 20.7e6
    model: str = "euler"
    sa_variant: str = "sa"
    farfield_radius: float | None = None
    farfield_vortex: bool = True
    wake_spacing_growth: float | None = None
    limiter: str = "van_albada"
    entropy_fix: float = HARTEN_EPS
    parallel: bool = False
    cfl_start: float | None = None
    cfl_max: float | None = None
    cfl_growth: float | None = None
    cfl_unsteady: float | None = None
    steady_max_iter: int = 3000
    steady_drop: float = 8.0
    first_order_iter: int = 0
    subiter_max: int = 30
    subiter_drop: float = 3.0
    implicit: str | None = None
    deflection_limit_deg: float = DEFLECTION_LIMIT_DEG
    multigrid_levels: int = 0

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ConfigError(
                f"model={self.model!r} is not available: choose one of {', '.join(MODELS)}"
            )
        if not 0.05 <= self.mach <= 0.95:
            raise ConfigError(f"mach={self.mach!r} is not allowed: need 0.05 <= mach <= 0.95")
        if not self.dt > 0.0:
            raise ConfigError(f"dt={self.dt!r} s is not allowed: need dt > 0")
        if not 0.0 < math.radians(self.deflection_limit_deg) <= DELTA_LIMIT:
            raise ConfigError(
                f"deflection_limit_deg={self.deflection_limit_deg!r} is not allowed: need "
                f"0 < limit <= {math.degrees(DELTA_LIMIT):g} deg (the mesh deformation's range)"
            )
        if not abs(self.delta_start) <= self.delta_max:
            raise ConfigError(
                f"delta_start={math.degrees(self.delta_start):.3g} deg is not allowed: "
                f"need |delta| <= {self.deflection_limit_deg:g} deg"
            )
        check_wake_spacing_growth(self.wake_growth)  # the finer levels' per-cell q is smaller
        if not 0.0 <= self.entropy_fix < 1.0:
            raise ConfigError(f"entropy_fix={self.entropy_fix!r} is not allowed: need [0, 1)")
        limiter_id(self.limiter)
        sa_variant(self.sa_variant)
        if self.sa_variant != "sa" and self.model != "rans-sa":
            raise ConfigError(
                f"sa_variant={self.sa_variant!r} needs model 'rans-sa' (model is {self.model!r})"
            )
        levels = self.multigrid_levels
        if not (isinstance(levels, int) and (levels == 0 or levels >= 2)):
            raise ConfigError(
                f"multigrid_levels={self.multigrid_levels!r} is not allowed: need 0 (single "
                "grid) or an int >= 2"
            )
        check_time_scheme(self.time_scheme)
        if self.multigrid_levels and self.time_scheme != "bdf2":
            raise ConfigError(
                f"time_scheme={self.time_scheme!r} is not available with multigrid "
                "(multigrid_levels > 0): its coarse levels carry the BDF2 terms only"
            )
        if self.multigrid_levels and self.model != "euler":
            raise ConfigError(
                f"multigrid_levels={self.multigrid_levels} is not available for model "
                f"{self.model!r}: multigrid supports euler only"
            )
        self.grid_spec()  # validates the level name and the far-field radius
        self.freestream()
        self.pseudo_time()

    @property
    def wake_growth(self) -> float:
        """wake_spacing_growth, or the model's default `WAKE_SPACING_GROWTH` where None."""
        if self.wake_spacing_growth is None:
            return WAKE_SPACING_GROWTH[self.model]
        return float(self.wake_spacing_growth)

    @property
    def delta_max(self) -> float:
        """The largest allowed |delta|, rad."""
        return math.radians(self.deflection_limit_deg)

    def freestream(self) -> FreeStream:
        """Dimensional free stream (validates mach, alpha, u_inf, reynolds)."""
        return FreeStream(
            mach=self.mach, u_inf=self.u_inf, reynolds=self.reynolds, alpha_deg=self.alpha_deg
        )

    def grid_spec(self) -> GridSpec:
        """The GridSpec of the level, with the far-field radius if given; rans-sa: the RANS
        level at `reynolds` (`GridSpec.rans_level`: y+ <= 1 wall spacing, 2x normal cells)."""
        level = GridSpec.LEVELS.get(self.grid, 0)
        per_cell = self.wake_growth ** (1.0 / 2**level)
        over: dict[str, float] = {"wake_spacing_growth": per_cell}
        if self.farfield_radius is not None:
            over["farfield_radius"] = float(self.farfield_radius)
        if self.model == "rans-sa":
            return GridSpec.rans_level(self.grid, self.reynolds, **over)
        return GridSpec.level(self.grid, **over)

    def pseudo_time(self) -> PseudoTimeSettings:
        """Pseudo-time settings: the given cfl_* / implicit, the model's defaults elsewhere."""
        resolved = {
            name: default if getattr(self, name) is None else getattr(self, name)
            for name, default in PSEUDO_TIME_DEFAULTS[self.model].items()
        }
        return PseudoTimeSettings(
            max_iter=self.steady_max_iter,
            drop_orders=self.steady_drop,
            first_order_iter=self.first_order_iter,
            subiter_max=self.subiter_max,
            subiter_drop=self.subiter_drop,
            **resolved,
        )

    @property
    def dt_nondim(self) -> float:
        """dt U_inf / c_ref."""
        return self.dt * self.u_inf / self.freestream().c_ref

    def as_dict(self) -> dict[str, Any]:
        """All fields (JSON-friendly)."""
        return dataclasses.asdict(self)


class CfdStepper:
    """Flow state, grid and time levels of one CFD run (module docstring).

    Parameters
    ----------
    config : CfdConfig
    steady : run the steady initial solution (False only to restore a checkpoint into).
    """

    def __init__(self, config: CfdConfig, *, steady: bool = True) -> None:
        self.config = config
        self.nondim = Nondim(config.mach, config.alpha_deg)
        self.fs = config.freestream()
        self.grid: StructuredGrid = make_grid(config.airfoil, config.grid_spec())
        self.deformer = AileronDeformer(self.grid)
        self.hinge = hinge_point(config.airfoil)
        x0, y0 = self.deformer.nodes(config.delta_start)
        self.geo = FvGeometry.from_nodes(x0, y0, FvGeometry.from_grid(self.grid).j0_kind)
        self.mesh = MovingMesh(x0, y0, config.time_scheme)
        self._x_trial, self._y_trial = x0.copy(), y0.copy()  # nodes the geometry is set to
        w_inf = self.nondim.primitive()
        if config.model == "rans-sa":  # the SA variable nu~ of the free stream
            w_inf = np.append(w_inf, NUT_FREESTREAM_RATIO / config.reynolds)
        self.far = FarField(
            far_field_points(x0, y0), w_inf, config.mach, config.alpha_deg,
            vortex=config.farfield_vortex,
        )  # fmt: skip
        numerics = {"limiter": config.limiter, "entropy_fix": config.entropy_fix}
        if config.model == "rans-sa":
            self.op: Residual = ViscousResidual(
                self.geo.shape, self.far, mach=config.mach, reynolds=config.reynolds,
                t_inf=self.fs.t_inf, turbulence=config.sa_variant, parallel=config.parallel,
                **numerics,
            )  # fmt: skip
        else:
            self.op = Residual(self.geo.shape, self.far, parallel=config.parallel, **numerics)
        self.q = self.nondim.uniform_state(*self.geo.shape, nvar=len(w_inf))
        self.q[..., 4:] = w_inf[4:]  # rho_inf = 1: rho nu~ = nu~
        self.t = 0.0
        self.delta = config.delta_start
        self.step_count = 0
        self.last_step: StepInfo | None = None
        self.steady_result: SteadyResult | None = None
        self.mgrid: FasMultigrid | None = None
        if config.multigrid_levels >= 2:
            self.mgrid = FasMultigrid(
                x0, y0, self.geo, self.op, config.pseudo_time(),
                MultigridSettings(levels=config.multigrid_levels), parallel=config.parallel,
            )  # fmt: skip
        self.dual = self._dual_time()
        self.loads = self._loads(friction=True)
        if steady:
            self.solve_steady()

    def _dual_time(self) -> DualTime:
        """The time levels (BDF2 or BDF1) from the current state: FAS sub-iterations with
        multigrid (BDF2 only)."""
        cfg = self.config
        if self.mgrid is None:
            return DualTime(
                self.q, self.geo.vol, cfg.pseudo_time(), parallel=cfg.parallel,
                scheme=cfg.time_scheme,
            )  # fmt: skip
        return MultigridDualTime(
            self.q, self.geo.vol, cfg.pseudo_time(), parallel=cfg.parallel, mgrid=self.mgrid,
            nodes=lambda: (self._x_trial, self._y_trial),
        )  # fmt: skip

    @property
    def dt(self) -> float:
        """Physical time step, s."""
        return self.config.dt

    def solve_steady(self, callback: Callable[[int, float], None] | None = None) -> SteadyResult:
        """Converge the steady flow at the current deflection (LU-SGS, local time steps); the
        time levels restart from it as a static past. `callback(iteration, residual)`. With
        `CfdConfig.multigrid_levels` >= 2 the iteration is FAS multigrid cycles instead
        (`solver.multigrid.solve_steady_multigrid`)."""
        settings = self.config.pseudo_time()

        def vortex(_it: int) -> None:
            self.far.update(self._loads().CL)

        if self.mgrid is not None:
            self.mgrid.update_geometry(self._x_trial, self._y_trial, None)
            self.steady_result = solve_steady_multigrid(
                self.q, self.geo, self.op, settings, self.mgrid, callback=callback,
                before_iteration=vortex,
            )  # fmt: skip
        else:
            self.steady_result = solve_steady(
                self.q, self.geo, self.op, settings, parallel=self.config.parallel,
                callback=callback, before_iteration=vortex,
            )  # fmt: skip
        self.dual = self._dual_time()
        self.loads = self._loads(friction=True)
        return self.steady_result

    def _loads(self, friction: bool = False) -> Loads:
        """CL, CD, CM, CMH of the current state on the current (trial) wall; with `friction`
        (viscous models) CL, CD, CM include the skin friction (one residual evaluation); CMH
        is always the pressure hinge moment (DEVELOPERS.md)."""
        g = self.grid
        p_wall = self.op.wall_pressure(self.q, self.geo)[g.i_te_lower : g.i_te_upper]
        xw = self._x_trial[g.i_te_lower : g.i_te_upper + 1, 0]
        yw = self._y_trial[g.i_te_lower : g.i_te_upper + 1, 0]
        loads = compute_loads(
            xw, yw, self.nondim.cp(p_wall), alpha_deg=self.config.alpha_deg, hinge=self.hinge
        )
        if friction and isinstance(self.op, ViscousResidual):
            cf = self.op.wall_friction(self.geo, self.q)[0][g.i_te_lower : g.i_te_upper]
            cl, cd, cm = friction_loads(xw, yw, cf, self.config.alpha_deg)
            loads = dataclasses.replace(loads, CL=loads.CL + cl, CD=loads.CD + cd, CM=loads.CM + cm)
        return loads

    def _move_to(self, delta: float) -> None:
        if not abs(delta) <= self.config.delta_max:
            raise DeflectionRangeError(
                f"delta={math.degrees(delta):.4g} deg is outside the allowed range "
                f"|delta| <= {self.config.deflection_limit_deg:g} deg (deflection_limit_deg; "
                f"the mesh deformation allows up to {math.degrees(DELTA_LIMIT):g} deg)"
            )
        self._x_trial, self._y_trial = self.deformer.nodes(delta)
        self.mesh.set_trial_nodes(self._x_trial, self._y_trial, self.config.dt_nondim, self.geo)

    def _finish_step(self, info: StepInfo, delta_next: float) -> Loads:
        self.dual.accept(self.q, self.geo.vol)
        self.mesh.accept(self._x_trial, self._y_trial)
        self.step_count += 1
        self.t = self.step_count * self.config.dt
        self.delta = delta_next
        self.last_step = info
        self.loads = self._loads(friction=True)
        return self.loads

    def _sub_iterate(
        self, prepare: Callable[[], None], before: Callable[[int], None] | None = None
    ) -> StepInfo:
        """`prepare()` then the dual-time sub-iterations of one step; if they diverge, the step
        restarts from its initial state with the pseudo-time CFL lowered (`RETRY_CFL_SCALES`);
        the last try's DivergenceError, and any DeflectionRangeError, reach the caller."""
        saved = self.get_state()
        dt_nd = self.config.dt_nondim
        for scale in RETRY_CFL_SCALES[:-1]:
            prepare()
            try:
                return self.dual.step(self.q, self.geo, self.op, dt_nd, before, scale)
            except DeflectionRangeError:
                raise
            except DivergenceError:
                self.set_state(saved)
        prepare()
        return self.dual.step(self.q, self.geo, self.op, dt_nd, before, RETRY_CFL_SCALES[-1])

    def advance(self, delta_next: float) -> Loads:
        """One physical step to t + dt with the prescribed deflection delta(t + dt) [rad]."""
        delta_next = float(delta_next)
        self.far.update(self.loads.CL)
        info = self._sub_iterate(lambda: self._move_to(delta_next))
        return self._finish_step(info, delta_next)

    def advance_free(self, aileron: FreeAileron) -> Loads:
        """One physical step with the free aileron of eq. 4, strongly coupled: before every
        sub-iteration delta^{n+1} is re-solved from the current hinge moment and the grid moved.
        The aileron's time scheme must be the flow's (CfdConfig.time_scheme)."""
        if aileron.scheme != self.config.time_scheme:
            raise ConfigError(
                f"the aileron integrates with {aileron.scheme!r}, the flow with "
                f"{self.config.time_scheme!r}: use one time scheme for both"
            )
        dt = self.config.dt
        trial = {"delta": aileron.delta_n}
        self.far.update(self.loads.CL)

        def couple(_k: int) -> None:
            cmh = self._loads().CMH
            delta = aileron.delta_next(aileron.moment(cmh), dt)
            trial["delta"] = delta
            self._move_to(delta)

        info = self._sub_iterate(lambda: None, couple)
        aileron.accept(trial["delta"], dt)
        return self._finish_step(info, trial["delta"])

    # -- state ------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """Deep copy of the full state (flow, time levels, mesh history, time, deflection)."""
        return {
            "q": self.q.copy(),
            "t": self.t,
            "delta": self.delta,
            "step_count": self.step_count,
            "dual": self.dual.get_state(),
            "mesh": self.mesh.get_state(),
            "far_cl": self.far.cl,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a `get_state` copy (the copy is not aliased)."""
        self.q[...] = state["q"]
        self.t = float(state["t"])
        self.delta = float(state["delta"])
        self.step_count = int(state["step_count"])
        self.dual.set_state(state["dual"])
        self.mesh.set_state(state["mesh"])
        self._x_trial, self._y_trial = self.mesh.x_n.copy(), self.mesh.y_n.copy()
        self.geo.update_nodes(self._x_trial, self._y_trial)
        self.far.update(float(state["far_cl"]))
        self.loads = self._loads(friction=True)

    def save_checkpoint(
        self,
        path: str | Path,
        extra: dict[str, Any] | None = None,
        run: dict[str, Any] | None = None,
    ) -> None:
        """Write config and full state to HDF5 (`extra`: flat float/array items, e.g. an
        aileron state, stored in group `extra`; `run`: what the run does beyond the config,
        e.g. its motion, as the JSON attribute ``run`` that a resume is checked against)."""
        from solver.files import atomic_path

        state = self.get_state()
        with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
            f.attrs["format"] = CHECKPOINT_FORMAT
            f.attrs["config"] = json.dumps(self.config.as_dict())
            if run is not None:
                f.attrs["run"] = json.dumps(run, default=str, sort_keys=True)
            for key in ("t", "delta", "step_count", "far_cl"):
                f.attrs[key] = state[key]
            f.create_dataset("q", data=state["q"])
            for group in ("dual", "mesh"):
                g = f.create_group(group)
                for key, value in state[group].items():
                    g.create_dataset(key, data=value)
            g = f.create_group("extra")
            for key, value in (extra or {}).items():
                g.create_dataset(key, data=value)

    @classmethod
    def from_checkpoint(cls, path: str | Path) -> CfdStepper:
        """A stepper restored from `save_checkpoint` (no steady solve; bit-identical)."""
        st, _ = cls.load_checkpoint(path)
        return st

    @classmethod
    def load_checkpoint(cls, path: str | Path) -> tuple[CfdStepper, dict[str, Any]]:
        """(stepper, extra) from a checkpoint file."""
        path = Path(path)
        if not path.is_file():
            raise ConfigError(f"checkpoint {str(path)!r} does not exist")
        try:
            f = h5py.File(path, "r")
        except OSError as exc:
            raise ConfigError(f"checkpoint {str(path)!r} is not an HDF5 file: {exc}") from None
        with f:
            if f.attrs.get("format") != CHECKPOINT_FORMAT:
                raise ConfigError(
                    f"{str(path)!r} is not a buzzsim CFD checkpoint (format "
                    f"{f.attrs.get('format')!r}, need {CHECKPOINT_FORMAT!r})"
                )
            config = CfdConfig(**json.loads(f.attrs["config"]))
            state = {
                "q": f["q"][...],
                "t": float(f.attrs["t"]),
                "delta": float(f.attrs["delta"]),
                "step_count": int(f.attrs["step_count"]),
                "far_cl": float(f.attrs["far_cl"]),
                "dual": {k: v[...] for k, v in f["dual"].items()},
                "mesh": {k: v[...] for k, v in f["mesh"].items()},
            }
            extra = {k: v[()] for k, v in f["extra"].items()}
        st = cls(config, steady=False)
        st._check_same_grid(state, path)
        st.set_state(state)
        check_state(st.q, f"checkpoint {str(path)!r}")
        return st, extra

    def _check_same_grid(self, state: dict[str, Any], path: Path) -> None:
        """Raise ConfigError unless the checkpoint's mesh nodes are the nodes this code builds
        for its settings at its deflection: after a change of the grid code a checkpoint would
        otherwise resume on its old mesh with the new grid's metrics."""
        x_ref, y_ref = self.deformer.nodes(state["delta"])
        x, y = state["mesh"]["x_n"], state["mesh"]["y_n"]
        offset = np.inf if x.shape != x_ref.shape else max(
            float(np.abs(x - x_ref).max()), float(np.abs(y - y_ref).max())
        )  # fmt: skip
        if not offset <= GRID_MATCH_TOL:
            raise ConfigError(
                f"checkpoint {str(path)!r} was written on another grid than this code builds for "
                f"its settings (largest node offset {offset:.3g} chords, nodes {x.shape} vs "
                f"{x_ref.shape}): start the run afresh, or resume with the code version named in "
                "its provenance"
            )
