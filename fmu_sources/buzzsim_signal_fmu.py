"""Forced-motion signal FMU: delta(t) from a harmonic, step, APRBS or table law.

The law is the string parameter `kind` (chosen at build time, `buzzsim fmu build signal`);
the table of `kind = "table"` is `resources/table.csv` (time s, delta rad). The laws are in
`cosim.coupling.signals`; the law is fixed by the parameters, so the FMU state is the variables
alone. Outputs at the end of each step: delta(t_{n+1}) and delta_dot(t_{n+1}).
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

from buzzsim_requirement import require_buzzsim
from pythonfmu.default_experiment import DefaultExperiment

with require_buzzsim():
    from cosim.coupling import signals
    from fmu_sources.slave_base import BuzzSlave
    from solver.errors import ConfigError

TABLE_FILE = "table.csv"


class BuzzsimSignal(BuzzSlave):
    """Prescribed aileron deflection for forced-motion runs."""

    description = "buzzsim forced-motion signal delta(t): harmonic, step, aprbs or table"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.5, step_size=5e-4)

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.add_string_parameter("kind", "harmonic", "law: " + ", ".join(signals.SIGNAL_KINDS))
        self.add_parameter("offset", 0.0, "rad", "mean deflection (harmonic, step)")
        self.add_parameter("amplitude", 0.0175, "rad", "amplitude (harmonic), jump (step)")
        self.add_parameter("frequency", 20.0, "Hz", "frequency f (harmonic), k = 2 pi f c/U")
        self.add_parameter("phase", 0.0, "rad", "phase (harmonic)")
        self.add_parameter("t_step", 0.0, "s", "time of the jump (step)")
        self.add_parameter("delta_min", -0.2094, "rad", "lowest level (aprbs)")
        self.add_parameter("delta_max", 0.1571, "rad", "highest level (aprbs)")
        self.add_parameter("hold_min", 0.005, "s", "shortest hold time (aprbs)")
        self.add_parameter("hold_max", 0.05, "s", "longest hold time (aprbs)")
        self.add_integer_parameter("seed", 0, "random seed (aprbs)")
        self.add_parameter("duration", 1.0, "s", "length of the drawn sequence (aprbs)")
        self.add_output("delta", "rad", "aileron deflection, > 0 trailing edge up")
        self.add_output("delta_dot", "rad/s", "aileron deflection rate")
        self.start_time = 0.0
        self._law = None

    def initialize(self) -> None:
        if self.kind == "harmonic":
            self._law = partial(
                signals.harmonic,
                amplitude=self.amplitude,
                frequency=self.frequency,
                offset=self.offset,
                phase=self.phase,
            )
        elif self.kind == "step":
            self._law = partial(
                signals.step, amplitude=self.amplitude, t_step=self.t_step, offset=self.offset
            )
        elif self.kind == "aprbs":
            self._law = signals.Aprbs.generate(
                self.duration,
                self.delta_min,
                self.delta_max,
                self.hold_min,
                self.hold_max,
                int(self.seed),
            )
        elif self.kind == "table":
            times, values = signals.read_table(str(Path(self.resources) / TABLE_FILE))
            self._law = partial(signals.table, times=times, values=values)
        else:
            raise ConfigError(
                f"kind={self.kind!r} is not a signal: choose one of {signals.SIGNAL_KINDS}"
            )
        self.delta, self.delta_dot = self._law(self.start_time)

    def advance(self, current_time: float, step_size: float) -> None:
        self.delta, self.delta_dot = self._law(current_time + step_size)
