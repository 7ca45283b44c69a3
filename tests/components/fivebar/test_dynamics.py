"""Dynamics: projected form vs the Lagrangian by Hessians, M SPD, Mdot - 2C skew, energy,
and the paper's printed M' entries shown to differ from the derivation."""

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cosim.components import fivebar as fb
from cosim.components.fivebar import dynamics as dyn
from cosim.components.fivebar import lagrangian as lag

MODEL = fb.model()
# a deliberately lopsided plant: every length, mass, offset different
LOPSIDED = fb.FiveBarParameters(
    L1=0.12, L2=0.135, L3=0.14, L4=0.125, L5=0.1, m1=0.05, m2=0.07, m3=0.06, m4=0.08,
    lc1=0.05, lc2=0.07, lc3=0.06, lc4=0.045, J1=9e-5, J2=1.1e-4, J3=8e-5, J4=1.3e-4,
    delta1=0.3, delta2=-0.2, delta3=0.5, delta4=-0.4, Lm1=0.7, Lm2=1.3, q1_0=1.9, q2_0=1.2,
)


def _sym():
    return ca.SX.sym("x", 4), ca.SX.sym("u", 4), ca.SX.sym("p", fb.NP)


def _valid_states(pv, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        x = np.concatenate([rng.uniform(-np.pi, np.pi, 2), rng.uniform(-6, 6, 2)])
        if int(MODEL.status(x, pv)) == 0:
            out.append(x)
    return np.array(out)


@pytest.mark.parametrize("params", [fb.FiveBarParameters(), fb.FiveBarParameters.paper_delta(),
                                    LOPSIDED, LOPSIDED.replace(mode=-1)], ids=["rod", "paper", "lopsided", "lopsided-1"])
def test_projected_form_equals_lagrangian_by_hessians(params):
    x, u, p = _sym()
    q, dq = x[0:2], x[2:4]
    fast = ca.Function("fast", [x, u, p], [*dyn.reduced_terms(q, dq, p), dyn.ode(x, u, p)])
    ref = ca.Function("ref", [x, u, p], [*lag.lagrangian_terms(q, dq, p), lag.lagrangian_ode(x, u, p)])
    pv = params.vector()
    rng = np.random.default_rng(7)
    for xv in _valid_states(pv, 40, seed=11):
        uv = rng.uniform(-0.2, 0.2, 4)
        a = [np.array(v) for v in fast(xv, uv, pv)]
        b = [np.array(v) for v in ref(xv, uv, pv)]
        for got, want in zip(a, b):
            scale = max(np.max(np.abs(want)), 1e-12)
            assert np.max(np.abs(got - want)) <= 1e-10 * scale


def test_gravity_is_the_gradient_of_the_potential_energy():
    q, p = ca.SX.sym("q", 2), ca.SX.sym("p", fb.NP)
    grad = ca.Function("gv", [q, p], [ca.gradient(dyn.potential_energy(q, p), q)])
    pv = LOPSIDED.vector()
    for xv in _valid_states(pv, 20, seed=5):
        assert np.allclose(np.array(MODEL.gravity(xv[:2], pv)), np.array(grad(xv[:2], pv)),
                           rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("mode", [1, -1])
def test_mass_matrix_symmetric_positive_definite_over_the_workspace(mode):
    pv = fb.FiveBarParameters(mode=mode).vector()
    q1, q2 = np.meshgrid(np.linspace(-np.pi, np.pi, 61), np.linspace(-np.pi, np.pi, 61))
    qs = np.vstack([q1.ravel(), q2.ravel()])
    status = np.array(MODEL.status.map(qs.shape[1])(np.vstack([qs, 0 * qs]), pv)).ravel()
    qs = qs[:, status == 0]
    assert qs.shape[1] > 1000
    mass = np.array(MODEL.mass_matrix.map(qs.shape[1])(qs, pv)).reshape(2, -1, 2)  # (row, point, col)
    worst = np.inf
    for k in range(qs.shape[1]):
        mk = mass[:, k, :]
        assert abs(mk[0, 1] - mk[1, 0]) <= 1e-15 * abs(mk).max()
        worst = min(worst, np.linalg.eigvalsh(mk)[0])
    assert worst > 0


def test_mdot_minus_2c_is_skew_and_c_dq_is_the_velocity_term_along_a_trajectory():
    x, u, p = _sym()
    q, dq = x[0:2], x[2:4]
    mass = dyn.mass_matrix(q, p)
    mdot = ca.reshape(ca.jtimes(ca.vec(mass), q, dq), 2, 2)
    c = dyn.coriolis_matrix(q, dq, p)
    check = ca.Function("chk", [x, p], [mdot - 2 * c, ca.mtimes(c, dq) - dyn.velocity_terms(q, dq, p)])
    params = LOPSIDED
    pv = params.vector()
    xk = np.array([params.q1_0, params.q2_0, 2.0, -3.0])
    worst_skew = worst_vel = 0.0
    for k in range(400):  # 0.4 s at 1 ms under a torque: a genuine trajectory
        n, r = (np.array(v) for v in check(xk, pv))
        scale = np.abs(np.array(MODEL.mass_matrix(xk[:2], pv))).max() * np.abs(xk[2:]).max()
        worst_skew = max(worst_skew, np.abs(n + n.T).max() / scale)
        worst_vel = max(worst_vel, np.abs(r).max() / scale)
        xk = np.array(MODEL.step(xk, [0.05 * np.sin(10 * k * 1e-3), 0.04, 0, 0], pv, 1e-3)).ravel()
        assert int(MODEL.status(xk, pv)) == 0
    assert worst_skew < 1e-12
    assert worst_vel < 1e-12


def test_power_balance_de_dt_equals_input_minus_damping_power():
    x, u, p = _sym()
    kinetic, potential = dyn.energy(x, p)
    xdot = dyn.ode(x, u, p)
    de_dt = ca.jtimes(kinetic + potential, x, xdot)
    s = fb.unpack(p)
    power = (u[0] + u[2]) * x[2] + (u[1] + u[3]) * x[3] - s.Lm1 * x[2] ** 2 - s.Lm2 * x[3] ** 2
    f = ca.Function("pb", [x, u, p], [de_dt, power])
    pv = LOPSIDED.vector()
    rng = np.random.default_rng(2)
    for xv in _valid_states(pv, 30, seed=9):
        a, b = (float(v) for v in f(xv, rng.uniform(-0.3, 0.3, 4), pv))
        assert abs(a - b) <= 1e-11 * max(abs(b), 1e-3)


def test_energy_drift_below_1e8_over_2s_without_damping_or_torque():
    # hanging assembly (mode -1) swinging hard about its stable equilibrium, gravity on
    params = fb.FiveBarParameters(Lm1=0.0, Lm2=0.0, mode=-1, q1_0=-1.44, q2_0=-1.70,
                                  dq1_0=3.0, dq2_0=-2.0)
    pv = params.vector()

    def rhs(t, xv):
        return np.array(MODEL.ode(xv, [0, 0, 0, 0], pv)).ravel()

    x0 = [params.q1_0, params.q2_0, params.dq1_0, params.dq2_0]
    sol = solve_ivp(rhs, (0, 2), x0, method="DOP853", rtol=1e-13, atol=1e-14,
                    t_eval=np.linspace(0, 2, 401))
    assert sol.success
    energies = np.vstack([np.array(e).ravel() for e in MODEL.energy.map(sol.y.shape[1])(sol.y, pv)])  # rows T, V
    total = energies.sum(axis=0)
    # relative to the kinetic energy swing (stricter than E(0), whose zero is arbitrary)
    drift = np.abs(total - total[0]).max() / energies[0].max()
    assert np.ptp(energies[0]) > 0.5 * energies[0].max()  # energy really is exchanged
    assert drift < 1e-8, drift


def _paper_printed(qt, params):
    """The paper's printed m'11, m'22, m'24, m'13, m'33, m'44 and g'1 (tau_i read as lc_i)."""
    s = params
    c3, c4 = np.cos(qt[2] + s.delta3), np.cos(qt[3] + s.delta4)
    return {
        "m11": s.m1 * s.lc1**2 + s.m3 * (s.L1**2 + s.lc3**2 + s.L1 * s.lc3 * c3) + s.J1 + s.J3,
        "m13": s.m3 * (s.lc3**2 + s.L1 * s.lc3 * c3) + s.J3,
        "m22": s.m2 * s.lc2**2 + s.m4 * (s.lc2**2 + s.lc4**2 + s.L2 * s.lc4 * c4) + s.J2 + s.J4,
        "m24": s.m4 * (s.lc3**2 + s.L2 * s.lc4 * c4) + s.J4,
        "m33": s.m3 * s.lc3**2 + s.J3,
        "m44": s.m4 * s.lc4**2 + s.J4,
        "g1": s.g * ((s.m1 * s.lc1 + s.m3 * s.L1) * np.cos(qt[0] + s.delta1)
                     + s.m3 * s.lc3 * np.cos(qt[0] + qt[2] + s.delta3)),
    }


def test_paper_printed_m11_m22_m24_g1_differ_from_the_derivation():
    params = LOPSIDED
    pv = params.vector()
    qt = np.array([0.7, 2.1, -0.9, 1.3])
    hess = np.array(lag.tree_mass_matrix_hessian(qt, pv))  # from T' by Hessian
    derived = np.array(MODEL.tree_mass_matrix(qt, pv))
    assert np.allclose(derived, hess, rtol=1e-14, atol=1e-18)
    printed = _paper_printed(qt, params)
    s = params
    c3, c4 = np.cos(qt[2] + s.delta3), np.cos(qt[3] + s.delta4)
    # entries the paper prints right agree with the Hessian
    for key, (i, j) in {"m13": (0, 2), "m33": (2, 2), "m44": (3, 3)}.items():
        assert printed[key] == pytest.approx(hess[i, j], rel=1e-13)
    # m'11: missing factor 2 on the cross term
    assert hess[0, 0] - printed["m11"] == pytest.approx(s.m3 * s.L1 * s.lc3 * c3, rel=1e-12)
    # m'22: lc2^2 (printed tau2^2) where L2^2 belongs, and the missing 2
    assert hess[1, 1] - printed["m22"] == pytest.approx(
        s.m4 * (s.L2**2 - s.lc2**2 + s.L2 * s.lc4 * c4), rel=1e-12)
    # m'24: lc3^2 (printed tau3^2) where lc4^2 belongs
    assert hess[1, 3] - printed["m24"] == pytest.approx(s.m4 * (s.lc4**2 - s.lc3**2), rel=1e-12)
    # g'1: the offset delta1 wrongly applied to the m3 L1 term
    g_tree = np.array(ca.Function("g", [], [dyn.tree_gravity(ca.DM(qt), ca.DM(pv))])()["o0"]).ravel()
    assert g_tree[0] - printed["g1"] == pytest.approx(
        s.g * s.m3 * s.L1 * (np.cos(qt[0]) - np.cos(qt[0] + s.delta1)), rel=1e-12)
    for diff in (hess[0, 0] - printed["m11"], hess[1, 1] - printed["m22"], hess[1, 3] - printed["m24"]):
        assert abs(diff) > 1e-3 * abs(hess).max()  # visibly different, not rounding
