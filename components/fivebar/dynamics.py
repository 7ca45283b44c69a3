"""Dynamics of the five-bar plant as CasADi expression builders (SX or MX).

Open tree in q' = (q1, q2, q3, q4): link i has mass m_i, centre of mass at distance lc_i
from its proximal joint at angle (link angle + delta_i), inertia J_i about it. Derived
from T = sum 1/2 m_i |v_ci|^2 + 1/2 J_i w_i^2 (see :mod:`.lagrangian`, which derives it
by Hessians and is the test reference), with c3 = cos(q3 + delta3), c4 = cos(q4 + delta4):

    M'11 = m1 lc1^2 + J1 + m3 (L1^2 + lc3^2 + 2 L1 lc3 c3) + J3
    M'13 = m3 (lc3^2 + L1 lc3 c3) + J3,          M'33 = m3 lc3^2 + J3
    M'22 = m2 lc2^2 + J2 + m4 (L2^2 + lc4^2 + 2 L2 lc4 c4) + J4
    M'24 = m4 (lc4^2 + L2 lc4 c4) + J4,          M'44 = m4 lc4^2 + J4
    c'(q', dq') = C' dq' with the paper's eq. (5) C' (gamma1 = -m3 L1 lc3 sin(q3 + delta3))
    V = g [m1 lc1 sin(q1 + d1) + m3 (L1 sin q1 + lc3 sin(q1 + q3 + d3)) + (same for 2, 4)]

The paper's printed m'11 lacks the 2, m'22 has l2 -> tau2 and lacks the 2, m'24 has
lc4^2 -> tau3^2, and g'1, g'2 offset the m3 l1 / m4 l2 terms by delta1 / delta2 (wrong).

Reduction by the virtual-work projection (the fast form, used by :func:`ode`): with
rho = [I; R] and qdd' = rho qdd + [0; a_p] (:mod:`.kinematics`),

    M(q) = rho^T M' rho
    M qdd + h(q, dq) + Lm dq = tau,   h = rho^T (M' [0; a_p] + c' + g') = C dq + g

tau = motor + disturbance torques at A and B. :func:`coriolis_matrix` gives the C with
Mdot - 2C skew (Christoffel symbols of M); C dq equals the velocity part of h.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import casadi as ca

from . import kinematics as kin
from .parameters import NP, unpack

__all__ = [
    "tree_mass_matrix",
    "tree_coriolis_matrix",
    "tree_gravity",
    "ReducedTerms",
    "reduced_terms",
    "mass_matrix",
    "velocity_terms",
    "gravity",
    "coriolis_matrix",
    "ode",
    "forward_dynamics",
    "energy",
    "solve_2x2",
    "potential_energy",
]


# -- open tree in q' ---------------------------------------------------------------------
def tree_mass_matrix(qt, p):
    """M'(q') (4x4, kg.m2), rows/columns in the order (q1, q2, q3, q4)."""
    s = unpack(p)
    c3 = ca.cos(qt[2] + s.delta3)
    c4 = ca.cos(qt[3] + s.delta4)
    m11, m13, m33 = _chain_mass(s.m1, s.lc1, s.J1, s.m3, s.lc3, s.J3, s.L1, c3)
    m22, m24, m44 = _chain_mass(s.m2, s.lc2, s.J2, s.m4, s.lc4, s.J4, s.L2, c4)
    z = 0 * m11
    return ca.vertcat(
        ca.horzcat(m11, z, m13, z),
        ca.horzcat(z, m22, z, m24),
        ca.horzcat(m13, z, m33, z),
        ca.horzcat(z, m24, z, m44),
    )


def _chain_mass(m_a, lc_a, j_a, m_p, lc_p, j_p, l_a, cos_p):
    """(M'aa, M'ap, M'pp) of one chain: active link a, passive link p hinged at its tip."""
    m_pp = m_p * lc_p**2 + j_p
    m_ap = m_pp + m_p * l_a * lc_p * cos_p
    m_aa = m_a * lc_a**2 + j_a + m_p * (l_a**2 + lc_p**2 + 2 * l_a * lc_p * cos_p) + j_p
    return m_aa, m_ap, m_pp


def tree_coriolis_matrix(qt, dqt, p):
    """C'(q', dq') (4x4), eq. (5) of the paper (which is right): c' = C' dq'."""
    s = unpack(p)
    g1 = -s.m3 * s.L1 * s.lc3 * ca.sin(qt[2] + s.delta3)
    g2 = -s.m4 * s.L2 * s.lc4 * ca.sin(qt[3] + s.delta4)
    z = 0 * g1
    return ca.vertcat(
        ca.horzcat(g1 * dqt[2], z, g1 * (dqt[0] + dqt[2]), z),
        ca.horzcat(z, g2 * dqt[3], z, g2 * (dqt[1] + dqt[3])),
        ca.horzcat(-g1 * dqt[0], z, z, z),
        ca.horzcat(z, -g2 * dqt[1], z, z),
    )


def tree_gravity(qt, p):
    """g'(q') = dV/dq' (4, N.m)."""
    s = unpack(p)
    k3 = s.m3 * s.lc3 * ca.cos(qt[0] + qt[2] + s.delta3)
    k4 = s.m4 * s.lc4 * ca.cos(qt[1] + qt[3] + s.delta4)
    g1 = s.m1 * s.lc1 * ca.cos(qt[0] + s.delta1) + s.m3 * s.L1 * ca.cos(qt[0]) + k3
    g2 = s.m2 * s.lc2 * ca.cos(qt[1] + s.delta2) + s.m4 * s.L2 * ca.cos(qt[1]) + k4
    return s.g * ca.vertcat(g1, g2, k3, k4)


# -- reduced, fast form --------------------------------------------------------------------
class ReducedTerms(NamedTuple):
    """Reduced dynamics at (q, dq): M qdd + velocity + gravity + Lm dq = tau."""

    mass: Any  # M(q), 2x2
    velocity: Any  # C(q, dq) dq, 2
    gravity: Any  # g(q), 2


def _rotate(c, s, cos_d, sin_d):
    """(cos(a + d), sin(a + d)) from cos a, sin a and the offset's cos, sin."""
    return c * cos_d - s * sin_d, s * cos_d + c * sin_d


def reduced_terms(q, dq, p) -> ReducedTerms:
    """M, C dq and g of the closed chain, without trigonometry of q3, q4 (fast form)."""
    s = unpack(p)
    geo = kin.loop_geometry(q, p)
    r = kin.passive_map(geo, p)
    dqp = ca.mtimes(r, dq)
    ap = kin.passive_bias(geo, p, dq, dqp)
    cd = [ca.cos(d) for d in (s.delta1, s.delta2, s.delta3, s.delta4)]
    sd = [ca.sin(d) for d in (s.delta1, s.delta2, s.delta3, s.delta4)]
    # relative angle q3 (q4) from the unit vectors: cos = e1.u3, sin = e1 x u3
    c3, s3 = _rotate(kin._dot(geo.e1, geo.u3), kin._cross(geo.e1, geo.u3), cd[2], sd[2])
    c4, s4 = _rotate(kin._dot(geo.e2, geo.u4), kin._cross(geo.e2, geo.u4), cd[3], sd[3])
    m11, m13, m33 = _chain_mass(s.m1, s.lc1, s.J1, s.m3, s.lc3, s.J3, s.L1, c3)
    m22, m24, m44 = _chain_mass(s.m2, s.lc2, s.J2, s.m4, s.lc4, s.J4, s.L2, c4)
    # tree velocity terms c' = C' dq'
    b3 = s.m3 * s.L1 * s.lc3 * s3
    b4 = s.m4 * s.L2 * s.lc4 * s4
    cv1 = -b3 * (2 * dq[0] * dqp[0] + dqp[0] ** 2)
    cv2 = -b4 * (2 * dq[1] * dqp[1] + dqp[1] ** 2)
    cv3 = b3 * dq[0] ** 2
    cv4 = b4 * dq[1] ** 2
    # tree gravity: absolute angles' cosines from the unit vectors
    cos1 = _rotate(geo.e1[0], geo.e1[1], cd[0], sd[0])[0]
    cos2 = _rotate(geo.e2[0], geo.e2[1], cd[1], sd[1])[0]
    k3 = s.m3 * s.lc3 * _rotate(geo.u3[0], geo.u3[1], cd[2], sd[2])[0]
    k4 = s.m4 * s.lc4 * _rotate(geo.u4[0], geo.u4[1], cd[3], sd[3])[0]
    gg1 = s.g * (s.m1 * s.lc1 * cos1 + s.m3 * s.L1 * geo.e1[0] + k3)
    gg2 = s.g * (s.m2 * s.lc2 * cos2 + s.m4 * s.L2 * geo.e2[0] + k4)
    gg3, gg4 = s.g * k3, s.g * k4
    # projection rho^T (.) with rho = [I; R]; M' is two decoupled 2x2 chains
    vel_a = ca.vertcat(m13 * ap[0] + cv1, m24 * ap[1] + cv2)
    vel_p = ca.vertcat(m33 * ap[0] + cv3, m44 * ap[1] + cv4)
    velocity = vel_a + ca.mtimes(r.T, vel_p)
    grav = ca.vertcat(gg1, gg2) + ca.mtimes(r.T, ca.vertcat(gg3, gg4))
    d_ap = ca.diag(ca.vertcat(m13, m24))
    d_pp = ca.diag(ca.vertcat(m33, m44))
    cross = ca.mtimes(d_ap, r)
    mass = ca.diag(ca.vertcat(m11, m22)) + cross + cross.T + ca.mtimes([r.T, d_pp, r])
    return ReducedTerms(mass, velocity, grav)


def mass_matrix(q, p):
    """M(q) (2x2, kg.m2), symmetric positive definite away from singularities."""
    return reduced_terms(q, ca.DM.zeros(2), p).mass


def velocity_terms(q, dq, p):
    """C(q, dq) dq (2, N.m): Coriolis, centripetal and the d(rho)/dt qdot terms."""
    return reduced_terms(q, dq, p).velocity


def gravity(q, p):
    """g(q) = dV(sigma(q))/dq (2, N.m)."""
    return reduced_terms(q, ca.DM.zeros(2), p).gravity


def solve_2x2(a, b):
    """a^-1 b for a 2x2 matrix a (Cramer's rule; cheap and SX/MX friendly)."""
    inv_det = 1 / (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0])
    return ca.vertcat(a[1, 1] * b[0] - a[0, 1] * b[1], a[0, 0] * b[1] - a[1, 0] * b[0]) * inv_det


def forward_dynamics(q, dq, tau, p):
    """qdd (rad/s2) under total joint torques tau (N.m) at A and B, with motor viscosity."""
    s = unpack(p)
    terms = reduced_terms(q, dq, p)
    damping = ca.vertcat(s.Lm1 * dq[0], s.Lm2 * dq[1])
    return solve_2x2(terms.mass, tau - damping - terms.velocity - terms.gravity)


def ode(x, u, p):
    """xdot = f(x, u, p), x = (q1, q2, dq1, dq2), u = (tau1, tau2, tau_d1, tau_d2)."""
    q, dq = x[0:2], x[2:4]
    tau = u[0:2] + u[2:4]
    return ca.vertcat(dq, forward_dynamics(q, dq, tau, p))


def potential_energy(q, p):
    """V(q) (J), zero when every centre of mass is on the x axis."""
    s = unpack(p)
    geo = kin.loop_geometry(q, p)
    y3 = s.L1 * geo.e1[1] + s.lc3 * _rotate(geo.u3[0], geo.u3[1], ca.cos(s.delta3), ca.sin(s.delta3))[1]
    y4 = s.L2 * geo.e2[1] + s.lc4 * _rotate(geo.u4[0], geo.u4[1], ca.cos(s.delta4), ca.sin(s.delta4))[1]
    return s.g * (
        s.m1 * s.lc1 * ca.sin(q[0] + s.delta1)
        + s.m2 * s.lc2 * ca.sin(q[1] + s.delta2)
        + s.m3 * y3
        + s.m4 * y4
    )


def energy(x, p):
    """(T, V) in J: kinetic 1/2 dq^T M dq and potential energy at state x."""
    q, dq = x[0:2], x[2:4]
    mass = mass_matrix(q, p)
    return 0.5 * ca.mtimes([dq.T, mass, dq]), potential_energy(q, p)


def coriolis_matrix(q, dq, p):
    """C(q, dq) (2x2) from the Christoffel symbols of M, so that Mdot - 2C is skew."""
    qs = ca.SX.sym("q", 2)
    dqs = ca.SX.sym("dq", 2)
    ps = ca.SX.sym("p", NP)
    mass = mass_matrix(qs, ps)
    dm = [ca.jacobian(mass[:, j], qs) for j in range(2)]  # dm[j][i, k] = dM_ij / dq_k
    rows = []
    for i in range(2):
        row = []
        for j in range(2):
            cij = 0
            for k in range(2):
                cij += 0.5 * (dm[j][i, k] + dm[k][i, j] - dm[k][j, i]) * dqs[k]
            row.append(cij)
        rows.append(ca.horzcat(*row))
    fn = ca.Function("fivebar_coriolis_matrix", [qs, dqs, ps], [ca.vertcat(*rows)])
    return fn(q, dq, p)
