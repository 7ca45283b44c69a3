"""The plant FMU (fmus/fivebar.fmu) against the in-process CasADi plant: Co-Simulation
to 1e-12, Model Exchange with CVode, CasADi's DaeBuilder import, directional derivatives,
FMU state, and failures of the closed chain reported at initialization."""

import math

import casadi as ca
import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from cosim.component import substep_times

pytestmark = pytest.mark.needs_cc

OUTPUTS = ["q1", "q2", "q3", "q4", "dq1", "dq2", "x", "y"]
# set through the FMU: a horizontal robot (g = 0) started off the default pose, moving
START = {"g": 0.0, "q1_0": 1.75, "dq1_0": 0.2, "dq2_0": -0.1, "Lm1": 1.2}


def _torques(t):
    return [0.02 * math.sin(2 * t), 0.01 * math.cos(3 * t), 0.003, -0.002]


@pytest.fixture(scope="module")
def plant():
    from cosim.components import load

    return load("fivebar")


def _parameters(plant, start):
    p = plant.default_parameters()
    names = plant.names("parameters")
    for k, v in start.items():
        p[names.index(k)] = v
    return p


def _init(fmu, vr, start):
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for name, value in start.items():
        if name == "mode":
            fmu.setInteger([vr[name]], [int(value)])
        else:
            fmu.setReal([vr[name]], [value])
    fmu.exitInitializationMode()


def test_plant_fmu_validates_and_keeps_the_public_names(fivebar_fmu):
    assert validate_fmu(str(fivebar_fmu)) == []
    md = read_model_description(str(fivebar_fmu))
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "fivebar"
    by = {v.causality: [] for v in md.modelVariables}
    for v in md.modelVariables:
        by[v.causality].append(v.name)
    assert by["input"] == ["tau1", "tau2", "tau_d1", "tau_d2"]
    assert by["output"] == OUTPUTS
    for name in ("L1", "L5", "m4", "lc3", "J2", "delta4", "Lm1", "Lm2", "g", "mode",
                 "q1_0", "q2_0", "dq1_0", "dq2_0"):
        assert name in by["parameter"]
    assert [d.variable.derivative.name for d in md.derivatives] == ["q1", "q2", "dq1", "dq2"]


def test_co_simulation_reproduces_the_in_process_step(open_fmu, fivebar_fmu, plant):
    fmu, _, vr = open_fmu(fivebar_fmu)
    _init(fmu, vr, START)
    p = _parameters(plant, START)
    h, n = 1e-3, 10000  # 10 s
    u_vr = [vr[k] for k in ("tau1", "tau2", "tau_d1", "tau_d2")]
    y_vr = [vr[k] for k in OUTPUTS]
    got = np.empty((n, 8))
    ref = np.empty((n, 8))
    x = plant.initial_state(p)
    for k in range(n):
        t, u = k * h, _torques(k * h)
        fmu.setReal(u_vr, u)
        fmu.doStep(t, h)
        got[k] = fmu.getReal(y_vr)
        for ts, hs in substep_times(t, h, plant.max_step):
            x = plant.step(ts, x, u, p, hs)
        ref[k] = np.array(plant.output(t + h, x, u, p)).ravel()
    err = np.max(np.abs(got - ref))
    assert err <= 1e-12, err
    assert np.ptp(ref[:, 0]) > 0.01  # the robot moved


def test_model_exchange_with_cvode_matches_co_simulation(fivebar_fmu):
    held = {**START, "tau1": 0.03, "tau2": 0.01}  # constant torques: dq -> tau / Lm
    opts = dict(stop_time=3.0, output_interval=0.01, start_values=held,
                output=["q1", "q2", "dq1", "dq2"])
    cs = simulate_fmu(str(fivebar_fmu), fmi_type="CoSimulation", step_size=1e-3, **opts)
    me = simulate_fmu(str(fivebar_fmu), fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=1e-10, **opts)
    assert len(cs) == len(me) == 301
    for name in ("q1", "q2", "dq1", "dq2"):
        assert np.max(np.abs(cs[name] - me[name])) < 1e-6, name
    assert np.ptp(cs["q1"]) > 0.05


def _casadi_jacobian(plant, t, x, u, p):
    xs, us = ca.SX.sym("x", 4), ca.SX.sym("u", 4)
    f = ca.vertcat(plant.output(t, xs, us, p), plant.derivative(t, xs, us, p))
    return np.array(ca.Function("J", [xs, us], [ca.jacobian(f, ca.vertcat(xs, us))])(x, u))


def test_directional_derivatives_equal_casadi_jacobians(open_fmu, fivebar_fmu, plant):
    fmu, _, vr = open_fmu(fivebar_fmu)
    _init(fmu, vr, START)
    u = _torques(0.0)
    fmu.setReal([vr[k] for k in ("tau1", "tau2", "tau_d1", "tau_d2")], u)
    for k in range(100):
        fmu.doStep(k * 1e-3, 1e-3)
    x = fmu.getReal([vr[k] for k in ("q1", "q2", "dq1", "dq2")])
    expected = _casadi_jacobian(plant, 0.1, x, u, _parameters(plant, START))
    unknowns = [vr[k] for k in OUTPUTS] + [vr[f"der({k})"] for k in ("q1", "q2", "dq1", "dq2")]
    knowns = ["q1", "q2", "dq1", "dq2", "tau1", "tau2", "tau_d1", "tau_d2"]
    got = np.column_stack([fmu.getDirectionalDerivative(unknowns, [vr[k]], [1.0])
                           for k in knowns])
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_casadi_daebuilder_imports_the_fmu_with_the_same_jacobian(tmp_path, fivebar_fmu, plant):
    folder = extract(str(fivebar_fmu), str(tmp_path / "unzipped"))
    dae = ca.DaeBuilder("fivebar", str(folder), {})
    assert dae.x() == ["q1", "q2", "dq1", "dq2"]
    assert dae.u() == ["tau1", "tau2", "tau_d1", "tau_d2"]
    f = dae.create("f", ["x", "u"], ["ode", "y"])
    x, u = [1.8, 1.35, 0.1, -0.2], [0.01, 0.02, 0.0, 0.003]
    jac = f.jacobian()(x, u, 0, 0)  # jac_ode_x, jac_ode_u, jac_y_x, jac_y_u
    expected = _casadi_jacobian(plant, 0.0, x, u, plant.default_parameters())
    ode = np.hstack([np.array(jac[0]), np.array(jac[1])])
    out = np.hstack([np.array(jac[2]), np.array(jac[3])])
    np.testing.assert_allclose(np.vstack([out, ode]), expected, rtol=1e-12, atol=1e-12)
    ode_val, _ = f(x, u)
    np.testing.assert_allclose(np.array(ode_val).ravel(),
                               np.array(plant.derivative(0, x, u, plant.default_parameters())).ravel(),
                               rtol=1e-14)


def test_fmu_state_round_trip_reproduces_the_trajectory_exactly(open_fmu, fivebar_fmu):
    fmu, _, vr = open_fmu(fivebar_fmu)
    _init(fmu, vr, START)
    u_vr = [vr[k] for k in ("tau1", "tau2", "tau_d1", "tau_d2")]
    y_vr = [vr[k] for k in OUTPUTS]

    def run(k0, k1):
        rows = []
        for k in range(k0, k1):
            fmu.setReal(u_vr, _torques(k * 1e-3))
            fmu.doStep(k * 1e-3, 1e-3)
            rows.append(fmu.getReal(y_vr))
        return rows

    run(0, 500)
    state = fmu.getFMUstate()
    first = run(500, 1500)
    fmu.setFMUstate(state)
    assert run(500, 1500) == first
    fmu.setFMUstate(fmu.deSerializeFMUstate(fmu.serializeFMUstate(state)))
    assert run(500, 1500) == first


@pytest.mark.parametrize("start, reason", [
    ({"L3": 0.02, "L4": 0.02}, "loop cannot close"),
    ({"mode": 0}, "invalid assembly mode"),
])
def test_parameters_that_break_the_chain_fail_at_initialization(open_fmu, fivebar_fmu,
                                                                start, reason):
    fmu, log, vr = open_fmu(fivebar_fmu)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    _init_values = dict(start)
    for name, value in _init_values.items():
        if name == "mode":
            fmu.setInteger([vr[name]], [value])
        else:
            fmu.setReal([vr[name]], [value])
    with pytest.raises(FMICallException):
        fmu.exitInitializationMode()
    assert log[-1][0] == 3 and reason in log[-1][1], log[-1]
    assert "initialization at t=0" in log[-1][1]
    # the host goes on: the same instance resets and runs with valid parameters
    fmu.reset()
    _init(fmu, vr, START)
    fmu.doStep(0.0, 1e-3)
    assert np.isfinite(fmu.getReal([vr["x"], vr["y"]])).all()


def test_after_leaving_its_workspace_the_fmu_holds_refuses_and_resets(open_fmu, fivebar_fmu, plant):
    """No torque under gravity: the arm falls into the stretched pose (about 0.7 s from
    this start) and the step is refused. The FMU then holds the state at the start of the
    failed step (the in-process plant's, exactly), hands out no NaN, refuses to step
    again, and fmi2Reset brings it back."""
    start = {"q1_0": 1.9, "q2_0": 1.2}
    fmu, log, vr = open_fmu(fivebar_fmu)
    _init(fmu, vr, start)
    p = _parameters(plant, start)
    x = plant.initial_state(p)
    h, k, u = 1e-3, 0, [0.0, 0.0, 0.0, 0.0]
    y_vr = [vr[n] for n in OUTPUTS]
    with pytest.raises(FMICallException):
        while k < 5000:
            fmu.doStep(k * h, h)
            for ts, hs in substep_times(k * h, h, plant.max_step):
                x = plant.step(ts, x, u, p, hs)
            k += 1
    assert 100 < k < 5000, k  # failed mid-run, at step k
    assert "step" in log[-1][1] and ("singular" in log[-1][1] or "close" in log[-1][1]), log[-1]
    held = np.array(fmu.getReal(y_vr))
    expected = np.array(plant.output(k * h, x, u, p)).ravel()
    assert np.all(np.isfinite(held)) and np.array_equal(held, expected)
    with pytest.raises(FMICallException):
        fmu.doStep(k * h, h)
    assert "not allowed in state Error" in log[-1][1]
    fmu.reset()
    _init(fmu, vr, start)
    fmu.doStep(0.0, h)
    x0 = plant.initial_state(p)
    for ts, hs in substep_times(0.0, h, plant.max_step):
        x0 = plant.step(ts, x0, u, p, hs)
    assert np.array_equal(np.array(fmu.getReal(y_vr)), np.array(plant.output(h, x0, u, p)).ravel())
