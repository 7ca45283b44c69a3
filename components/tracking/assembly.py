"""The symbols and the Component of a tracking controller, shared by all four controllers.

Every controller has the inputs of :data:`TRACKING_INPUTS`, outputs tau1 tau2 then its own
signals, and the status codes 1 (non-finite adaptive state; stateless controllers have
none) and 2 (non-finite input; 1 when there is no state). Code 1 is reached only when
``status`` is called directly on a non-finite state: both co-simulation backends refuse a
non-finite state themselves (at initialisation, e.g. a NaN start or parameter, and after
every substep) before calling ``status``. It is kept so the codes stay stable.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca

from cosim.component import Component, Variable, all_finite
from cosim.components.tracking.interface import TORQUE_OUTPUTS, TRACKING_INPUTS

__all__ = ["NONFINITE_INPUT", "ControllerSymbols", "controller_symbols", "tracking_component"]

NONFINITE_INPUT = "non-finite input (a measured or reference signal is NaN or inf)"


@dataclass(frozen=True)
class ControllerSymbols:
    """Arguments of the controller's Functions: t, h (s), x (state), u (the tracking
    inputs), p (parameters); ``P`` maps each parameter name to its entry of p."""

    t: ca.SX
    h: ca.SX
    x: ca.SX
    u: ca.SX
    p: ca.SX
    P: dict


def controller_symbols(n_states: int, parameters: Sequence[Variable]) -> ControllerSymbols:
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x = ca.SX.sym("x", n_states)
    u = ca.SX.sym("u", len(TRACKING_INPUTS))
    p = ca.SX.sym("p", len(parameters))
    return ControllerSymbols(t, h, x, u, p, {v.name: p[i] for i, v in enumerate(parameters)})


def tracking_component(
    sym: ControllerSymbols,
    *,
    name: str,
    description: str,
    parameters: tuple[Variable, ...],
    states: tuple[Variable, ...],
    signal_outputs: tuple[Variable, ...],
    x0: ca.SX,
    x_next: ca.SX,
    y: ca.SX,
    max_step: float,
    adaptive_state: str | None = None,
) -> Component:
    """The Component of a controller whose expressions are built on ``sym``: ``y`` is
    [tau; signals], ``adaptive_state`` says what the state holds (e.g. "a weight") for the
    status message, None for a stateless controller."""
    t, h, x, u, p = sym.t, sym.h, sym.x, sym.u, sym.p
    if adaptive_state is None:
        code = ca.if_else(all_finite(u), 0, 1)
        messages: tuple[str, ...] = (NONFINITE_INPUT,)
    else:
        code = ca.if_else(all_finite(x), ca.if_else(all_finite(u), 0, 2), 1)
        messages = (
            f"non-finite adaptive state ({adaptive_state} is NaN or inf; a state given to status "
            "directly: the co-simulation backends refuse a non-finite state themselves)",
            NONFINITE_INPUT,
        )
    names_in = ["t", "x", "u", "p"]
    return Component(
        name=name,
        description=description,
        inputs=TRACKING_INPUTS,
        outputs=TORQUE_OUTPUTS + signal_outputs,
        parameters=parameters,
        states=states,
        initial_state=ca.Function(f"{name}_initial_state", [p], [x0], ["p"], ["x0"]),
        step=ca.Function(f"{name}_step", [t, x, u, p, h], [x_next], names_in + ["h"], ["x_next"]),
        output=ca.Function(f"{name}_output", [t, x, u, p], [y], names_in, ["y"]),
        status=ca.Function(f"{name}_status", [t, x, u, p], [code], names_in, ["code"]),
        status_messages=messages,
        max_step=max_step,
        sample_period=max_step,  # adaptation and control law run once per max_step
    )
