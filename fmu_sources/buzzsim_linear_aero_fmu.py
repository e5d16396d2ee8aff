"""Linear aerodynamics test FMU: C_MH = -a delta - b delta_dot.

A quasi-steady hinge-moment law with stiffness a (1/rad) and damping b (s/rad). Coupled to the
hinge FMU it gives the damped oscillator

    I_H delta'' + b q c^2 delta' + (k + a q c^2) delta = 0,

whose closed form checks the master and its coupling error. Like the ROM and CFD FMUs, the
inputs set before a step are the motion reached at the end of the step; the output after the
step is the coefficient there.
"""

from __future__ import annotations

from buzzsim_requirement import require_buzzsim
from pythonfmu.default_experiment import DefaultExperiment

with require_buzzsim():
    from fmu_sources.slave_base import BuzzSlave


class BuzzsimLinearAero(BuzzSlave):
    """C_MH = -a delta - b delta_dot (a test aerodynamics with a closed-form coupled answer)."""

    description = "buzzsim linear test aerodynamics C_MH = -a delta - b delta_dot"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.5, step_size=5e-4)

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.add_parameter("a", 0.05, "1/rad", "hinge-moment stiffness -dC_MH/ddelta")
        self.add_parameter("b", 1e-4, "s/rad", "hinge-moment damping -dC_MH/ddelta_dot")
        self.add_input("delta", 0.0, "rad", "aileron deflection at the end of the step")
        self.add_input("delta_dot", 0.0, "rad/s", "deflection rate at the end of the step")
        self.add_output("C_MH", "1", "hinge moment coefficient")

    def initialize(self) -> None:
        self.C_MH = -self.a * self.delta - self.b * self.delta_dot

    def advance(self, current_time: float, step_size: float) -> None:
        self.C_MH = -self.a * self.delta - self.b * self.delta_dot
