"""Toy components for the FMU toolchain tests (imported by name: ``from fmu_toys import``;
a distinct module name, since several test folders have a conftest.py).

* ``oscillator``: continuous (Model Exchange + Co-Simulation) mass-spring-damper whose
  outputs ``pos``/``vel`` are its states, an output with direct feedthrough (``acc``)
  and one without (``energy``), RK4 substeps of at most 1 ms, a status error when the
  energy exceeds ``E_max``.
* ``accumulator``: discrete (Co-Simulation only) integrator with a local state ``s``,
  an Integer parameter, feedthrough, 10 ms substeps and a status error past ``limit``.
* ``edge_case``/``EDGE_CASES``: toys lacking inputs, states, outputs or parameters.
"""

from __future__ import annotations

import casadi as ca

from cosim.component import Component, Variable

__all__ = ["oscillator", "accumulator", "edge_case", "EDGE_CASES"]


def oscillator(**overrides) -> Component:
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u", 1), ca.SX.sym("p", 6)
    m, k, c, pos0, vel0, emax = (p[i] for i in range(6))

    def f(xx):
        return ca.vertcat(xx[1], (u[0] - k * xx[0] - c * xx[1]) / m)

    k1 = f(x)
    k2 = f(x + h / 2 * k1)
    k3 = f(x + h / 2 * k2)
    k4 = f(x + h * k3)
    x_next = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    energy = 0.5 * k * x[0] ** 2 + 0.5 * m * x[1] ** 2
    acc = (u[0] - k * x[0] - c * x[1]) / m
    status = ca.if_else(m <= 0, 2, ca.if_else(energy > emax, 1, 0))
    args = dict(
        name="oscillator",
        description="mass-spring-damper (toy)",
        inputs=(Variable("F", 0.0, "N", "applied force"),),
        outputs=(Variable("pos", 0.0, "m"), Variable("vel", 0.0, "m/s"),
                 Variable("acc", 0.0, "m/s2"), Variable("energy", 0.0, "J")),
        parameters=(Variable("m", 2.0, "kg"), Variable("k", 50.0, "N/m"),
                    Variable("c", 0.4, "N.s/m"), Variable("pos_0", 0.1, "m"),
                    Variable("vel_0", 0.0, "m/s"), Variable("E_max", 10.0, "J")),
        states=(Variable("pos", 0.0, "m"), Variable("vel", 0.0, "m/s")),
        initial_state=ca.Function("x0", [p], [ca.vertcat(pos0, vel0)]),
        step=ca.Function("step", [t, x, u, p, h], [x_next]),
        output=ca.Function("output", [t, x, u, p], [ca.vertcat(x[0], x[1], acc, energy)]),
        status=ca.Function("status", [t, x, u, p], [status]),
        status_messages=("energy exceeds E_max", "mass m must be positive"),
        max_step=1e-3,
        derivative=ca.Function("derivative", [t, x, u, p], [f(x)]),
    )
    args.update(overrides)
    return Component(**args)


def accumulator(**overrides) -> Component:
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", 1), ca.SX.sym("u", 1), ca.SX.sym("p", 4)
    gain, s0, limit, sign = (p[i] for i in range(4))
    args = dict(
        name="accumulator",
        description="discrete integrator with feedthrough (toy)",
        inputs=(Variable("e", 0.0, "", "error signal"),),
        outputs=(Variable("y", 0.0, ""), Variable("s_out", 0.0, "")),
        parameters=(Variable("K", 2.0, "1/s"), Variable("s_0", 0.0, ""),
                    Variable("limit", 5.0, ""), Variable("sign", 1, "", type="Integer")),
        states=(Variable("s", 0.0, ""),),
        initial_state=ca.Function("x0", [p], [s0]),
        # exact discrete integration of a held input plus a nonlinear term (t dependent)
        step=ca.Function("step", [t, x, u, p, h],
                         [x + h * gain * u[0] + h * ca.sin(t) * 1e-3 * x]),
        output=ca.Function("output", [t, x, u, p],
                           [ca.vertcat(sign * (x[0] + gain * u[0]), x[0])]),
        status=ca.Function("status", [t, x, u, p], [ca.if_else(ca.fabs(x[0]) > limit, 1, 0)]),
        status_messages=("accumulator state s exceeds limit",),
        max_step=0.01,
    )
    args.update(overrides)
    return Component(**args)


def edge_case(name: str, nx: int, nu: int, ny: int, np_: int, continuous: bool = False) -> Component:
    """A toy with the given numbers of states, inputs, outputs and parameters (any may be
    zero): x' = -x + sum(u) + sum(p) (explicit Euler steps when discrete), outputs
    y_j = (j + 1) * (sum(x) + sum(u)), status always 0."""
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("p", np_)
    drive = ca.sum1(u) + ca.sum1(p)
    xdot = -x + drive * ca.DM.ones(nx) if nx else ca.SX(0, 1)
    y = ca.vertcat(*[(j + 1) * (ca.sum1(x) + ca.sum1(u)) for j in range(ny)]) if ny else ca.SX(0, 1)
    args = dict(
        name=name,
        description=f"edge case: {nx} states, {nu} inputs, {ny} outputs, {np_} parameters",
        inputs=tuple(Variable(f"u{k}", 0.5) for k in range(nu)),
        outputs=tuple(Variable(f"y{k}") for k in range(ny)),
        parameters=tuple(Variable(f"p{k}", 0.25) for k in range(np_)),
        states=tuple(Variable(f"x{k}") for k in range(nx)),
        initial_state=ca.Function("x0", [p], [ca.SX.ones(nx) if nx else ca.SX(0, 1)]),
        step=ca.Function("step", [t, x, u, p, h], [x + h * xdot]),
        output=ca.Function("output", [t, x, u, p], [y]),
        status=ca.Function("status", [t, x, u, p], [ca.SX(0)]),
        status_messages=(),
        max_step=0.01,
        derivative=ca.Function("derivative", [t, x, u, p], [xdot]) if continuous else None,
    )
    return Component(**args)


# name -> (nx, nu, ny, np, continuous): every size that a component may lack
EDGE_CASES = {
    "no_inputs": (1, 0, 1, 1, False),       # like the reference generator
    "stateless": (0, 1, 1, 1, False),       # like the pd controller
    "no_outputs": (2, 1, 0, 1, False),
    "no_parameters": (1, 1, 1, 0, False),
    "nothing": (0, 0, 0, 0, False),
    "free_decay": (2, 0, 1, 0, True),       # Model Exchange without inputs or parameters
}
