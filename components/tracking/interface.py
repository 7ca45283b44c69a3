"""The joint-space tracking interface every controller of the project shares.

Inputs (in this order): q1 q2 dq1 dq2 q1_ref q2_ref dq1_ref dq2_ref ddq1_ref ddq2_ref.
The first two outputs are always tau1 tau2 (N.m). Also the sliding variable
s = edot + lambda e that cmac_smc, rbf and pd report, the torque limit (and the clipping
behind it) and the options parser
(finiteness: :func:`cosim.component.all_finite`).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from cosim.component import Variable
from cosim.options import OptionsError
from cosim.options import parse_options as _parse_options

__all__ = [
    "TRACKING_INPUTS",
    "TORQUE_OUTPUTS",
    "SLIDING_OUTPUTS",
    "ControllerOptionsError",
    "TrackingErrors",
    "tracking_errors",
    "sliding_variable",
    "clip",
    "saturate",
    "parse_options",
]

TRACKING_INPUTS: tuple[Variable, ...] = (
    Variable("q1", 0.0, "rad", "measured angle of motor joint 1"),
    Variable("q2", 0.0, "rad", "measured angle of motor joint 2"),
    Variable("dq1", 0.0, "rad/s", "measured velocity of motor joint 1"),
    Variable("dq2", 0.0, "rad/s", "measured velocity of motor joint 2"),
    Variable("q1_ref", 0.0, "rad", "reference angle of joint 1"),
    Variable("q2_ref", 0.0, "rad", "reference angle of joint 2"),
    Variable("dq1_ref", 0.0, "rad/s", "reference velocity of joint 1"),
    Variable("dq2_ref", 0.0, "rad/s", "reference velocity of joint 2"),
    Variable("ddq1_ref", 0.0, "rad/s2", "reference acceleration of joint 1"),
    Variable("ddq2_ref", 0.0, "rad/s2", "reference acceleration of joint 2"),
)

TORQUE_OUTPUTS: tuple[Variable, ...] = (
    Variable("tau1", 0.0, "N.m", "torque command of motor 1 (saturated at tau_max)"),
    Variable("tau2", 0.0, "N.m", "torque command of motor 2 (saturated at tau_max)"),
)

SLIDING_OUTPUTS: tuple[Variable, ...] = (
    Variable("s1", 0.0, "rad/s", "sliding variable of joint 1, edot + lambda e"),
    Variable("s2", 0.0, "rad/s", "sliding variable of joint 2, edot + lambda e"),
)


class ControllerOptionsError(OptionsError):
    """An unknown or invalid option of a controller component."""


@dataclass(frozen=True)
class TrackingErrors:
    """e = q_ref - q (eq. 12), its derivative, and the reference acceleration (2 x 1 each)."""

    e: ca.SX
    de: ca.SX
    ddq_ref: ca.SX


def tracking_errors(u: ca.SX) -> TrackingErrors:
    """Split the 10 tracking inputs into e, de and ddq_ref."""
    q, dq, q_ref, dq_ref, dd_ref = u[0:2], u[2:4], u[4:6], u[6:8], u[8:10]
    return TrackingErrors(e=q_ref - q, de=dq_ref - dq, ddq_ref=dd_ref)


def sliding_variable(e, de, lam):
    """s = edot + lambda e (rad/s)."""
    return de + lam * e


def clip(v: ca.SX, lo: ca.SX, hi: ca.SX) -> ca.SX:
    """Each entry of v clipped to [lo, hi] (the torque limit, the networks' projections)."""
    return ca.fmin(ca.fmax(v, lo), hi)


def saturate(tau: ca.SX, tau_max: ca.SX) -> ca.SX:
    """Actuator limit: each entry clipped to [-tau_max, tau_max]."""
    return clip(tau, -tau_max, tau_max)


def parse_options(cls, component_name: str, options: dict):
    """:func:`cosim.options.parse_options` raising :class:`ControllerOptionsError`."""
    return _parse_options(cls, component_name, options, error=ControllerOptionsError)
