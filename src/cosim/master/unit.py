"""The unit interface: what the master needs from one co-simulation unit.

A unit is an FMI 2.0 co-simulation slave (:class:`~cosim.master.fmu.FmuUnit`) or a
project :class:`~cosim.component.Component` evaluated in-process
(:class:`~cosim.master.inprocess.InProcessUnit`). The master talks to both through
:class:`Unit` and, in the stepping loop, through the :class:`Port` a unit returns from
:meth:`Unit.bind`: fixed arrays of value references with numpy buffers, prepared once,
so one exchange costs a few C calls and no per-step Python bookkeeping.

Life cycle (as in FMI 2.0): ``instantiate`` -> ``set_start`` -> ``initialize`` ->
``bind`` -> (``Port.push`` / ``Port.step`` / ``Port.pull``)* -> ``close``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from cosim.errors import CosimError

__all__ = [
    "UnitVariable",
    "Unit",
    "Port",
    "UnitError",
    "StepError",
    "FMI_STATUS",
    "status_name",
    "value_family",
    "connection_problem",
    "value_problem",
]

# fmi2Status codes; a doStep returning more than fmi2Warning did not complete the step.
FMI_STATUS: tuple[str, ...] = (
    "fmi2OK",
    "fmi2Warning",
    "fmi2Discard",
    "fmi2Error",
    "fmi2Fatal",
    "fmi2Pending",
)


def status_name(code: int) -> str:
    """The fmi2Status name of ``code`` (``"status 7"`` for a code outside FMI 2.0)."""
    return FMI_STATUS[code] if 0 <= code < len(FMI_STATUS) else f"status {code}"


def value_family(type_: str) -> str | None:
    """The fmi2Get/fmi2Set family exchanging a variable of FMI type ``type_``: ``Real``,
    ``Integer`` (also Enumeration), ``Boolean``; None for String (not exchanged)."""
    return {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer",
            "Boolean": "Boolean"}.get(type_)


def connection_problem(source_type: str, target_type: str) -> str | None:
    """Why an output of ``source_type`` cannot feed an input of ``target_type``, or None.

    Values travel as float64 between units. Allowed: the same family, and Integer or
    Boolean outputs into Real inputs (exact: the integer, or 0.0/1.0). Refused: Real into
    Integer or Boolean (it would need a rounding rule the scenario does not state),
    Integer and Boolean into each other, and String anywhere."""
    a, b = value_family(source_type), value_family(target_type)
    if a is None or b is None:
        return "String variables cannot be connected"
    if a == b or b == "Real":
        return None
    return (f"{_a(source_type)} output cannot feed {_a(target_type)} input "
            f"(only the same type, or Integer/Boolean into Real)")


def value_problem(type_: str, value: float) -> str | None:
    """Why ``value`` cannot be set on a variable of FMI type ``type_``, or None.

    Real takes any float; Integer (also Enumeration) a float with an integral value;
    Boolean 0.0 or 1.0 (false, true); String nothing. The text reads after the variable's
    name (``k: is Integer; it takes an integer, got 2.5``)."""
    family = value_family(type_)
    if family is None:
        return f"is {type_}; it cannot be set to a number"
    if family == "Integer" and not (math.isfinite(value) and value == int(value)):
        return f"is {type_}; it takes an integer, got {value!r}"
    if family == "Boolean" and value not in (0.0, 1.0):
        return f"is {type_}; it takes true or false (or 0, 1), got {value!r}"
    return None


def _a(word: str) -> str:
    return ("an " if word[:1] in "AEIOU" else "a ") + word


class UnitError(CosimError, RuntimeError):
    """A unit could not be loaded, instantiated or initialised (names the unit)."""


class StepError(CosimError, RuntimeError):
    """A communication step failed: names the unit, the time and the FMI status.

    ``phase`` is what failed within the step: ``"step"`` (the unit's own step), or
    ``"inputs"`` / ``"outputs"`` (a value refused on the way in or out)."""

    def __init__(self, unit: str, time: float, status: str, detail: str = "",
                 phase: str = "step") -> None:
        self.unit = unit
        self.time = time
        self.status = status
        self.detail = detail
        self.phase = phase
        tail = f": {detail}" if detail else ""
        what = {"step": "step from", "inputs": "setting inputs for the step from",
                "outputs": "reading outputs after the step from"}[phase]
        super().__init__(f"{unit}: {what} t = {time:.6g} s failed with {status}{tail}")

    def __reduce__(self):  # picklable (batches and sweeps ship failures between processes)
        return (StepError, (self.unit, self.time, self.status, self.detail, self.phase))


@dataclass(frozen=True)
class UnitVariable:
    """One scalar of a unit. ``causality`` uses FMI 2.0 words (input, output, parameter,
    local, ...); ``type`` is Real, Integer, Enumeration, Boolean or String (value
    references are unique per type only, as in FMI 2.0); ``start`` is a number (Boolean
    0.0/1.0) or None; ``unit`` an SI string."""

    name: str
    value_reference: int
    causality: str
    type: str = "Real"
    start: float | None = None
    unit: str = ""
    description: str = ""


class Port(ABC):
    """The exchange of one unit in the stepping loop, bound to fixed variable lists.

    ``inputs`` and ``outputs`` are float64 buffers in the order given to
    :meth:`Unit.bind`, whatever the variables' types (Integer as the number, Boolean as
    0.0/1.0). ``push`` hands ``inputs`` to the unit, ``step(t, h)`` advances
    from the communication point ``t`` by ``h``, ``pull`` fills ``outputs`` with the
    values at the unit's current time. Each returns the fmi2Status code (0 OK); on a
    code above fmi2Warning, :meth:`Unit.last_message` says what failed (the call, the
    variable, the FMU's own words), so the loop can stop with what it recorded.
    """

    inputs: np.ndarray
    outputs: np.ndarray

    @abstractmethod
    def push(self) -> int: ...

    @abstractmethod
    def step(self, t: float, h: float) -> int: ...

    @abstractmethod
    def pull(self) -> int: ...


class Unit(ABC):
    """One co-simulation unit. See the module docstring for the call order."""

    name: str
    #: kind of unit for reports: "fmu" or "inprocess"
    backend: str

    @property
    @abstractmethod
    def variables(self) -> Mapping[str, UnitVariable]:
        """Every variable by name."""

    @property
    @abstractmethod
    def output_dependencies(self) -> Mapping[str, tuple[str, ...]]:
        """For each output, the inputs it depends on directly (feedthrough)."""

    def names(self, causality: str) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables.values() if v.causality == causality)

    @abstractmethod
    def instantiate(self, start_time: float, stop_time: float) -> None: ...

    @abstractmethod
    def set_start(self, values: Mapping[str, float]) -> None:
        """Set parameters or input values by name before :meth:`initialize`."""

    @abstractmethod
    def initialize(self) -> None:
        """Enter and leave initialisation mode; the unit is then at the start time."""

    @abstractmethod
    def read(self, names: Sequence[str]) -> np.ndarray:
        """Current values of ``names`` (outputs or parameters), outside the loop."""

    @abstractmethod
    def bind(self, inputs: Sequence[str], outputs: Sequence[str], step_size: float) -> Port:
        """The :class:`Port` exchanging ``inputs`` and ``outputs`` at steps of ``step_size``."""

    @abstractmethod
    def last_message(self) -> str:
        """The unit's last log or status message (empty when none)."""

    def status_text(self, code: int) -> str:
        """The name of status ``code`` in the unit's FMI version (FMI 3.0 units: fmi3...)."""
        return status_name(code)

    @abstractmethod
    def close(self) -> None:
        """Terminate and free the unit; safe to call twice and after a failure."""
