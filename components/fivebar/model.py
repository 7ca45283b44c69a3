"""CasADi Functions of the five-bar plant, every one taking the full parameter vector p.

``model()`` returns a :class:`FiveBarModel`; p is the 29-vector in
``parameters.PARAMETER_NAMES`` order, q = (q1, q2) rad, dq rad/s, x = (q1, q2, dq1, dq2),
u = (tau1, tau2, tau_d1, tau_d2) N.m, h s. Attribute: Function name (inputs) -> outputs

    closure              fivebar_closure(q, p) -> qp            (q3, q4) rad
    forward_kinematics   fivebar_fk(q, p) -> xy                 end effector (x, y) m
    inverse_kinematics   fivebar_ik(xy, p) -> q                 working mode ``working``
    working_mode         fivebar_working_mode(q, p) -> w        (sign sin q3, sign sin q4)
    rho                  fivebar_rho(q, p) -> rho               4x2, d sigma / d q
    passive_rates        fivebar_passive_rates(q, dq, p) -> dqp (dq3, dq4) rad/s
    closure_jacobians    fivebar_closure_jacobians(q, p) -> (phi_a, phi_p)   2x2 each
    closure_conditioning fivebar_closure_conditioning(q, p) -> c
                         c = (sigma_min/sigma_max of phi_p, |sin(theta4 - theta3)|,
                              k/(L3+L4)^4 with k < 0 when the chain cannot close)
    mass_matrix          fivebar_mass_matrix(q, p) -> M          2x2 kg.m2
    coriolis_matrix      fivebar_coriolis_matrix(q, dq, p) -> C  2x2, Mdot - 2C skew
    gravity              fivebar_gravity(q, p) -> g              2 N.m
    tree_mass_matrix     fivebar_tree_mass_matrix(qt, p) -> Mt   4x4, q' = (q1..q4)
    ode                  fivebar_ode(x, u, p) -> xdot
    step                 fivebar_step(x, u, p, h) -> x_next      RK4, ``substeps`` internal
    energy               fivebar_energy(x, p) -> (T, V)          J
    status               fivebar_status(x, p) -> code            see validity.py

All are SX Functions (no work arrays; C code generation ready). The symbolic builders
behind them (functions of SX/MX expressions) live in :mod:`.kinematics`,
:mod:`.dynamics`, :mod:`.validity` and :mod:`.integrator`.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from . import dynamics as dyn
from . import kinematics as kin
from .integrator import DEFAULT_SUBSTEPS, rk4_function
from .parameters import NP
from .validity import Tolerances, status_code

__all__ = ["FiveBarModel", "model"]

_NX, _NU = 4, 4


@dataclass(frozen=True)
class FiveBarModel:
    """The plant's CasADi Functions (see the module docstring for signatures)."""

    closure: ca.Function
    forward_kinematics: ca.Function
    inverse_kinematics: ca.Function
    working_mode: ca.Function
    rho: ca.Function
    passive_rates: ca.Function
    closure_jacobians: ca.Function
    closure_conditioning: ca.Function
    mass_matrix: ca.Function
    coriolis_matrix: ca.Function
    gravity: ca.Function
    tree_mass_matrix: ca.Function
    ode: ca.Function
    step: ca.Function
    energy: ca.Function
    status: ca.Function
    substeps: int
    working: tuple[int, int]
    tolerances: Tolerances


def model(
    working: tuple[int, int] = kin.ELBOWS_OUT,
    substeps: int = DEFAULT_SUBSTEPS,
    tolerances: Tolerances = Tolerances(),
) -> FiveBarModel:
    """Build the plant's Functions. ``working`` = IK working mode (w1, w2), each +1 or -1."""
    if tuple(working) not in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        raise ValueError(f"working mode must be a pair of +1/-1, got {working!r}")
    q = ca.SX.sym("q", 2)
    dq = ca.SX.sym("dq", 2)
    qt = ca.SX.sym("qt", 4)
    xy = ca.SX.sym("xy", 2)
    x = ca.SX.sym("x", _NX)
    u = ca.SX.sym("u", _NU)
    p = ca.SX.sym("p", NP)

    def fn(name, ins, outs, in_names, out_names):
        return ca.Function(f"fivebar_{name}", ins, outs, in_names, out_names, {"cse": True})

    phi_a, phi_p = kin.closure_jacobians(q, p)
    kinetic, potential = dyn.energy(x, p)
    return FiveBarModel(
        closure=fn("closure", [q, p], [kin.closure_angles(q, p)], ["q", "p"], ["qp"]),
        forward_kinematics=fn("fk", [q, p], [kin.forward_kinematics(q, p)], ["q", "p"], ["xy"]),
        inverse_kinematics=fn(
            "ik", [xy, p], [kin.inverse_kinematics(xy, p, tuple(working))], ["xy", "p"], ["q"]
        ),
        working_mode=fn("working_mode", [q, p], [kin.working_mode(q, p)], ["q", "p"], ["w"]),
        rho=fn("rho", [q, p], [kin.rho(q, p)], ["q", "p"], ["rho"]),
        passive_rates=fn(
            "passive_rates", [q, dq, p], [kin.passive_rates(q, dq, p)], ["q", "dq", "p"], ["dqp"]
        ),
        closure_jacobians=fn(
            "closure_jacobians", [q, p], [phi_a, phi_p], ["q", "p"], ["phi_a", "phi_p"]
        ),
        closure_conditioning=fn(
            "closure_conditioning", [q, p], [kin.closure_conditioning(q, p)], ["q", "p"], ["c"]
        ),
        mass_matrix=fn("mass_matrix", [q, p], [dyn.mass_matrix(q, p)], ["q", "p"], ["M"]),
        coriolis_matrix=fn(
            "coriolis_matrix", [q, dq, p], [dyn.coriolis_matrix(q, dq, p)], ["q", "dq", "p"], ["C"]
        ),
        gravity=fn("gravity", [q, p], [dyn.gravity(q, p)], ["q", "p"], ["g"]),
        tree_mass_matrix=fn(
            "tree_mass_matrix", [qt, p], [dyn.tree_mass_matrix(qt, p)], ["qt", "p"], ["Mt"]
        ),
        ode=fn("ode", [x, u, p], [dyn.ode(x, u, p)], ["x", "u", "p"], ["xdot"]),
        step=rk4_function(dyn.ode, _NX, _NU, NP, substeps, "fivebar_step"),
        energy=fn("energy", [x, p], [kinetic, potential], ["x", "p"], ["T", "V"]),
        status=fn("status", [x, p], [status_code(x, p, tolerances)], ["x", "p"], ["code"]),
        substeps=substeps,
        working=tuple(working),
        tolerances=tolerances,
    )
