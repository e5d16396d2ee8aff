"""Hinge-dynamics FMU: the rigid aileron of Zahn & Breitsamter 2020, eq. 4.

    I_H delta'' + k delta = M_H,   M_H = C_MH q_inf c_ref^2

Input C_MH is held over each communication step and the oscillator is integrated exactly for
that held moment (`cosim.coupling.hinge_dynamics.hinge_step`); outputs delta, delta_dot at the end
of the step and M_H = C_MH q_inf c_ref^2 of the current input (direct feedthrough).
"""

from __future__ import annotations

import math
from types import MappingProxyType

from buzzsim_requirement import require_buzzsim
from pythonfmu import Fmi2Causality, Fmi2Variability
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Initial

with require_buzzsim():
    from cosim.coupling.hinge_dynamics import check_hinge_parameters, hinge_step
    from fmu_sources.slave_base import BuzzSlave, SiReal


class BuzzsimHinge(BuzzSlave):
    """One-degree-of-freedom rigid aileron about its hinge (eq. 4), exact for a held moment."""

    description = "buzzsim rigid aileron hinge dynamics I_H delta'' + k delta = C_MH q c^2 (eq. 4)"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.5, step_size=5e-4)
    feedthrough = MappingProxyType({"M_H": ("C_MH",)})

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.add_parameter("I_H", 0.554, "kg.m2", "aileron moment of inertia per m of span")
        self.add_parameter("k", 0.0, "N.m/rad", "hinge spring stiffness per m of span")
        self.add_parameter("delta_start", 0.0, "rad", "initial deflection, > 0 trailing edge up")
        self.add_parameter("delta_dot_start", 0.0, "rad/s", "initial deflection rate")
        self.add_parameter("q_inf", 47.5e3, "Pa", "free-stream dynamic pressure")
        self.add_parameter("c_ref", 1.0, "m", "reference chord")
        self.add_input("C_MH", 0.0, "1", "hinge moment coefficient, held over the step")
        self.add_output("delta", "rad", "aileron deflection, > 0 trailing edge up")
        self.add_output("delta_dot", "rad/s", "aileron deflection rate")
        self.register_variable(
            SiReal(
                "M_H",
                "N.m/m",
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous,
                initial=Fmi2Initial.calculated,
                description="hinge moment C_MH q_inf c_ref^2 of the current input, per m span",
                getter=lambda: self.C_MH * self.q_inf * self.c_ref**2,
            )
        )

    def initialize(self) -> None:
        check_hinge_parameters(self.I_H, self.k)
        if not (math.isfinite(self.q_inf) and self.q_inf >= 0.0):
            raise ValueError(f"q_inf={self.q_inf!r} Pa is not allowed: need a finite q_inf >= 0")
        if not (math.isfinite(self.c_ref) and self.c_ref > 0.0):
            raise ValueError(f"c_ref={self.c_ref!r} m is not allowed: need a finite c_ref > 0")
        if not (math.isfinite(self.delta_start) and math.isfinite(self.delta_dot_start)):
            raise ValueError(
                f"delta_start={self.delta_start!r} rad, delta_dot_start="
                f"{self.delta_dot_start!r} rad/s are not allowed: need finite values"
            )
        self.delta = self.delta_start
        self.delta_dot = self.delta_dot_start

    def advance(self, current_time: float, step_size: float) -> None:
        moment = self.C_MH * self.q_inf * self.c_ref**2
        if not math.isfinite(moment):
            raise ValueError(
                f"input C_MH={self.C_MH!r} gives the moment {moment!r} N m/m: need a finite "
                "hinge moment"
            )
        if not step_size > 0.0:
            raise ValueError(f"communication step h={step_size!r} s: need h > 0")
        self.delta, self.delta_dot = hinge_step(
            self.delta, self.delta_dot, moment, self.I_H, self.k, step_size
        )
