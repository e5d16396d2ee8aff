"""What every buzzsim FMU slave shares: SI-unit variables, error handling, full FMU state.

The FMU scripts (`buzzsim_*_fmu.py`) import this module from the installed buzzsim package at
run time; it is not an FMU itself (`BuzzSlave` is abstract).

Rules kept here once for all slaves (pythonfmu 0.7 facts, issue 5):

* An exception must never leave an FMU callback (pythonfmu's C++ layer then frees the Python
  instance twice). `do_step` catches everything, sends the message to the FMI logger with
  status error and returns False, which the importer sees as ``fmi2Discard``. A failure in
  `exit_initialization_mode` is logged at once and reported by the first `do_step`.
* The FMU state is the full internal state: the registered variables that hold a value plus
  what `get_internal_state` returns (delay buffers, a flow field: override it and
  `set_internal_state`), deep-copied both ways, serialized with pickle (so deserialize only
  states you made: a checkpoint file is trusted code).
* Parameter start values come from ``parameters.json`` in the FMU resources, written by
  `cosim.export.fmu_build` when the FMU is built, so the modelDescription start values are the
  values the slave really starts with.
"""

from __future__ import annotations

import copy
import json
import math
import pickle
import traceback
from abc import abstractmethod
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import Element

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real, String
from pythonfmu.enums import Fmi2Initial, Fmi2Status

PARAMETERS_FILE = "parameters.json"


class SiReal(Real):
    """A pythonfmu `Real` that declares its SI unit (pythonfmu 0.7 writes none).

    The unit names are defined in the modelDescription's UnitDefinitions by
    `cosim.export.fmu_build.patch_model_description`.
    """

    def __init__(self, name: str, unit: str, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.unit = unit

    def to_xml(self) -> Element:
        node = super().to_xml()
        node.find("Real").set("unit", self.unit)
        return node


class BuzzSlave(Fmi2Slave):
    """Base of the buzzsim slaves: implement `initialize` and `advance`, declare variables
    with `add_input`, `add_output`, `add_parameter`."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.author = "buzzsim developers"
        self.license = "MIT"
        self._error: str | None = None
        self._parameter_defaults = self._read_parameter_defaults()
        self._real_getters: dict[int, Any] | None = None
        self._real_setters: dict[int, Any] = {}

    # -- declaring variables -------------------------------------------------------------
    def _read_parameter_defaults(self) -> dict[str, Any]:
        if self.resources is None:
            return {}
        path = Path(self.resources) / PARAMETERS_FILE
        if not path.is_file():
            return {}
        return json.loads(path.read_text())

    def add_parameter(self, name: str, default: float, unit: str, description: str) -> None:
        """A tunable-at-initialization real parameter; its start value is the build value."""
        setattr(self, name, float(self._parameter_defaults.get(name, default)))
        self.register_variable(
            SiReal(
                name,
                unit,
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                initial=Fmi2Initial.exact,
                description=description,
            )
        )

    def add_string_parameter(self, name: str, default: str, description: str) -> None:
        """A string parameter (a name: airfoil, grid level, signal law); start = build value."""
        setattr(self, name, str(self._parameter_defaults.get(name, default)))
        self.register_variable(
            String(
                name,
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                initial=Fmi2Initial.exact,
                description=description,
            )
        )

    def add_input(self, name: str, start: float, unit: str, description: str) -> None:
        """A continuous real input (the value held over the coming communication step)."""
        setattr(self, name, float(start))
        self.register_variable(
            SiReal(
                name,
                unit,
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
                description=description,
            )
        )

    def add_output(self, name: str, unit: str, description: str) -> None:
        """A continuous real output, calculated at initialization and by every step."""
        setattr(self, name, 0.0)
        self.register_variable(
            SiReal(
                name,
                unit,
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous,
                initial=Fmi2Initial.calculated,
                description=description,
            )
        )

    # -- fast scalar access (the importer's per-step calls) -------------------------------
    def _build_real_accessors(self) -> dict[int, Any]:
        reals = {vr: v for vr, v in self.vars.items() if isinstance(v, Real)}
        self._real_setters = {vr: v.setter for vr, v in reals.items() if v.setter is not None}
        self._real_getters = {vr: v.getter for vr, v in reals.items()}
        return self._real_getters

    def get_real(self, vrs: list[int]) -> list[float]:
        """pythonfmu's get_real without its per-call type checks (they run for an unknown
        or non-Real reference only, and raise its TypeError)."""
        getters = self._real_getters or self._build_real_accessors()
        try:
            return [float(getters[vr]()) for vr in vrs]
        except KeyError:
            return super().get_real(vrs)

    def set_real(self, vrs: list[int], values: list[float]) -> None:
        """pythonfmu's set_real without its per-call type checks (as `get_real`)."""
        if self._real_getters is None:
            self._build_real_accessors()
        setters = self._real_setters
        try:
            for vr, value in zip(vrs, values, strict=False):
                setters[vr](value)
        except KeyError:
            super().set_real(vrs, values)

    # -- the work, done by subclasses ----------------------------------------------------
    @abstractmethod
    def initialize(self) -> None:
        """Check parameters, build internal state, compute the outputs at the start time."""

    @abstractmethod
    def advance(self, current_time: float, step_size: float) -> None:
        """Advance from `current_time` by `step_size`; the outputs then hold at the end."""

    # -- FMI callbacks: never raise ------------------------------------------------------
    def setup_experiment(self, start_time: float, stop_time: float | None, tolerance) -> None:
        self.start_time = float(start_time)

    def exit_initialization_mode(self) -> None:
        try:
            self.initialize()
        except Exception as exc:
            self._fail("initialization", exc)

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self._error is not None:
            self.log(f"{self.instance_name}: cannot step, {self._error}", Fmi2Status.error)
            return False
        try:
            self.advance(current_time, step_size)
        except Exception as exc:
            self._fail(f"step at t={current_time!r} s, h={step_size!r} s", exc)
            return False
        return True

    def _fail(self, where: str, exc: Exception) -> None:
        self._error = f"{type(exc).__name__} in {where}: {exc}"
        self.log(
            f"{self.instance_name}: {self._error}\n{traceback.format_exc(limit=4)}",
            Fmi2Status.error,
        )

    # -- full FMU state ------------------------------------------------------------------
    def get_internal_state(self) -> Any:
        """A deep copy of the state beyond the registered variables (None: there is none)."""
        return None

    def set_internal_state(self, state: Any) -> None:
        """Restore what `get_internal_state` returned (without consuming it)."""

    def _get_fmu_state(self) -> dict[str, Any]:
        names = [v.name for v in self.vars.values() if v.setter is not None]
        return {
            "variables": {name: copy.deepcopy(getattr(self, name)) for name in names},
            "internal": self.get_internal_state(),
            "error": self._error,
        }

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        for name, value in state["variables"].items():
            setattr(self, name, copy.deepcopy(value))
        self._error = state["error"]
        if state["internal"] is not None:
            self.set_internal_state(state["internal"])

    @staticmethod
    def _fmu_state_to_bytes(state: dict[str, Any]) -> bytes:
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)

    @staticmethod
    def _fmu_state_from_bytes(state: bytes) -> dict[str, Any]:
        return pickle.loads(state)


def steps_in(step_size: float, sample_time: float, rel_tol: float = 1e-9) -> int:
    """Number of samples of `sample_time` in a communication step; ValueError if not whole."""
    n = round(step_size / sample_time)
    if n < 1 or not math.isclose(n * sample_time, step_size, rel_tol=rel_tol, abs_tol=0.0):
        raise ValueError(
            f"communication step {step_size!r} s is not a whole multiple of the sample time "
            f"{sample_time!r} s: use n * {sample_time!r} s with n >= 1"
        )
    return n
