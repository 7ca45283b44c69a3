"""The unit interface: what the master needs from one co-simulation unit.

A unit is an FMU instance, FMI 2.0 or 3.0 (:class:`~cosim.master.units.fmi.fmi2.FmuUnit`,
:class:`~cosim.master.units.fmi.fmi3.Fmu3Unit`, on the shared
:class:`~cosim.master.units.fmi.instance.FmiUnit`; opened by
:func:`~cosim.master.units.fmi.open_fmu`), an FMU in a child process
(:class:`~cosim.master.units.isolated.IsolatedUnit`) or a project
:class:`~cosim.component.Component` evaluated in-process
(:class:`~cosim.master.units.inprocess.InProcessUnit`). The master talks to each through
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
from typing import TYPE_CHECKING, Callable, Mapping, Sequence

import numpy as np

from cosim.component import range_text
from cosim.errors import CosimError

if TYPE_CHECKING:
    from cosim.component import Component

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
    "interval_problem",
    "typed_value",
    "start_problem",
    "INT32_RANGE",
    "TextPort",
    "NativeFmi",
    "FmiElement",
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
    """The fmi2Get/fmi2Set family exchanging a variable of FMI type ``type_`` through the
    float64 slot array: ``Real``, ``Integer`` (also Enumeration), ``Boolean``; None for
    String (exchanged as text, see :class:`TextPort`)."""
    return {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer",
            "Boolean": "Boolean"}.get(type_)


#: the range of fmi2Integer (a C int, 32 bits on every FMI 2.0 platform)
INT32_RANGE = (-2**31, 2**31 - 1)


def _variable(x) -> "UnitVariable":
    return x if isinstance(x, UnitVariable) else UnitVariable("", 0, "", x)


def _items_text(var: "UnitVariable") -> str:
    return ", ".join(f"{n} ({v})" for n, v in var.items)


def _enumeration(var: "UnitVariable") -> str:
    return f"Enumeration {var.declared_type}" if var.declared_type else "Enumeration"


def connection_problem(source, target) -> str | None:
    """Why an output ``source`` can not feed an input ``target`` (each a
    :class:`UnitVariable`, or an FMI type name), or None.

    Numbers travel as float64 between units, Strings as text. Allowed: the same family,
    Integer or Boolean outputs into Real inputs (exact: the integer, or 0.0/1.0), and
    String into String. An Enumeration input with declared items takes only an
    Enumeration output whose items it also declares (an Integer may take any value).
    Refused: Real into Integer or Boolean (it would need a rounding rule the scenario
    does not state), Integer and Boolean into each other, Strings into numbers and back."""
    src, dst = _variable(source), _variable(target)
    if "String" in (src.type, dst.type):
        if src.type == dst.type:
            return None
        return f"{_a(src.type)} output cannot feed {_a(dst.type)} input (a String feeds only a String)"
    a, b = value_family(src.type), value_family(dst.type)
    if dst.type == "Enumeration" and dst.items:
        missing = sorted(set(src.items) - set(dst.items))
        if src.type != "Enumeration" or not src.items:
            return (f"{_a(src.type)} output cannot feed {_a(_enumeration(dst))} input: its values "
                    f"need not be items ({_items_text(dst)}); connect an Enumeration output with these items")
        if missing:
            return (f"{_a(_enumeration(src))} output cannot feed {_a(_enumeration(dst))} input: "
                    f"items {', '.join(f'{n} ({v})' for n, v in missing)} are not among {_items_text(dst)}")
        return None
    if a == b or b == "Real":
        return None
    return (f"{_a(src.type)} output cannot feed {_a(dst.type)} input "
            f"(only the same type, or Integer/Boolean into Real)")


def typed_value(var, value):
    """``value`` (a number, a bool, or a text from a scenario file or ``--set``) as the
    value set on ``var`` (a :class:`UnitVariable` or an FMI type name): a float for
    numbers (Integer as the integral number, Boolean as 0.0/1.0, an Enumeration item
    given by name as its value), a str for String. Raises ValueError whose text reads
    after the variable's name (``k: is Integer; it takes an integer, got 2.5``).

    Checked against the model description: Integer in the 32-bit range, Enumeration
    among the declared items, and the declared ``min``/``max``."""
    var = _variable(var)
    kind = _enumeration(var) if var.type == "Enumeration" else var.type
    if var.type == "String":
        if isinstance(value, str):
            return value
        raise ValueError(f"is String; it takes a text, got {value!r}")
    if isinstance(value, str):
        if var.type == "Enumeration" and var.items:
            by_name = dict(var.items)
            if value in by_name:
                return float(by_name[value])
            raise ValueError(f"is {kind}; it takes one of {_items_text(var)}, got {value!r}")
        if var.type == "Boolean":
            raise ValueError(f"is Boolean; write true or false without quotes, got the text {value!r}")
        raise ValueError(f"is {kind}; it takes a number, got the text {value!r}")
    x = float(value)
    family = value_family(var.type)
    if family is None:
        raise ValueError(f"is {var.type}; it cannot be set to a number")
    if family == "Integer":
        if not (math.isfinite(x) and x == int(x)):
            raise ValueError(f"is {kind}; it takes an integer, got {x!r}")
        if not INT32_RANGE[0] <= x <= INT32_RANGE[1]:
            raise ValueError(f"is {kind}; it takes a 32-bit integer "
                             f"({INT32_RANGE[0]}..{INT32_RANGE[1]}), got {int(x)}")
        if var.type == "Enumeration" and var.items and int(x) not in dict(var.items).values():
            raise ValueError(f"is {kind}; it takes one of {_items_text(var)}, got {int(x)}")
    if family == "Boolean" and x not in (0.0, 1.0):
        raise ValueError(f"is Boolean; it takes true or false (or 0, 1), got {x!r}")
    if var.min is not None and x < var.min or var.max is not None and x > var.max:
        raise ValueError(f"must be {range_text(var.min, var.max)}, got {x!r}")
    return x


def value_problem(var, value) -> str | None:
    """Why ``value`` cannot be set on ``var`` (see :func:`typed_value`), or None."""
    try:
        typed_value(var, value)
    except ValueError as exc:
        return str(exc)
    return None


def interval_problem(var, lo: float, hi: float, name: str | None = None) -> str | None:
    """Why values anywhere in ``lo..hi`` (a sweep's draws, a tuner's bounds) may fall
    outside the declared range of ``var`` (named ``name``, default its own), or None.
    The text reads after the interval: ``reach below the declared minimum: controller.Kp
    must be > 0``; the rule's words are :func:`typed_value`'s."""
    var = _variable(var)
    below = var.min is not None and lo < var.min
    above = var.max is not None and hi > var.max
    if not (below or above):
        return None
    side = ("outside the declared range" if below and above else
            "below the declared minimum" if below else "above the declared maximum")
    return f"reach {side}: {name or var.name} must be {range_text(var.min, var.max)}"


def start_problem(var: "UnitVariable") -> str | None:
    """Why FMI (2.0 and 3.0 alike) does not let an importer set ``var`` before
    initialisation, or None.

    Settable: inputs, and variables that are not constant with ``initial`` exact or approx
    (parameters are exact unless declared otherwise). The text reads after the name."""
    if var.causality == "input":
        return None
    if var.variability == "constant":
        return "is a constant"
    initial = var.initial or ("exact" if var.causality == "parameter" else "calculated")
    if var.causality != "independent" and initial in ("exact", "approx"):
        return None
    return (f"is {_a(var.causality)} with initial=\"{initial}\"; only inputs and variables with "
            f"initial exact or approx can be given start values")


def _a(word: str) -> str:
    return ("an " if word[:1].upper() in "AEIOU" else "a ") + word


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
    0.0/1.0), a str (String) or None; ``unit`` an SI string. From the model description,
    where it says: ``variability``, ``initial``, the declared ``min`` and ``max``, and an
    Enumeration's ``declared_type`` with its ``items`` ((name, value) pairs)."""

    name: str
    value_reference: int
    causality: str
    type: str = "Real"
    start: float | str | None = None
    unit: str = ""
    description: str = ""
    variability: str = ""
    initial: str = ""
    min: float | None = None
    max: float | None = None
    declared_type: str = ""
    items: tuple[tuple[str, int], ...] = ()


@dataclass(frozen=True)
class FmiElement:
    """Where one unit variable lives in its FMU: the FMI type name (``Real``,
    ``Float64``...), the value reference, the element's offset in its array and the
    array's size (scalars: 0 and 1)."""

    fmi_type: str
    value_reference: int
    offset: int = 0
    size: int = 1


@dataclass(frozen=True)
class NativeFmi:
    """A unit's FMU instance as C sees it, for engines that call FMI functions themselves
    (the c engine): the FMI ``version`` ("2.0", "3.0"), the ``instance`` pointer
    (fmi2Component / fmi3Instance) and ``address(name)``, the address of an FMI function
    by name; ``element(variable)`` where a variable lives (:class:`FmiElement`);
    ``refused(call, names, code)`` files why a call on ``names`` failed as the unit's
    last message, as its own ports do."""

    version: str
    instance: int
    address: Callable[[str], int]
    element: Callable[[str], FmiElement]
    refused: Callable[[str, Sequence[str], int], None]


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


class TextPort(ABC):
    """The String exchange of one unit in the stepping loop (the slot array holds numbers
    only): ``inputs`` and ``outputs`` are lists of str in the order given to
    :meth:`Unit.bind_text`; ``push`` and ``pull`` return the fmi2Status code as
    :class:`Port` does."""

    inputs: list
    outputs: list

    @abstractmethod
    def push(self) -> int: ...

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

    def bind_text(self, inputs: Sequence[str], outputs: Sequence[str]) -> TextPort:
        """The :class:`TextPort` exchanging String ``inputs`` and ``outputs``."""
        raise UnitError(f"{self.name}: a {self.backend} unit exchanges no String variables")

    def read_text(self, names: Sequence[str]) -> list[str]:
        """Current values of the String variables ``names``, outside the loop."""
        raise UnitError(f"{self.name}: a {self.backend} unit has no String variables")

    def record_problem(self, name: str) -> str | None:
        """Why the variable ``name`` cannot be recorded at every communication point, or
        None (read after :meth:`initialize` like an output). Outputs here; an FMU says more."""
        v = self.variables.get(name)
        if v is None or v.causality != "output":
            outputs = ", ".join(self.names("output")) or "none"
            why = f"; {_a(self.backend)} unit records outputs only" if v is not None else ""
            return f"{self.name!r} has no output {name!r} (outputs: {outputs}){why}"
        return None

    # -- capabilities: what an engine may ask of a unit beyond the contract --------------
    def native_fmi(self) -> NativeFmi | None:
        """This unit's FMU instance for engines that call its FMI functions from C, once
        instantiated; None when it is not an FMU loaded in this process."""
        return None

    def casadi_component(self) -> "Component | None":
        """The CasADi component this unit evaluates, for engines that compose components
        symbolically (the fused engine); None for any other unit."""
        return None

    def state_problem(self) -> str | None:
        """Why this unit's state cannot be saved and restored (checkpoints of a run), or
        None. The text names the unit."""
        return f"{self.name}: a {self.backend} unit cannot save its state"

    def save_state(self) -> bytes:
        """The unit's whole state at the current communication point, as bytes that
        :meth:`restore_state` takes back in another process (after the same start)."""
        raise UnitError(self.state_problem() or f"{self.name}: cannot save its state")

    def restore_state(self, state: bytes) -> None:
        """Put the unit back in a state from :meth:`save_state` (instantiated and
        initialised with the same start values; ports bound)."""
        raise UnitError(self.state_problem() or f"{self.name}: cannot restore its state")

    def ended(self) -> float | None:
        """After a step returned fmi2Discard: the time the unit reached if it asked to end
        the simulation there (FMI 2.0: fmi2Terminated), else None."""
        return None

    @abstractmethod
    def last_message(self) -> str:
        """The unit's last log or status message (empty when none)."""

    def status_text(self, code: int) -> str:
        """The name of status ``code`` in the unit's FMI version (FMI 3.0 units: fmi3...)."""
        return status_name(code)

    @abstractmethod
    def close(self) -> None:
        """Terminate and free the unit; safe to call twice and after a failure."""
