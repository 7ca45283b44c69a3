"""Kinematics of the five-bar linkage as CasADi expression builders (SX or MX).

Conventions (public interface): base A at (0, 0), base B at (L5, 0), gravity along -y;
q1, q2 counterclockwise from +x at A and at B; q3, q4 relative to links 1 and 2 (the
absolute angles of links 3 and 4 are theta3 = q1 + q3, theta4 = q2 + q4), wrapped to
(-pi, pi]; P1 = L1 e(q1) and P2 = (L5, 0) + L2 e(q2) the tips of links 1 and 2, E the end
effector, e(a) = (cos a, sin a).

Loop closure: E is where the circles (P1, L3) and (P2, L4) meet. With d = P2 - P1,

    E = P1 + [(L3^2 - L4^2 + |d|^2) d + mode sqrt(k) perp(d)] / (2 |d|^2),
    k = ((L3 + L4)^2 - |d|^2) (|d|^2 - (L3 - L4)^2)      (k >= 0: the chain closes)

perp(d) = (-d_y, d_x). Assembly mode +1 puts E left of the directed line P1 -> P2 (the
upper pose when P1 is left of P2); -1 the other side.

Closure constraint phi(q') = P1 + L3 e(theta3) - P2 - L4 e(theta4) = 0 with Jacobians
phi_a = d phi / d(q1, q2) and phi_p = d phi / d(q3, q4); phi_p is singular when links 3 and
4 are collinear (the type-II / closure singularity). rho = d sigma / d q = [I; R] with
R = -phi_p^-1 phi_a, and the acceleration of the passive joints is R qdd + a_p with
a_p = -phi_p^-1 gamma, gamma = d(phi_q')/dt q' (the d(rho)/dt qdot term).

Inverse kinematics, working mode (w1, w2), w_i = sign(sin q_{i+2}) in {+1, -1}:
q1 = atan2(y, x) - w1 alpha1, q2 = atan2(y, x - L5) - w2 alpha2, alpha_i from the cosine
law. w1 = -1 puts P1 left of the line A -> E, w2 = +1 puts P2 right of B -> E:
(-1, +1) is the "elbows out" mode :data:`ELBOWS_OUT`, the default pose's mode.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import casadi as ca

from .parameters import unpack

__all__ = [
    "ELBOWS_OUT",
    "LoopGeometry",
    "loop_geometry",
    "closure_angles",
    "forward_kinematics",
    "inverse_kinematics",
    "working_mode",
    "closure_jacobians",
    "solve_passive",
    "passive_map",
    "rho",
    "passive_rates",
    "passive_bias_acceleration",
    "passive_bias",
    "closure_conditioning",
    "closure_discriminant",
]

ELBOWS_OUT: tuple[int, int] = (-1, 1)


def _e(a):
    return ca.vertcat(ca.cos(a), ca.sin(a))


def _perp(v):
    return ca.vertcat(-v[1], v[0])


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1]


class LoopGeometry(NamedTuple):
    """Points and unit vectors of the closed chain at motor angles q (all 2x1)."""

    e1: Any  # direction of link 1
    e2: Any  # direction of link 2
    tip1: Any  # P1, tip of link 1 (m)
    tip2: Any  # P2, tip of link 2 (m)
    end_effector: Any  # E (m)
    u3: Any  # direction of link 3, e(theta3)
    u4: Any  # direction of link 4, e(theta4)
    discriminant: Any  # k (m^4), >= 0 when the chain closes


def closure_discriminant(q, p):
    """k = ((L3 + L4)^2 - |P2 - P1|^2)(|P2 - P1|^2 - (L3 - L4)^2) in m^4; k < 0: cannot close."""
    s = unpack(p)
    tip1 = s.L1 * _e(q[0])
    tip2 = ca.vertcat(s.L5, 0) + s.L2 * _e(q[1])
    d = tip2 - tip1
    d2 = _dot(d, d)
    return ((s.L3 + s.L4) ** 2 - d2) * (d2 - (s.L3 - s.L4) ** 2)


def loop_geometry(q, p) -> LoopGeometry:
    """Closed-form loop closure in assembly mode p.mode (see the module docstring)."""
    s = unpack(p)
    e1, e2 = _e(q[0]), _e(q[1])
    tip1 = s.L1 * e1
    tip2 = ca.vertcat(s.L5, 0) + s.L2 * e2
    d = tip2 - tip1
    d2 = _dot(d, d)
    k = ((s.L3 + s.L4) ** 2 - d2) * (d2 - (s.L3 - s.L4) ** 2)
    # one division per evaluation; 1/L3, 1/L4 depend on p only (shared across RK stages)
    v3 = ((s.L3**2 - s.L4**2 + d2) * d + s.mode * ca.sqrt(k) * _perp(d)) * (0.5 / d2)
    end = tip1 + v3
    u3 = v3 * (1 / s.L3)
    u4 = (end - tip2) * (1 / s.L4)
    return LoopGeometry(e1, e2, tip1, tip2, end, u3, u4, k)


def closure_angles(q, p):
    """sigma's passive part: (q3, q4) in rad, relative to links 1 and 2, in (-pi, pi]."""
    geo = loop_geometry(q, p)
    q3 = ca.atan2(_cross(geo.e1, geo.u3), _dot(geo.e1, geo.u3))
    q4 = ca.atan2(_cross(geo.e2, geo.u4), _dot(geo.e2, geo.u4))
    return ca.vertcat(q3, q4)


def forward_kinematics(q, p):
    """End-effector position (x, y) in m."""
    return loop_geometry(q, p).end_effector


def inverse_kinematics(xy, p, working=ELBOWS_OUT):
    """Motor angles (q1, q2) in rad placing the end effector at ``xy``.

    ``working`` = (w1, w2), numbers or CasADi expressions in {+1, -1}; see the module
    docstring. Smooth inside the workspace; it is undefined (NaN) where |E - A| or
    |E - B| is out of the reach of links 1 + 3 or 2 + 4.
    """
    s = unpack(p)
    w1, w2 = working
    x, y = xy[0], xy[1]
    r1sq = x**2 + y**2
    r2sq = (x - s.L5) ** 2 + y**2
    # cosine law: |P_i - base|^2 = L_i^2, |E - P_i|^2 = L_{i+2}^2
    c1 = (s.L1**2 + r1sq - s.L3**2) / (2 * s.L1 * ca.sqrt(r1sq))
    c2 = (s.L2**2 + r2sq - s.L4**2) / (2 * s.L2 * ca.sqrt(r2sq))
    alpha1 = ca.atan2(ca.sqrt(1 - c1**2), c1)
    alpha2 = ca.atan2(ca.sqrt(1 - c2**2), c2)
    q1 = ca.atan2(y, x) - w1 * alpha1
    q2 = ca.atan2(y, x - s.L5) - w2 * alpha2
    return ca.vertcat(q1, q2)


def working_mode(q, p):
    """(w1, w2) = (sign sin q3, sign sin q4) of the pose q: the IK branch that returns q."""
    qp = closure_angles(q, p)
    return ca.vertcat(ca.sign(ca.sin(qp[0])), ca.sign(ca.sin(qp[1])))


def closure_jacobians(q, p):
    """(phi_a, phi_p): 2x2 Jacobians of the loop constraint w.r.t. (q1, q2) and (q3, q4)."""
    s = unpack(p)
    geo = loop_geometry(q, p)
    col3 = s.L3 * _perp(geo.u3)
    col4 = -s.L4 * _perp(geo.u4)
    phi_a = ca.horzcat(s.L1 * _perp(geo.e1) + col3, -s.L2 * _perp(geo.e2) + col4)
    phi_p = ca.horzcat(col3, col4)
    return phi_a, phi_p


def solve_passive(geo: LoopGeometry, p, r):
    """z with phi_p z = r (r a 2-vector), by projection on u4 and u3 (no matrix inverse).

    phi_p = [L3 perp(u3), -L4 perp(u4)]; dotting with u4 and u3 decouples the two rows.
    Singular (division by zero) when links 3 and 4 are collinear.
    """
    s = unpack(p)
    inv_sin34 = 1 / _cross(geo.u3, geo.u4)  # 1 / sin(theta4 - theta3), shared by all solves
    return ca.vertcat(_dot(r, geo.u4) * (inv_sin34 * (1 / s.L3)),
                      _dot(r, geo.u3) * (inv_sin34 * (1 / s.L4)))


def passive_map(geo: LoopGeometry, p):
    """R = d(q3, q4)/d(q1, q2) = -phi_p^-1 phi_a (2x2), from the geometry."""
    s = unpack(p)
    col1 = s.L1 * _perp(geo.e1) + s.L3 * _perp(geo.u3)
    col2 = -s.L2 * _perp(geo.e2) - s.L4 * _perp(geo.u4)
    return -ca.horzcat(solve_passive(geo, p, col1), solve_passive(geo, p, col2))


def rho(q, p):
    """rho = d sigma / d q (4x2) with sigma(q) = (q1, q2, q3(q), q4(q))."""
    return ca.vertcat(ca.DM.eye(2), passive_map(loop_geometry(q, p), p))


def passive_rates(q, dq, p):
    """(dq3, dq4) in rad/s from the differentiated loop constraint."""
    geo = loop_geometry(q, p)
    return ca.mtimes(passive_map(geo, p), dq)


def passive_bias(geo: LoopGeometry, p, dq, dqp):
    """a_p (rad/s2) from the geometry, motor rates dq and passive rates dqp."""
    s = unpack(p)
    w3 = dq[0] + dqp[0]
    w4 = dq[1] + dqp[1]
    gamma = (
        -s.L1 * dq[0] ** 2 * geo.e1
        - s.L3 * w3**2 * geo.u3
        + s.L2 * dq[1] ** 2 * geo.e2
        + s.L4 * w4**2 * geo.u4
    )
    return -solve_passive(geo, p, gamma)


def passive_bias_acceleration(q, dq, p):
    """a_p = d(rho)/dt qdot, passive rows (rad/s2): qdd_p = R qdd + a_p."""
    geo = loop_geometry(q, p)
    dqp = ca.mtimes(passive_map(geo, p), dq)
    return passive_bias(geo, p, dq, dqp)


def closure_conditioning(q, p):
    """Conditioning of the closure Jacobian phi_p at q, three measures (dimensionless).

    (inverse_condition, transmission_sine, k_normalised):
    inverse_condition = sigma_min / sigma_max of phi_p (0 at the singularity, 1 best);
    transmission_sine = |sin(theta4 - theta3)| (links 3, 4 collinear at 0);
    k_normalised = k / (L3 + L4)^4 (negative: the chain cannot close).
    """
    s = unpack(p)
    geo = loop_geometry(q, p)
    sin34 = ca.fabs(_cross(geo.u3, geo.u4))
    frob2 = s.L3**2 + s.L4**2
    det = s.L3 * s.L4 * sin34
    smax2 = (frob2 + ca.sqrt(ca.fmax(frob2**2 - 4 * det**2, 0))) / 2
    return ca.vertcat(det / smax2, sin34, geo.discriminant / (s.L3 + s.L4) ** 4)
