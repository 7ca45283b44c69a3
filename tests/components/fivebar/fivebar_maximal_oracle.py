"""Test oracle: the five-bar in maximal coordinates, written independently in numpy.

Coordinates: the four ABSOLUTE link angles th = (th1, th2, th3, th4) (th3 = q1 + q3,
th4 = q2 + q4 in the plant's terms). Each link's centre of mass is a sum of terms
a e(th_k + offset); its velocity and acceleration follow term by term. The loop is closed
by two constraints phi(th) = P1 + L3 e(th3) - (P2 + L4 e(th4)) = 0 with Lagrange
multipliers: the 6x6 saddle-point system

    [M  phi_th^T] [thdd  ]   [Q - b]
    [phi_th   0 ] [lambda] = [-gamma - 2 a phid - a^2 phi]   (Baumgarte, a = 20 1/s)

is solved at every evaluation. Nothing here uses the plant package (no closure formula,
no rho, no CasADi): only the parameter vector's order.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

__all__ = ["MaximalFiveBar"]

_BAUMGARTE = 20.0


def _e(a):
    return np.array([np.cos(a), np.sin(a)])


def _ep(a):
    return np.array([-np.sin(a), np.cos(a)])


class MaximalFiveBar:
    """Five-bar in absolute angles with two loop constraints; p in the plant's order."""

    def __init__(self, p):
        (self.L1, self.L2, self.L3, self.L4, self.L5,
         m1, m2, m3, m4, lc1, lc2, lc3, lc4, j1, j2, j3, j4,
         d1, d2, d3, d4, self.Lm1, self.Lm2, self.g, *_rest) = [float(v) for v in p]
        # centre of mass of link i: list of (length, angle index, offset) terms (+ base)
        self.bodies = [
            (m1, j1, np.zeros(2), [(lc1, 0, d1)]),
            (m2, j2, np.array([self.L5, 0.0]), [(lc2, 1, d2)]),
            (m3, j3, np.zeros(2), [(self.L1, 0, 0.0), (lc3, 2, d3)]),
            (m4, j4, np.array([self.L5, 0.0]), [(self.L2, 1, 0.0), (lc4, 3, d4)]),
        ]

    # -- constraints ------------------------------------------------------------------------
    def phi(self, th):
        return (self.L1 * _e(th[0]) + self.L3 * _e(th[2])
                - np.array([self.L5, 0.0]) - self.L2 * _e(th[1]) - self.L4 * _e(th[3]))

    def phi_th(self, th):
        return np.column_stack([self.L1 * _ep(th[0]), -self.L2 * _ep(th[1]),
                                self.L3 * _ep(th[2]), -self.L4 * _ep(th[3])])

    def gamma(self, th, w):
        return (-self.L1 * _e(th[0]) * w[0] ** 2 + self.L2 * _e(th[1]) * w[1] ** 2
                - self.L3 * _e(th[2]) * w[2] ** 2 + self.L4 * _e(th[3]) * w[3] ** 2)

    # -- dynamics ---------------------------------------------------------------------------
    def accelerations(self, th, w, tau):
        mass = np.zeros((4, 4))
        rhs = np.zeros(4)
        rhs[0] = tau[0] - self.Lm1 * w[0]
        rhs[1] = tau[1] - self.Lm2 * w[1]
        for k, (m, j, _base, terms) in enumerate(self.bodies):
            jac = np.zeros((2, 4))
            centripetal = np.zeros(2)
            for a, idx, off in terms:
                jac[:, idx] += a * _ep(th[idx] + off)
                centripetal -= a * _e(th[idx] + off) * w[idx] ** 2
            mass += m * jac.T @ jac
            mass[k, k] += j  # link k's angular velocity is w[k]
            rhs -= m * jac.T @ centripetal
            rhs -= m * self.g * jac[1, :]  # gravity along -y
        a_th = self.phi_th(th)
        phid = a_th @ w
        kkt = np.zeros((6, 6))
        kkt[:4, :4] = mass
        kkt[:4, 4:] = a_th.T
        kkt[4:, :4] = a_th
        b = np.concatenate([rhs, -self.gamma(th, w) - 2 * _BAUMGARTE * phid
                            - _BAUMGARTE**2 * self.phi(th)])
        return np.linalg.solve(kkt, b)[:4]

    def energy(self, th, w):
        kinetic, potential = 0.0, 0.0
        for k, (m, j, base, terms) in enumerate(self.bodies):
            v = sum(a * _ep(th[i] + off) * w[i] for a, i, off in terms)
            r = base + sum(a * _e(th[i] + off) for a, i, off in terms)
            kinetic += 0.5 * m * v @ v + 0.5 * j * w[k] ** 2
            potential += m * self.g * r[1]
        return kinetic, potential

    # -- consistent initial state and simulation ---------------------------------------------
    def assemble(self, q, dq, guess34):
        """Absolute angles and rates for motor angles q, rates dq (Newton from guess34)."""
        def residual(t34):
            return self.phi(np.array([q[0], q[1], t34[0], t34[1]]))

        t34, _info, ok, msg = fsolve(residual, guess34, xtol=1e-15, full_output=True)
        if ok != 1:
            raise RuntimeError(f"oracle could not assemble: {msg}")
        th = np.array([q[0], q[1], t34[0], t34[1]])
        a_th = self.phi_th(th)
        w34 = np.linalg.solve(a_th[:, 2:], -a_th[:, :2] @ np.asarray(dq, float))
        return th, np.array([dq[0], dq[1], w34[0], w34[1]])

    def simulate(self, th0, w0, torque, t_end, t_eval, rtol=1e-12, atol=1e-13):
        def rhs(t, z):
            return np.concatenate([z[4:], self.accelerations(z[:4], z[4:], torque(t, z[:4], z[4:]))])

        sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([th0, w0]), method="DOP853",
                        rtol=rtol, atol=atol, t_eval=t_eval)
        if not sol.success:
            raise RuntimeError(sol.message)
        return sol.y
