"""A controller closing the loop on the five-bar, stepped in Python without a master.

One CasADi step (reference, controller output, plant RK4 step, controller step) is mapped
over N steps with ``mapaccum``: controller and plant exchange values once per h = 1 ms,
the controller sampling the plant before its step (zero-order hold on tau).

Reference: a circle of radius 20 mm, period 4 s, in task space, through the plant's
initial end-effector position, mapped to joint space by the plant's exact inverse
kinematics inside the graph (dq_ref, ddq_ref by differentiating it in t).
Uncertainty (READING-NOTES, paper V.B) from t = 4 s, as torques at the motors (tau_d):
    tau_d1 = 0.05 cos t sign(q1 q2) + 0.01 cos t,  tau_d2 = -0.01 sin t - 0.05 cos t sign(q1 q2)
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pytest

from cosim.components import fivebar

H = 1e-3
RADIUS, PERIOD, T_UNCERTAIN = 0.02, 4.0, 4.0


@dataclass(frozen=True)
class LoopRun:
    """Per step k (columns): t, e (2), tau (2), signals (2), plant and controller status,
    the 10 controller inputs u, task-space error (2, m)."""

    t: np.ndarray
    e: np.ndarray
    tau: np.ndarray
    signals: np.ndarray
    plant_status: np.ndarray
    controller_status: np.ndarray
    u: np.ndarray
    task_error: np.ndarray

    def window(self, t0, t1=np.inf):
        return (self.t >= t0 - 1e-9) & (self.t < t1 - 1e-9)

    def total_variation_per_second(self, t0=0.0):
        """sum_k |tau_{k+1} - tau_k| / duration per joint (N.m/s): the chattering measure."""
        w = self.window(t0)
        return np.abs(np.diff(self.tau[:, w], axis=1)).sum(axis=1) / (w.sum() * H)


class FiveBarLoop:
    def __init__(self, controller, n_steps):
        self.controller = controller
        self.plant = fivebar.component()
        self.model = fivebar.model()
        self.pp = self.plant.default_parameters()
        pl, mdl, pp, c = self.plant, self.model, self.pp, controller
        t = ca.SX.sym("t")
        xp, xc = ca.SX.sym("xp", pl.nx), ca.SX.sym("xc", c.nx)
        pc, unc = ca.SX.sym("pc", c.np), ca.SX.sym("unc")
        q0 = np.array(pl.initial_state(pp)).ravel()[:2]
        centre = np.array(mdl.forward_kinematics(q0, pp)).ravel() - [RADIUS, 0.0]
        w = 2 * np.pi / PERIOD
        xy_ref = centre + RADIUS * ca.vertcat(ca.cos(w * t), ca.sin(w * t))
        q_ref = mdl.inverse_kinematics(xy_ref, pp)
        dq_ref = ca.jacobian(q_ref, t)
        ddq_ref = ca.jacobian(dq_ref, t)
        no_u = ca.DM.zeros(pl.nu)
        yp = pl.output(t, xp, no_u, pp)
        q, dq, xy = yp[0:2], yp[4:6], yp[6:8]
        u = ca.vertcat(q, dq, q_ref, dq_ref, ddq_ref)
        yc = c.output(t, xc, u, pc)
        sg = ca.sign(q[0] * q[1])
        tau_d = unc * (t >= T_UNCERTAIN) * ca.vertcat(
            0.05 * ca.cos(t) * sg + 0.01 * ca.cos(t), -0.01 * ca.sin(t) - 0.05 * ca.cos(t) * sg
        )
        X = ca.vertcat(t, xp, xc)
        Xn = ca.vertcat(t + H, pl.step(t, xp, ca.vertcat(yc[0:2], tau_d), pp, H), c.step(t, xc, u, pc, H))
        out = ca.vertcat(t, q_ref - q, yc[0:4], pl.status(t, xp, no_u, pp), c.status(t, xc, u, pc), u, xy - xy_ref)
        self._F = ca.Function("loop", [X, pc, unc], [Xn, out]).mapaccum("loop_N", n_steps)

    def parameters(self, **changes):
        names = self.controller.names("parameters")
        p = dict(zip(names, self.controller.default_parameters()))
        unknown = set(changes) - set(p)
        if unknown:
            raise KeyError(f"no such controller parameters: {sorted(unknown)}")
        p.update(changes)
        return [float(p[n]) for n in names]

    def run(self, uncertainty=False, **changes):
        p = self.parameters(**changes)
        X0 = np.concatenate([[0.0], np.array(self.plant.initial_state(self.pp)).ravel(),
                             np.array(self.controller.initial_state(p)).ravel()])
        Y = np.array(self._F(X0, p, 1.0 if uncertainty else 0.0)[1])
        return LoopRun(t=Y[0], e=Y[1:3], tau=Y[3:5], signals=Y[5:7], plant_status=Y[7],
                       controller_status=Y[8], u=Y[9:19], task_error=Y[19:21])


@pytest.fixture(scope="module")
def five_bar_loop():
    """factory(controller, n_steps) -> FiveBarLoop (cached per module)."""
    cache = {}

    def make(controller, n_steps):
        key = (controller.name, n_steps)
        if key not in cache:
            cache[key] = FiveBarLoop(controller, n_steps)
        return cache[key]

    return make
