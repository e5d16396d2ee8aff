"""CFD FMU: the buzzsim finite-volume solver (`solver.stepper.CfdStepper`) as an FMI 2.0
co-simulation slave.

Parameters name the case (flow model, airfoil, grid level, Mach, alpha, physical time step
dt, ...); the flow model is "euler" (inviscid) or "rans-sa" (URANS with Spalart-Allmaras, the
paper's fidelity; its pseudo-time scheme and CFL ramp are the model's defaults of
`solver.stepper.CfdConfig`). A bad value is fmi2Error at fmi2ExitInitializationMode with a
message naming the value and what is allowed (and every later step is refused). At
initialization the stepper builds the grid and converges the steady flow at the deflection
`delta` holds then (the hinge's delta_start in the buzz loop). A communication step h must be
n dt, n >= 1 (else fmi2Error with the reason in the FMI log); each of its n physical steps
moves the aileron to the input delta held over the step (`CfdStepper.advance`), so the outputs
after the step are the loads at t + h for delta(t + h) = delta: the same timing as the ROM FMU.
The FMU state is the stepper's full state (flow field, BDF2 time levels, mesh history).
"""

from __future__ import annotations

import math
from typing import Any

from buzzsim_requirement import require_buzzsim
from pythonfmu.default_experiment import DefaultExperiment

with require_buzzsim():
    from fmu_sources.slave_base import BuzzSlave, steps_in
    from solver.stepper import CfdConfig, CfdStepper

WITH_FRICTION = ": pressure only for euler, pressure + skin friction for rans-sa"


class BuzzsimCfd(BuzzSlave):
    """2D unsteady Euler or URANS-SA CFD of the airfoil with its gapless aileron:
    delta -> C_MH, CL, CD, CM."""

    description = (
        "buzzsim CFD (2D unsteady FV, Euler or URANS-SA, BDF2 dual time, moving mesh): "
        "delta -> loads"
    )

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.add_string_parameter("model", "euler", "flow model: euler or rans-sa (URANS-SA)")
        self.add_string_parameter("airfoil", "naca651213", "airfoil name")
        self.add_string_parameter("grid", "coarse", "grid level: coarse, medium, fine")
        self.add_string_parameter("limiter", "van_albada", "MUSCL limiter")
        self.add_parameter("mach", 0.82, "1", "free-stream Mach number")
        self.add_parameter("alpha", math.radians(-1.0), "rad", "angle of attack")
        self.add_parameter("dt", 5e-4, "s", "physical time step (the FMU's sample time)")
        self.add_parameter("u_inf", 270.0, "m/s", "free-stream speed")
        self.add_parameter("reynolds", 20.7e6, "1", "Reynolds number on c_ref")
        self.add_integer_parameter("subiter_max", 30, "dual-time sub-iterations per step")
        self.add_input("delta", 0.0, "rad", "aileron deflection reached at the end of the step")
        self.add_output(
            "C_MH", "1", "hinge moment coefficient about x/c = 0.75 (aileron surface pressure)"
        )
        self.add_output("CL", "1", f"lift coefficient{WITH_FRICTION}")
        self.add_output("CD", "1", f"drag coefficient{WITH_FRICTION}")
        self.add_output("CM", "1", f"pitching moment coefficient about c/4{WITH_FRICTION}")
        self.default_experiment = DefaultExperiment(
            start_time=0.0, stop_time=0.5, step_size=self.dt
        )
        self._stepper: CfdStepper | None = None

    def config(self) -> CfdConfig:
        """The CfdConfig of the parameters, starting at the current input delta."""
        return CfdConfig(
            model=self.model,
            airfoil=self.airfoil,
            grid=self.grid,
            limiter=self.limiter,
            mach=self.mach,
            alpha_deg=math.degrees(self.alpha),
            dt=self.dt,
            u_inf=self.u_inf,
            reynolds=self.reynolds,
            subiter_max=int(self.subiter_max),
            delta_start=self.delta,
        )

    def _set_loads(self) -> None:
        loads = self._stepper.loads
        self.C_MH, self.CL, self.CD, self.CM = loads.CMH, loads.CL, loads.CD, loads.CM

    def initialize(self) -> None:
        self._stepper = CfdStepper(self.config())
        self._set_loads()

    def advance(self, current_time: float, step_size: float) -> None:
        for _ in range(steps_in(step_size, self.dt)):
            self._stepper.advance(self.delta)
        self._set_loads()

    def get_internal_state(self) -> Any:
        return None if self._stepper is None else self._stepper.get_state()

    def set_internal_state(self, state: Any) -> None:
        if self._stepper is None:
            self._stepper = CfdStepper(self.config(), steady=False)
        self._stepper.set_state(state)
