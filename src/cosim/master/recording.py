"""What a run returns: the recorded signals at the communication points, and how it ended."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from cosim.master.experiment import Experiment
from cosim.master.schedule import Schedule
from cosim.master.unit import StepError, UnitError

__all__ = ["Recording", "Ended", "finish"]


class Ended(Exception):
    """Raised inside the loop when the unit called ``unit`` ended the simulation at ``time``
    s (FMI 2.0: fmi2Discard with fmi2Terminated); the run ends normally there."""

    def __init__(self, unit: str, time: float) -> None:
        super().__init__(unit, time)
        self.unit = unit
        self.time = time


@dataclass(frozen=True, eq=False)
class Recording:
    """Recorded outputs: ``time`` (n,) s and ``values`` (n, len(names)).

    ``failure`` is the :class:`StepError` that stopped the run early, else None;
    ``ended_by`` the unit that ended the run itself before the stop time (the last point
    is then at the time it reached, off the grid), else "". Recorded Strings:
    ``text_names`` and ``text`` (one tuple of str per point)."""

    names: tuple[str, ...]
    time: np.ndarray
    values: np.ndarray
    failure: StepError | None = None
    engine: str = "python"  # the engine that produced it (see cosim.master.engines.registry)
    ended_by: str = ""
    text_names: tuple[str, ...] = ()
    text: tuple[tuple[str, ...], ...] = ()

    @property
    def completed(self) -> bool:
        return self.failure is None

    def column(self, name: str) -> np.ndarray:
        return self.values[:, self.names.index(name)]

    def text_column(self, name: str) -> list[str]:
        j = self.text_names.index(name)
        return [row[j] for row in self.text]


def finish(schedule: Schedule, experiment: Experiment, data: np.ndarray, k_done: int,
           failure: StepError | None, engine: str = "python", ended: "Ended | None" = None,
           text_rows: Sequence[tuple[str, ...]] = ()) -> Recording:
    """The :class:`Recording` of the points ``0..k_done`` of ``data``; a failure before
    the first point (``k_done < 0``) is raised instead. ``ended``: the last point is at
    the time a unit ended the run."""
    if k_done < 0:
        raise failure if failure is not None else UnitError("initialisation failed")
    kept = k_done + 1
    time = experiment.times(kept - 1)
    ended_by = ""
    if ended is not None:
        time[-1] = ended.time
        ended_by = ended.unit
    values = data[:kept] if kept == len(data) else data[:kept].copy()
    return Recording(schedule.record_names, time, values, failure, engine, ended_by,
                     schedule.text_record_names, tuple(text_rows[:kept]))


