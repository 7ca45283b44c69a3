"""The experiment: a start time, a communication step and a whole number of steps.

Communication points are ``t_k = t0 + k h`` (multiplied, never accumulated); every
engine, recording and report takes them from :meth:`Experiment.time` or
:meth:`Experiment.times`, and every check of a step size or a stop time is
:meth:`Experiment.between`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosim.errors import CosimError

__all__ = ["Experiment", "ExperimentError"]


class ExperimentError(CosimError, ValueError):
    """Inconsistent start time, step size or stop time."""


@dataclass(frozen=True)
class Experiment:
    """Fixed-step experiment: ``n_steps`` steps of ``step_size`` s from ``start_time`` s."""

    start_time: float
    step_size: float
    n_steps: int

    def __post_init__(self) -> None:
        if not self.step_size > 0:
            raise ExperimentError(f"step_size must be positive, got {self.step_size!r}")
        if self.n_steps < 1:
            raise ExperimentError(f"the experiment needs at least one step, got {self.n_steps}")

    @classmethod
    def between(cls, start_time: float, stop_time: float, step_size: float) -> "Experiment":
        """The experiment from ``start_time`` to ``stop_time``, which must be a whole
        number of steps away (to 1e-9 of a step)."""
        if not step_size > 0:
            raise ExperimentError(f"step_size must be positive, got {step_size!r}")
        n = round((stop_time - start_time) / step_size)
        if n < 1 or abs(n * step_size - (stop_time - start_time)) > 1e-9 * step_size:
            raise ExperimentError(
                f"stop_time - start_time = {stop_time - start_time!r} s is not a positive "
                f"whole number of steps of {step_size!r} s"
            )
        return cls(float(start_time), float(step_size), int(n))

    @property
    def stop_time(self) -> float:
        return self.start_time + self.n_steps * self.step_size

    def time(self, k: int) -> float:
        """Communication point ``t_k = t0 + k h`` (s): multiplied, never accumulated."""
        return self.start_time + k * self.step_size

    def times(self, k_end: int | None = None) -> np.ndarray:
        """The communication points ``t_0 .. t_k_end`` (default: all ``n_steps + 1``), as
        :meth:`time` computes each."""
        n = self.n_steps if k_end is None else int(k_end)
        return self.start_time + np.arange(n + 1) * self.step_size
