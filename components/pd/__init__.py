"""PD baseline: what the tracking looks like without any adaptation.

    e = q_ref - q,  tau = sat(Kp e + Kd edot, tau_max),  s = edot + lambda e (output only)

Stateless (no adaptive parameters). Outputs tau1 tau2 (N.m) and s1 s2 (rad/s).
The default gains equal the linear part of cmac_sd at its defaults (``readme.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from cosim.component import Component, Variable
from cosim.components.cmac.tracking import (
    TORQUE_OUTPUTS,
    TRACKING_INPUTS,
    all_finite,
    parse_options,
    saturate,
    tracking_errors,
)

__all__ = ["PdOptions", "component"]


@dataclass(frozen=True)
class PdOptions:
    """Substep bound (s); the PD law has no state, so it only sets the FMU's max_step."""

    max_step: float = 1e-3


PARAMETERS: tuple[Variable, ...] = (
    Variable("Kp", 105.0, "N.m/rad", "proportional gain (both joints)"),
    Variable("Kd", 0.525, "N.m.s/rad", "derivative gain (both joints)"),
    Variable("lambda", 200.0, "1/s", "slope of the reported s = edot + lambda e"),
    Variable("tau_max", 1.0, "N.m", "actuator torque limit per motor"),
)

_SIGNALS = (
    Variable("s1", 0.0, "rad/s", "sliding variable of joint 1, edot + lambda e"),
    Variable("s2", 0.0, "rad/s", "sliding variable of joint 2, edot + lambda e"),
)


def component(**options) -> Component:
    """The pd Component; options: see :class:`PdOptions`."""
    opts = parse_options(PdOptions, "pd", options)
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x = ca.SX.sym("x", 0)
    u = ca.SX.sym("u", len(TRACKING_INPUTS))
    p = ca.SX.sym("p", len(PARAMETERS))
    P = {v.name: p[i] for i, v in enumerate(PARAMETERS)}
    err = tracking_errors(u)
    tau = saturate(P["Kp"] * err.e + P["Kd"] * err.de, P["tau_max"])
    s = err.de + P["lambda"] * err.e
    code = ca.if_else(all_finite(u), 0, 1)
    names_in = ["t", "x", "u", "p"]
    return Component(
        name="pd",
        description="PD tracking controller (baseline without adaptation)",
        inputs=TRACKING_INPUTS,
        outputs=TORQUE_OUTPUTS + _SIGNALS,
        parameters=PARAMETERS,
        states=(),
        initial_state=ca.Function("initial_state", [p], [ca.SX(0, 1)], ["p"], ["x0"]),
        step=ca.Function("step", [t, x, u, p, h], [x], names_in + ["h"], ["x_next"]),
        output=ca.Function("output", [t, x, u, p], [ca.vertcat(tau, s)], names_in, ["y"]),
        status=ca.Function("status", [t, x, u, p], [code], names_in, ["code"]),
        status_messages=("non-finite input (a measured or reference signal is NaN or inf)",),
        max_step=opts.max_step,
    )
