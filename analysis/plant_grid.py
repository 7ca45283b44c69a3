"""The five-bar plant sampled on a grid of motor angles, shared by the plant studies.

A :class:`JointGrid` is an n x n grid of (q1, q2) over a box (default the full circle
[-pi, pi) on both axes); :func:`grid_validity` evaluates the plant's status at rest on
every grid point (0 valid; the codes of ``cosim.components.fivebar.validity``), vectorised
with CasADi ``map``; :func:`rest_point` is the gravity-holding equilibrium at a pose. The
studies' command line and table and figure writers are :mod:`.study_output`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from cosim.analysis.study_output import StudyError

__all__ = [
    "JointGrid",
    "plant_and_parameters",
    "default_pose",
    "rest_point",
    "grid_validity",
]


@dataclass(frozen=True)
class JointGrid:
    """n x n motor angles: q1 along columns, q2 along rows (rad)."""

    n: int
    q1_range: tuple[float, float] = (-math.pi, math.pi)
    q2_range: tuple[float, float] = (-math.pi, math.pi)

    def __post_init__(self) -> None:
        if self.n < 2:
            raise StudyError(f"grid size n must be at least 2, got {self.n}")

    @property
    def q1(self) -> np.ndarray:
        return np.linspace(*self.q1_range, self.n)

    @property
    def q2(self) -> np.ndarray:
        return np.linspace(*self.q2_range, self.n)

    def points(self) -> np.ndarray:
        """2 x n^2 array of (q1, q2), q1 fastest (row-major over the (q2, q1) image)."""
        g1, g2 = np.meshgrid(self.q1, self.q2)
        return np.vstack([g1.ravel(), g2.ravel()])

    def image(self, values: np.ndarray) -> np.ndarray:
        """A per-point vector as an n x n image (rows q2, columns q1)."""
        return np.asarray(values).reshape(self.n, self.n)


def plant_and_parameters(params: Mapping[str, float] | None = None):
    """(plant Component, model Functions, parameter vector) with ``params`` applied."""
    from cosim.components import fivebar
    from cosim.linear import parameter_vector

    plant = fivebar.component()
    return plant, fivebar.model(), parameter_vector(plant, params)


def default_pose(plant, p: Sequence[float]) -> tuple[float, float]:
    """The plant's initial motor angles (q1_0, q2_0) in ``p`` (rad)."""
    names = plant.names("parameters")
    return p[names.index("q1_0")], p[names.index("q2_0")]


def rest_point(solver, pose, p: Sequence[float]):
    """The gravity-holding equilibrium at ``pose`` = (q1, q2) (rad), velocities zero, from a
    :class:`cosim.linear.OperatingPointSolver` of the plant."""
    return solver(x={"q1": pose[0], "q2": pose[1], "dq1": 0.0, "dq2": 0.0}, params=p)


def grid_validity(plant, p: Sequence[float], q: np.ndarray) -> np.ndarray:
    """Status code of the plant at rest at each column of q (2 x N): 0 valid."""
    x = ca.MX.sym("x", plant.nx)
    zero_t, zero_u = ca.DM(0), ca.DM.zeros(plant.nu)
    f = ca.Function("status_at", [x], [plant.status(zero_t, x, zero_u, ca.DM(p))])
    n = q.shape[1]
    xs = np.vstack([q, np.zeros((plant.nx - 2, n))])
    return np.asarray(f.map(n)(xs)).ravel().astype(int)
