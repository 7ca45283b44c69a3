"""A controller closing the loop on the five-bar, stepped in Python without a master.

One CasADi step (reference, controller output, plant RK4 step, controller step) is mapped
over N steps with ``mapaccum``: controller and plant exchange values once per h = 1 ms,
the controller sampling the plant before its step (zero-order hold on tau).

Reference: the project's ``reference`` component, a circle of radius 20 mm, period 4 s,
in task space, starting at rest (1 s ramp-in of the angular rate) at the plant's initial
end-effector position; it maps the path to joint space by exact inverse kinematics.
Uncertainty: the ``disturbance`` component (paper V.B, motor torques tau_d from t = 4 s),
switched on and off by its ``gain``.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pytest

from cosim.components import disturbance, fivebar, reference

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


def _parameter_values(comp, **changes):
    """The component's default parameters with ``changes`` (numbers or CasADi symbols)."""
    names = comp.names("parameters")
    p = dict(zip(names, comp.default_parameters()))
    unknown = set(changes) - set(p)
    if unknown:
        raise KeyError(f"no such {comp.name} parameters: {sorted(unknown)}")
    p.update(changes)
    return [p[n] for n in names]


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
        start = np.array(mdl.forward_kinematics(q0, pp)).ravel()
        plant_p = dict(zip(pl.names("parameters"), pp))
        ref = reference.component()
        pr = _parameter_values(ref, centre_x=start[0] - RADIUS, centre_y=start[1], radius=RADIUS,
                               period=PERIOD, phase0=0.0,
                               **{f"L{i}": plant_p[f"L{i}"] for i in range(1, 6)})
        no_x = ca.DM(0, 1)
        yr = ref.output(t, no_x, ca.DM(0, 1), ca.DM(pr))
        q_ref, dq_ref, ddq_ref, xy_ref = yr[0:2], yr[2:4], yr[4:6], yr[6:8]
        no_u = ca.DM.zeros(pl.nu)
        yp = pl.output(t, xp, no_u, pp)
        q, dq, xy = yp[0:2], yp[4:6], yp[6:8]
        u = ca.vertcat(q, dq, q_ref, dq_ref, ddq_ref)
        yc = c.output(t, xc, u, pc)
        dist = disturbance.component()
        tau_d = dist.output(t, no_x, q, ca.vertcat(*_parameter_values(dist, t_on=T_UNCERTAIN, gain=unc)))
        X = ca.vertcat(t, xp, xc)
        Xn = ca.vertcat(t + H, pl.step(t, xp, ca.vertcat(yc[0:2], tau_d), pp, H), c.step(t, xc, u, pc, H))
        out = ca.vertcat(t, q_ref - q, yc[0:4], pl.status(t, xp, no_u, pp), c.status(t, xc, u, pc), u, xy - xy_ref)
        self._F = ca.Function("loop", [X, pc, unc], [Xn, out]).mapaccum("loop_N", n_steps)

    def parameters(self, **changes):
        return [float(v) for v in _parameter_values(self.controller, **changes)]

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
