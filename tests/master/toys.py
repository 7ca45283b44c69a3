"""Small Components for master tests (importable as ``toys`` from tests in this folder).

* ``oscillator``: a damped mass per joint, x = (q1, q2, dq1, dq2), inputs tau1 tau2,
  outputs q1 q2 dq1 dq2 (no feedthrough), explicit Euler substeps of at most max_step.
* ``spring``: stateless feedthrough tau_i = -k (q_i - q_ref) - c dq_i (+ an integral state
  z_i of the error so that the state path matters).
* ``gain``: y = k u, full feedthrough (for algebraic loops).
* ``fuse``: an integrator of u that fails (status 1) once its state exceeds a limit.
* ``blowup``: y = u, then +inf after t_bad (for values an FMU refuses).
"""

from __future__ import annotations

import casadi as ca

from cosim.component import Component, Variable

__all__ = ["oscillator", "spring", "gain", "fuse", "blowup"]


def _fns(t, x, u, p, h, x_next, y, code):
    n = ["t", "x", "u", "p"]
    return dict(
        step=ca.Function("step", [t, x, u, p, h], [x_next], n + ["h"], ["x_next"]),
        output=ca.Function("output", [t, x, u, p], [y], n, ["y"]),
        status=ca.Function("status", [t, x, u, p], [code], n, ["code"]),
    )


def oscillator(max_step: float = 2.5e-4, name: str = "oscillator") -> Component:
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", 4), ca.SX.sym("u", 2), ca.SX.sym("p", 6)
    q, dq = x[0:2], x[2:4]
    m, b = p[0], p[1]
    ddq = (u - b * dq - 3.0 * q) / m + 0.1 * ca.sin(t)
    x_next = x + h * ca.vertcat(dq, ddq)
    return Component(
        name=name,
        description="two damped masses",
        inputs=(Variable("tau1"), Variable("tau2")),
        outputs=tuple(Variable(n) for n in ("q1", "q2", "dq1", "dq2")),
        parameters=(
            Variable("m", 0.5),
            Variable("b", 0.2),
            Variable("q1_0", 0.3),
            Variable("q2_0", -0.2),
            Variable("dq1_0", 0.0),
            Variable("dq2_0", 0.0),
        ),
        states=tuple(Variable(n) for n in ("q1", "q2", "dq1", "dq2")),
        initial_state=ca.Function("initial_state", [p], [p[2:6]]),
        status_messages=("non-finite state",),
        max_step=max_step,
        **_fns(t, x, u, p, h, x_next, x, ca.if_else(ca.fabs(ca.sum1(x)) < ca.inf, 0, 1)),
    )


def spring(max_step: float = 1e-3, name: str = "spring") -> Component:
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u", 5), ca.SX.sym("p", 3)
    q, dq, q_ref = u[0:2], u[2:4], u[4]
    k, c, ki = p[0], p[1], p[2]
    e = q_ref - q
    tau = k * e - c * dq + ki * x
    return Component(
        name=name,
        description="PI spring controller",
        inputs=tuple(Variable(n) for n in ("q1", "q2", "dq1", "dq2", "q_ref")),
        outputs=(Variable("tau1"), Variable("tau2")),
        parameters=(Variable("k", 4.0), Variable("c", 0.5), Variable("ki", 2.0)),
        states=(Variable("z1"), Variable("z2")),
        initial_state=ca.Function("initial_state", [p], [ca.DM.zeros(2)]),
        status_messages=(),
        max_step=max_step,
        **_fns(t, x, u, p, h, x + h * e, tau, ca.SX(0)),
    )


def gain(k: float = 2.0, name: str = "gain") -> Component:
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", 0), ca.SX.sym("u", 1), ca.SX.sym("p", 1)
    return Component(
        name=name,
        description="static gain",
        inputs=(Variable("u"),),
        outputs=(Variable("y"), Variable("t_out")),
        parameters=(Variable("k", k),),
        states=(),
        initial_state=ca.Function("initial_state", [p], [ca.SX(0, 1)]),
        status_messages=(),
        max_step=1.0,
        **_fns(t, x, u, p, h, x, ca.vertcat(p[0] * u, t), ca.SX(0)),
    )


def fuse(limit: float = 1.0, name: str = "fuse") -> Component:
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", 1), ca.SX.sym("u", 1), ca.SX.sym("p", 1)
    return Component(
        name=name,
        description="integrator that blows its fuse",
        inputs=(Variable("u", 1.0),),
        outputs=(Variable("z"),),
        parameters=(Variable("limit", limit),),
        states=(Variable("z"),),
        initial_state=ca.Function("initial_state", [p], [ca.DM.zeros(1)]),
        status_messages=("fuse blown: z above limit",),
        max_step=1e-3,
        **_fns(t, x, u, p, h, x + h * u, x, ca.if_else(x[0] > p[0], 1, 0)),
    )


def blowup(t_bad: float = 0.05, name: str = "blowup") -> Component:
    """y = u until t > t_bad, then +inf (a value an FMU downstream must refuse); no state."""
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", 0), ca.SX.sym("u", 1), ca.SX.sym("p", 1)
    return Component(
        name=name,
        description="passes its input, then an infinity",
        inputs=(Variable("u"),),
        outputs=(Variable("y"),),
        parameters=(Variable("t_bad", t_bad),),
        states=(),
        initial_state=ca.Function("initial_state", [p], [ca.SX(0, 1)]),
        status_messages=(),
        max_step=1.0,
        **_fns(t, x, u, p, h, x, ca.if_else(t > p[0], ca.inf, u[0]), ca.SX(0)),
    )
