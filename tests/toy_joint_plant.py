"""A toy two-joint plant closed by a tracking controller, for the controller tests.

    q'' = -a q' - c sin q + g0 tau + load    per joint, decoupled, g0 > 0 (rad, s, N.m)

stepped by RK4 over h with the controller's torque held; reference
q_d = (0.2 sin w t, 0.1 cos w t) rad with its exact rates. Importable from any test
below tests/ (pytest puts this folder on sys.path for the root conftest.py).
"""

import casadi as ca

__all__ = ["toy_tracking_loop"]


def toy_tracking_loop(comp, *, a, stiffness, g0, load, w, h, n_steps):
    """F(X0, p) -> (X_N, Y), one step mapped over ``n_steps`` with ``mapaccum``.

    X = [t, q1, q2, dq1, dq2, controller state]; p the controller's parameters; Y per step
    (columns): e = q_d - q (2 rows), then the controller's outputs."""
    t, xp = ca.SX.sym("t"), ca.SX.sym("xp", 4)
    xc, pc = ca.SX.sym("xc", comp.nx), ca.SX.sym("pc", comp.np)
    qd = ca.vertcat(0.2 * ca.sin(w * t), 0.1 * ca.cos(w * t))
    dqd = ca.vertcat(0.2 * w * ca.cos(w * t), -0.1 * w * ca.sin(w * t))
    u = ca.vertcat(xp, qd, dqd, -w * w * qd)
    y = comp.output(t, xc, u, pc)

    def rhs(z):
        return ca.vertcat(z[2:4], -a * z[2:4] - stiffness * ca.sin(z[0:2]) + g0 * y[0:2] + ca.DM(load))

    k1 = rhs(xp)
    k2 = rhs(xp + h / 2 * k1)
    k3 = rhs(xp + h / 2 * k2)
    k4 = rhs(xp + h * k3)
    X = ca.vertcat(t, xp, xc)
    Xn = ca.vertcat(t + h, xp + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), comp.step(t, xc, u, pc, h))
    return ca.Function("toy_loop", [X, pc], [Xn, ca.vertcat(qd - xp[0:2], y)]).mapaccum("toy_loop_N", n_steps)
