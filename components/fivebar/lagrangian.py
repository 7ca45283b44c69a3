"""The straightforward Lagrangian derivation of the five-bar dynamics (reference form).

From first principles: centre-of-mass positions of the four links in the open tree
q' = (q1, q2, q3, q4), T' = sum 1/2 m_i |d r_ci/dt|^2 + 1/2 J_i w_i^2, V' = g sum m_i y_ci.
Reduced by substituting the closed-form closure q' = sigma(q) (atan2 of the loop
geometry), so T(q, dq) = T'(sigma(q), rho(q) dq) with rho = jacobian(sigma, q) by AD, and
Lagrange's equations are formed with CasADi Hessians:

    M = d2T/d dq2,   M qdd + (d2T/d dq dq) dq - dT/dq + dV/dq + Lm dq = tau

This costs several times the projected form of :mod:`.dynamics` (measured by
``bench/bench_plant_step.py``); it exists to check it (tests) and to be benchmarked.
"""

from __future__ import annotations

import casadi as ca

from . import kinematics as kin
from .dynamics import solve_2x2
from .parameters import NP, unpack

__all__ = [
    "centre_of_mass_positions",
    "tree_kinetic_energy",
    "tree_potential_energy",
    "tree_mass_matrix_hessian",
    "lagrangian_terms",
    "lagrangian_ode",
]


def _e(a):
    return ca.vertcat(ca.cos(a), ca.sin(a))


def centre_of_mass_positions(qt, p):
    """[r_c1, r_c2, r_c3, r_c4] (each 2x1, m) in the open tree q'."""
    s = unpack(p)
    base_b = ca.vertcat(s.L5, 0)
    r1 = s.lc1 * _e(qt[0] + s.delta1)
    r2 = base_b + s.lc2 * _e(qt[1] + s.delta2)
    r3 = s.L1 * _e(qt[0]) + s.lc3 * _e(qt[0] + qt[2] + s.delta3)
    r4 = base_b + s.L2 * _e(qt[1]) + s.lc4 * _e(qt[1] + qt[3] + s.delta4)
    return [r1, r2, r3, r4]


def tree_kinetic_energy(qt, dqt, p):
    """T'(q', dq') in J; q' must be a symbol (velocities by AD of the positions)."""
    s = unpack(p)
    masses = (s.m1, s.m2, s.m3, s.m4)
    inertias = (s.J1, s.J2, s.J3, s.J4)
    rates = (dqt[0], dqt[1], dqt[0] + dqt[2], dqt[1] + dqt[3])
    total = 0
    for r, m, j, w in zip(centre_of_mass_positions(qt, p), masses, inertias, rates):
        v = ca.jtimes(r, qt, dqt)
        total += 0.5 * m * ca.dot(v, v) + 0.5 * j * w**2
    return total


def tree_potential_energy(qt, p):
    """V'(q') in J (gravity along -y)."""
    s = unpack(p)
    masses = (s.m1, s.m2, s.m3, s.m4)
    return s.g * sum(m * r[1] for m, r in zip(masses, centre_of_mass_positions(qt, p)))


def tree_mass_matrix_hessian(qt, p):
    """M'(q') = d2T'/d dq'2, by CasADi Hessian (the reference for the printed M')."""
    qs = ca.SX.sym("qt", 4)
    dqs = ca.SX.sym("dqt", 4)
    ps = ca.SX.sym("p", NP)
    hess, _ = ca.hessian(tree_kinetic_energy(qs, dqs, ps), dqs)
    return ca.Function("fivebar_tree_mass_hessian", [qs, ps], [hess])(qt, p)


def _reduced_energies(qs, dqs, ps):
    sigma = ca.vertcat(qs, kin.closure_angles(qs, ps))
    rho = ca.jacobian(sigma, qs)
    dqt = ca.mtimes(rho, dqs)
    # T'(sigma(q), rho dq): build T' on fresh tree symbols, then substitute
    qt = ca.SX.sym("qt", 4)
    vt = ca.SX.sym("vt", 4)
    tree_t = ca.Function("t_tree", [qt, vt, ps], [tree_kinetic_energy(qt, vt, ps)])
    tree_v = ca.Function("v_tree", [qt, ps], [tree_potential_energy(qt, ps)])
    return tree_t(sigma, dqt, ps), tree_v(sigma, ps)


def lagrangian_terms(q, dq, p):
    """(M, C dq, g) of the reduced Lagrangian, by Hessians and gradients of T and V."""
    qs = ca.SX.sym("q", 2)
    dqs = ca.SX.sym("dq", 2)
    ps = ca.SX.sym("p", NP)
    t_red, v_red = _reduced_energies(qs, dqs, ps)
    mass, grad_dq = ca.hessian(t_red, dqs)
    velocity = ca.mtimes(ca.jacobian(grad_dq, qs), dqs) - ca.gradient(t_red, qs)
    grav = ca.gradient(v_red, qs)
    fn = ca.Function("fivebar_lagrangian_terms", [qs, dqs, ps], [mass, velocity, grav])
    return fn(q, dq, p)


def lagrangian_ode(x, u, p):
    """xdot from the reduced Lagrangian; same signature and meaning as dynamics.ode."""
    s = unpack(p)
    q, dq = x[0:2], x[2:4]
    mass, velocity, grav = lagrangian_terms(q, dq, p)
    tau = u[0:2] + u[2:4] - ca.vertcat(s.Lm1 * dq[0], s.Lm2 * dq[1])
    return ca.vertcat(dq, solve_2x2(mass, tau - velocity - grav))
