"""Adaptive RBF network controller in the standard form (the paper's second comparator).

    z = [e1, e2, edot1, edot2],  e = q_ref - q,  s = edot + lambda e
    h_k = exp(-||z - c_k||^2 / (2 b^2)),  k = 1..n_h, fixed centres c_k
    tau = sat(W^T h + Kv s, tau_max)
    W_dot = gamma h s^T, projected onto |w_kj| <= w_max

Outputs tau1 tau2 (N.m) and s1 s2 (rad/s). State: W_k_j (N.m). See ``readme.md``.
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

__all__ = ["RbfOptions", "component", "hidden_layer"]


@dataclass(frozen=True)
class RbfOptions:
    """Structural options: number of hidden nodes, substep bound (s)."""

    n_h: int = 11
    max_step: float = 1e-3


PARAMETERS: tuple[Variable, ...] = (
    Variable("lambda", 200.0, "1/s", "slope of s = edot + lambda e (same surface as the CMACs)"),
    Variable("gamma", 0.25, "", "weight learning rate Gamma (scalar times identity)"),
    Variable("Kv", 0.525, "N.m.s/rad", "gain of the robust term Kv s"),
    Variable("width", 1.2, "", "width b of every Gaussian node"),
    Variable("c_min", -1.0, "", "centre of the first node along every input"),
    Variable("c_max", 1.0, "", "centre of the last node along every input"),
    Variable("w0", 0.0, "N.m", "initial value of every weight"),
    Variable("tau_max", 1.0, "N.m", "actuator torque limit per motor"),
    Variable("w_max", 2.0, "N.m", "projection bound |w_kj| <= w_max"),
)

_SIGNALS = (
    Variable("s1", 0.0, "rad/s", "sliding variable of joint 1, edot + lambda e"),
    Variable("s2", 0.0, "rad/s", "sliding variable of joint 2, edot + lambda e"),
)

STATUS_MESSAGES: tuple[str, ...] = (
    "non-finite adaptive state (a weight is NaN or inf)",
    "non-finite input (a measured or reference signal is NaN or inf)",
)


def hidden_layer(z: ca.SX, n_h: int, c_min, c_max, width) -> ca.SX:
    """h (n_h x 1): h_k = exp(-||z - c_k||^2 / (2 b^2)), centres evenly from c_min to
    c_max, equal in every coordinate of z."""
    hs = []
    for k in range(n_h):
        c = c_min + (k / (n_h - 1) if n_h > 1 else 0.5) * (c_max - c_min)
        d = z - c
        hs.append(ca.exp(-ca.dot(d, d) / (2 * width * width)))
    return ca.vertcat(*hs)


def component(**options) -> Component:
    """The rbf Component; options: see :class:`RbfOptions`."""
    opts = parse_options(RbfOptions, "rbf", options)
    n_h, n_j = opts.n_h, 2
    states = tuple(
        Variable(f"W_{k}_{j}", 0.0, "N.m", f"weight of hidden node {k} to output {j}")
        for k in range(1, n_h + 1)
        for j in range(1, n_j + 1)
    )
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x = ca.SX.sym("x", n_h * n_j)
    u = ca.SX.sym("u", len(TRACKING_INPUTS))
    p = ca.SX.sym("p", len(PARAMETERS))
    P = {v.name: p[i] for i, v in enumerate(PARAMETERS)}

    W = ca.reshape(x, n_j, n_h).T  # row-major state order W_1_1, W_1_2, W_2_1, ...
    err = tracking_errors(u)
    s = err.de + P["lambda"] * err.e
    hid = hidden_layer(ca.vertcat(err.e, err.de), n_h, P["c_min"], P["c_max"], P["width"])
    tau = saturate(W.T @ hid + P["Kv"] * s, P["tau_max"])
    W_next = ca.fmin(ca.fmax(W + h * P["gamma"] * (hid @ s.T), -P["w_max"]), P["w_max"])
    x0 = P["w0"] * ca.SX.ones(n_h * n_j)
    code = ca.if_else(all_finite(x), ca.if_else(all_finite(u), 0, 2), 1)
    names_in = ["t", "x", "u", "p"]
    return Component(
        name="rbf",
        description="adaptive RBF network controller with a robust term Kv s",
        inputs=TRACKING_INPUTS,
        outputs=TORQUE_OUTPUTS + _SIGNALS,
        parameters=PARAMETERS,
        states=states,
        initial_state=ca.Function("initial_state", [p], [x0], ["p"], ["x0"]),
        step=ca.Function("step", [t, x, u, p, h], [ca.vec(W_next.T)], names_in + ["h"], ["x_next"]),
        output=ca.Function("output", [t, x, u, p], [ca.vertcat(tau, s)], names_in, ["y"]),
        status=ca.Function("status", [t, x, u, p], [code], names_in, ["code"]),
        status_messages=STATUS_MESSAGES,
        max_step=opts.max_step,
    )
