"""Ways of stepping a schedule (engines): one interface, one registry.

Every engine consumes the same contract: the units (loaded and checked), the
:class:`~cosim.master.schedule.Schedule` (typed slots, value references, order,
algorithm), the :class:`~cosim.master.experiment.Experiment`, the start values and the
initial links, and returns a :class:`~cosim.master.recording.Recording` that keeps every
point recorded before a failure. Engines differ only in where the loop runs:

* ``python``: the loop in Python over any units (:mod:`cosim.master.engines.python`);
* ``fused``: every unit a CasADi component, composed into one step map of the whole
  system, rolled out and compiled (:mod:`cosim.master.engines.fused`);
* ``c``: a generic C loop over FMI 2.0 and 3.0 Co-Simulation FMUs, through each unit's
  :meth:`~cosim.master.unit.Unit.native_fmi` (:mod:`cosim.master.engines.c_loop`).

``auto`` picks the first of :data:`AUTO_ORDER` that applies. A new way of stepping is
one :class:`Engine` subclass plus one line in :data:`_REGISTRY`; the scenario schema, the
loader, the runner and the CLI take their choices from here.
"""

from __future__ import annotations

import importlib
from abc import ABC, abstractmethod
from typing import Callable, ClassVar, Mapping, Sequence

from cosim.errors import CosimError
from cosim.master.schedule import Link, Schedule
from cosim.master.experiment import Experiment
from cosim.master.recording import Recording, Sink
from cosim.master.unit import Unit

__all__ = ["Engine", "EngineError", "ENGINE_NAMES", "AUTO_ORDER", "get_engine",
           "choose_engine", "UnitKind"]

# name -> "module:class"; imported on first use.
_REGISTRY: Mapping[str, str] = {
    "fused": "cosim.master.engines.fused:FusedEngine",
    "c": "cosim.master.engines.c_loop:CEngine",
    "python": "cosim.master.engines.python:PythonEngine",
}
AUTO_ORDER: tuple[str, ...] = ("fused", "c", "python")
ENGINE_NAMES: tuple[str, ...] = ("auto", *_REGISTRY)

#: what the engine choice needs to know of a unit before loading it: its name, whether it
#: is a CasADi component (else an FMU given by path), the backend asked for it, and
#: whether it runs isolated in a child process
UnitKind = tuple[str, bool, str, bool]


class EngineError(CosimError, ValueError):
    """An engine that cannot run the scenario as given (names the unit and why)."""


class Engine(ABC):
    """One way of stepping a schedule (see the module docstring)."""

    name: ClassVar[str]
    #: the backend every unit is loaded with for this engine: "inprocess", "fmu", or
    #: None (each unit's own backend choice)
    unit_backend: ClassVar[str | None] = None
    #: whether the engine exchanges and records String variables (text slots)
    moves_text: ClassVar[bool] = True

    @classmethod
    @abstractmethod
    def problem(cls, units: Sequence[UnitKind]) -> str | None:
        """Why this engine cannot run ``units`` (one line naming the unit), or None."""

    @classmethod
    def schedule_problem(cls, schedule: Schedule) -> str | None:
        """Why this engine cannot step ``schedule`` once the units are loaded (what only
        their model descriptions tell: String exchanges on an engine that moves numbers
        only), or None."""
        if schedule.text_slot_names and not cls.moves_text:
            return (f"it exchanges or records String variables ({', '.join(schedule.text_slot_names)}); "
                    f"the {cls.name} engine moves numbers only (engine python does both)")
        return None

    @abstractmethod
    def simulate(
        self,
        units: Sequence[Unit],
        schedule: Schedule,
        experiment: Experiment,
        start_values: Sequence[Mapping[str, float]] | None = None,
        initial_links: Sequence[Link] = (),
        progress: Callable[[int, int], None] | None = None,
        sinks: Sequence[Sink] | None = None,
        checkpointing=None,
        resume_from=None,
    ) -> Recording:
        """Run the experiment, handing the points to ``sinks`` in chunks (default: kept in
        memory); the units are closed on return (see
        :func:`cosim.master.engines.python.simulate` for the arguments). ``checkpointing``
        (:class:`~cosim.master.checkpoint.Checkpointing`) and ``resume_from``
        (:class:`~cosim.master.checkpoint.Checkpoint`): see :mod:`cosim.master.checkpoint`."""


def _engine_class(name: str) -> type[Engine]:
    try:
        target = _REGISTRY[name]
    except KeyError:
        raise EngineError(f"unknown engine {name!r}; use one of {', '.join(ENGINE_NAMES)}") from None
    module, _, cls = target.partition(":")
    return getattr(importlib.import_module(module), cls)


def get_engine(name: str) -> Engine:
    """The engine called ``name`` (not ``auto``: see :func:`choose_engine`)."""
    return _engine_class(name)()


def choose_engine(requested: str, units: Sequence[UnitKind]) -> Engine:
    """The engine ``requested`` for ``units``, or for ``auto`` the first of
    :data:`AUTO_ORDER` that applies. Raises :class:`EngineError` when the requested
    engine does not apply, with its reason."""
    if requested == "auto":
        for name in AUTO_ORDER:
            if _engine_class(name).problem(units) is None:
                return get_engine(name)
        raise EngineError("no engine applies")  # unreachable while python is in AUTO_ORDER
    why = _engine_class(requested).problem(units)
    if why:
        raise EngineError(f"engine {requested!r} cannot run this scenario: {why}")
    return get_engine(requested)
