"""The generic FMI 2.0 wrapper on the toy FMUs, driven by fmpy: semantics equal to the
in-process substep rule, errors that leave the host running, FMU state, directional
derivatives, Model Exchange."""

import ctypes
import math

import casadi as ca
import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

from cosim.component import substep_times

from fmu_toys import accumulator, oscillator

pytestmark = pytest.mark.needs_cc
ERROR = 3  # fmi2Error


def _init(fmu, vr, **start):
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for name, value in start.items():
        if isinstance(value, int):
            fmu.setInteger([vr[name]], [value])
        else:
            fmu.setReal([vr[name]], [value])
    fmu.exitInitializationMode()


def _run(fmu, vr, outputs, h, n, force):
    rows = []
    for k in range(n):
        fmu.setReal([vr["F"]], [force(k * h)])
        fmu.doStep(k * h, h)
        rows.append(fmu.getReal([vr[o] for o in outputs]))
    return np.array(rows)


def _reference(c, p, inputs, h, n):
    """In-process loop: substep rule + CasADi calls; outputs after each step."""
    x = c.initial_state(p)
    rows = []
    for k in range(n):
        u = inputs(k * h)
        for ts, hs in substep_times(k * h, h, c.max_step):
            x = c.step(ts, x, u, p, hs)
        rows.append(np.array(c.output((k + 1) * h, x, u, p)).ravel())
    return np.array(rows)


def _accumulated(s_0, e, h, n):
    """The accumulator's state after ``n`` steps of ``h`` from 0 with ``e`` held, from
    the substep rule and CasADi calls in process (default K, limit, sign)."""
    c = accumulator()
    p = [2.0, s_0, 5.0, 1.0]
    x = c.initial_state(p)
    for k in range(n):
        for ts, hs in substep_times(k * h, h, c.max_step):
            x = c.step(ts, x, [e], p, hs)
    return float(x)


def _expect_error(messages, call, *fragments):
    with pytest.raises(FMICallException) as info:
        call()
    assert info.value.status == ERROR
    text = messages[-1][1]
    assert messages[-1][0] == ERROR
    for fragment in fragments:
        assert fragment in text, text
    return text


def test_co_simulation_matches_in_process_substep_loop(open_fmu, toy_fmus):
    c = oscillator()
    fmu, _, vr = open_fmu(toy_fmus["oscillator"])
    _init(fmu, vr, m=1.5, pos_0=0.2, vel_0=-0.3)
    h, n = 0.01, 200  # 10 RK4 substeps per communication step

    def force(t):
        return math.sin(5 * t)

    got = _run(fmu, vr, c.names("outputs"), h, n, force)
    p = c.default_parameters()
    p[0], p[3], p[4] = 1.5, 0.2, -0.3
    ref = _reference(c, p, lambda t: [force(t)], h, n)
    assert np.max(np.abs(got - ref)) <= 1e-12
    assert np.max(np.abs(ref[:, 0])) > 0.1  # it moved


def test_discrete_substeps_feedthrough_and_integer_parameter(open_fmu, toy_fmus):
    c = accumulator()
    fmu, _, vr = open_fmu(toy_fmus["accumulator"])
    _init(fmu, vr, s_0=0.5, sign=-1)
    p = [2.0, 0.5, 5.0, -1.0]
    x = c.initial_state(p)
    h = 0.05  # five 10 ms substeps
    for k in range(40):
        e = 0.3 * math.cos(k)
        fmu.setReal([vr["e"]], [e])
        # feedthrough: y reflects the new input before the step
        y_now = float(c.output(k * h, x, [e], p)[0])
        assert fmu.getReal([vr["y"]])[0] == pytest.approx(y_now, abs=1e-15)
        fmu.doStep(k * h, h)
        for ts, hs in substep_times(k * h, h, c.max_step):
            x = c.step(ts, x, [e], p, hs)
        assert abs(fmu.getReal([vr["s"]])[0] - float(x)) <= 1e-12
    assert fmu.getInteger([vr["sign"]]) == [-1]


def test_bad_uses_give_error_and_the_host_goes_on(open_fmu, toy_fmus):
    fmu, log, vr = open_fmu(toy_fmus["accumulator"])
    _expect_error(log, lambda: fmu.doStep(0.0, 0.1), "fmi2DoStep", "not allowed in state Instantiated")
    _expect_error(log, lambda: fmu.getReal([999]), "value reference 999 does not exist")
    _expect_error(log, lambda: fmu.setReal([vr["e"]], [float("nan")]), "e cannot be set to nan")
    _expect_error(log, lambda: fmu.setReal([vr["y"]], [1.0]), "y is calculated by the FMU")
    _expect_error(log, lambda: fmu.getReal([vr["sign"]]), "sign", "of type Integer")
    _expect_error(log, lambda: fmu.setBoolean([vr["e"]], [True]), "no variables of this type")
    _init(fmu, vr, s_0=1.0)
    _expect_error(log, lambda: fmu.setReal([vr["K"]], [3.0]),
                  "parameter K can only be set before fmi2ExitInitializationMode")
    _expect_error(log, lambda: fmu.doStep(0.5, 0.1), "currentCommunicationPoint")
    _expect_error(log, lambda: fmu.doStep(0.0, -0.1), "must be positive")
    _expect_error(log, lambda: fmu.enterInitializationMode(), "not allowed in state StepComplete")
    # nothing above changed the instance: it steps on normally
    fmu.setReal([vr["e"]], [1.0])
    fmu.doStep(0.0, 0.1)
    assert fmu.getReal([vr["s"]])[0] == pytest.approx(1.0 + 0.1 * 2.0, rel=1e-3)
    assert fmu.getReal([vr["s"]])[0] == _accumulated(1.0, 1.0, 0.1, 1)


def test_status_failure_in_a_substep_names_reason_and_time(open_fmu, toy_fmus):
    fmu, log, vr = open_fmu(toy_fmus["accumulator"])
    _init(fmu, vr, s_0=4.0)
    fmu.setReal([vr["e"]], [1.0])  # ds/dt = 2: crosses limit 5 after 0.5 s
    t, h = 0.0, 0.1
    with pytest.raises(FMICallException):
        for _ in range(20):
            fmu.doStep(t, h)
            t += h
    text = log[-1][1]
    assert "accumulator state s exceeds limit" in text and "substep" in text, text
    # 4 + 2t + (tiny) reaches 5 in the last substep of the step [0.4, 0.5]
    assert t == pytest.approx(0.4) and "from t=0.40000000000000002" in text, text
    assert "substep 10 of 10 (t=0.5" in text, text
    # the error state refuses to step, still answers getters, and reset recovers
    _expect_error(log, lambda: fmu.doStep(t, h), "not allowed in state Error")
    # rolled back to the state at the start of the failed step: four whole steps from 4.0
    assert fmu.getReal([vr["s"]])[0] == _accumulated(4.0, 1.0, 0.1, 4)
    assert 4.7 < _accumulated(4.0, 1.0, 0.1, 4) < 5.0
    fmu.reset()
    _init(fmu, vr)
    fmu.doStep(0.0, h)
    assert fmu.getReal([vr["s"]]) == [0.0]


def test_status_failure_at_initialization(open_fmu, toy_fmus):
    fmu, log, vr = open_fmu(toy_fmus["oscillator"])
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["m"]], [-1.0])
    _expect_error(log, fmu.exitInitializationMode, "initialization at t=0",
                  "mass m must be positive")


def test_instantiate_refuses_model_exchange_of_a_discrete_component(open_fmu, toy_fmus):
    with pytest.raises(Exception, match="Failed to instantiate"):
        open_fmu(toy_fmus["accumulator"], kind="me")


def test_fmu_state_round_trip_reproduces_the_trajectory(open_fmu, toy_fmus):
    fmu, _, vr = open_fmu(toy_fmus["oscillator"])
    _init(fmu, vr)
    outs = ["pos", "vel", "acc", "energy"]
    _run(fmu, vr, outs, 0.01, 50, math.cos)
    state = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(state)

    def rest():
        rows = []
        for k in range(50, 100):
            fmu.setReal([vr["F"]], [math.cos(k * 0.01)])
            fmu.doStep(k * 0.01, 0.01)
            rows.append(fmu.getReal([vr[o] for o in outs]))
        return rows

    first = rest()
    fmu.setFMUstate(state)
    assert rest() == first
    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    assert rest() == first
    fmu.freeFMUstate(state)
    fmu.freeFMUstate(restored)


def test_reset_reproduces_a_run(open_fmu, toy_fmus):
    fmu, _, vr = open_fmu(toy_fmus["oscillator"])
    _init(fmu, vr, k=20.0)
    a = _run(fmu, vr, ["pos", "energy"], 0.02, 30, math.sin)
    fmu.reset()
    _init(fmu, vr, k=20.0)
    b = _run(fmu, vr, ["pos", "energy"], 0.02, 30, math.sin)
    assert (a == b).all()


def test_directional_derivatives_equal_casadi_jacobians(open_fmu, toy_fmus):
    c = oscillator()
    fmu, _, vr = open_fmu(toy_fmus["oscillator"])
    _init(fmu, vr, pos_0=0.3, vel_0=0.7)
    fmu.setReal([vr["F"]], [0.8])
    fmu.doStep(0.0, 0.05)
    t, x = 0.05, fmu.getReal([vr["pos"], vr["vel"]])
    u, p = [0.8], c.default_parameters()
    p[3], p[4] = 0.3, 0.7
    xs, us = ca.SX.sym("x", 2), ca.SX.sym("u", 1)
    f = ca.vertcat(c.output(t, xs, us, p), c.derivative(t, xs, us, p))
    jac = ca.Function("J", [xs, us], [ca.jacobian(f, ca.vertcat(xs, us))])
    expected = np.array(jac(x, u))
    unknowns = ["pos", "vel", "acc", "energy", "der(pos)", "der(vel)"]
    knowns = ["pos", "vel", "F"]
    got = np.column_stack([
        fmu.getDirectionalDerivative([vr[n] for n in unknowns], [vr[k]], [1.0])
        for k in knowns])
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-14)
    # a combined seed is the matching linear combination
    combo = fmu.getDirectionalDerivative([vr["acc"]], [vr["pos"], vr["F"]], [2.0, -1.0])
    assert combo[0] == pytest.approx(2 * expected[2, 0] - expected[2, 2], rel=1e-13)


def test_model_exchange_agrees_with_co_simulation(toy_fmus):
    path = str(toy_fmus["oscillator"])
    start = {"pos_0": 0.2, "c": 0.8}
    cs = simulate_fmu(path, fmi_type="CoSimulation", stop_time=2.0, output_interval=0.01,
                      start_values=start, output=["pos", "vel"])
    me = simulate_fmu(path, fmi_type="ModelExchange", solver="CVode", stop_time=2.0,
                      output_interval=0.01, relative_tolerance=1e-10, start_values=start,
                      output=["pos", "vel"])
    assert len(cs) == len(me) == 201
    for name in ("pos", "vel"):
        assert np.max(np.abs(cs[name] - me[name])) < 1e-7
    assert np.max(np.abs(cs["vel"])) > 0.1


def test_discrete_directional_derivatives(open_fmu, toy_fmus):
    fmu, log, vr = open_fmu(toy_fmus["accumulator"])
    _init(fmu, vr, sign=-1)
    fmu.doStep(0.0, 0.05)
    # y = sign * (s + K e): dy/de = sign*K, dy/ds = sign; s_out = s
    got = fmu.getDirectionalDerivative([vr["y"], vr["s_out"]], [vr["e"]], [1.0])
    assert got == [-2.0, 0.0]
    got = fmu.getDirectionalDerivative([vr["y"], vr["s_out"], vr["s"]], [vr["s"]], [1.0])
    assert got == [-1.0, 1.0, 1.0]
    _expect_error(log, lambda: fmu.getDirectionalDerivative([vr["e"]], [vr["s"]], [1.0]),
                  "e is not an unknown")


def test_debug_logging_traces_calls_when_asked(open_fmu, toy_fmus):
    fmu, log, vr = open_fmu(toy_fmus["accumulator"])
    _init(fmu, vr)
    fmu.doStep(0.0, 0.01)
    assert not any("fmi2DoStep" in m for _, m in log)  # off by default
    fmu.setDebugLogging(True, ["logCalls"])
    fmu.doStep(0.01, 0.01)
    assert (0, "fmi2DoStep") in log
    _expect_error(log, lambda: fmu.setDebugLogging(True, ["logEverything"]),
                  "unknown log category logEverything")


def test_two_fmus_in_one_process_keep_their_own_configuration(open_fmu, toy_fmus):
    a, _, va = open_fmu(toy_fmus["oscillator"], instance="a")
    b, _, vb = open_fmu(toy_fmus["accumulator"], instance="b")
    alone, _, vo = open_fmu(toy_fmus["oscillator"], instance="alone")
    for fmu, vr in ((a, va), (b, vb), (alone, vo)):
        _init(fmu, vr)
    for k in range(20):
        b.setReal([vb["e"]], [0.5])
        b.doStep(k * 0.05, 0.05)
        a.doStep(k * 0.05, 0.05)
        alone.doStep(k * 0.05, 0.05)
    assert a.getReal([va["pos"], va["vel"]]) == alone.getReal([vo["pos"], vo["vel"]])
    assert b.getReal([vb["s"]])[0] == pytest.approx(0.5 * 2.0 * 1.0, rel=1e-3)
    assert b.getReal([vb["s"]])[0] == _accumulated(0.0, 0.5, 0.05, 20)


def test_fmu_state_bytes_and_foreign_states_are_refused(open_fmu, toy_fmus):
    cs, log, vr = open_fmu(toy_fmus["oscillator"], instance="cs")
    me, me_log, _ = open_fmu(toy_fmus["oscillator"], kind="me", instance="me")
    _init(cs, vr)
    cs.doStep(0.0, 0.01)
    blob = bytes(cs.serializeFMUstate(cs.getFMUstate()))
    _expect_error(log, lambda: cs.deSerializeFMUstate(blob[:-1]), "expected", "bytes")
    for at in (0, 8, 40, len(blob) - 1):  # magic, guid hash, machine state, last value
        bad = bytearray(blob)
        bad[at] ^= 0x10
        _expect_error(log, lambda: cs.deSerializeFMUstate(bytes(bad)), "refused")
    assert "corrupted" in log[-1][1]
    me_state = me.getFMUstate()
    _expect_error(log, lambda: cs.setFMUstate(me_state), "of a Model Exchange instance")
    # fmpy binds only its interface's functions: call the other one through the library
    buf = (ctypes.c_double * 2)()
    assert cs.dll.fmi2GetDerivatives(ctypes.c_void_p(cs.component), buf, ctypes.c_size_t(2)) == ERROR
    assert "fmi2GetDerivatives: a Model Exchange function" in log[-1][1]
    assert me.dll.fmi2DoStep(ctypes.c_void_p(me.component), ctypes.c_double(0.0), ctypes.c_double(0.01),
                             0) == ERROR
    assert "fmi2DoStep: a Co-Simulation function" in me_log[-1][1]
    _expect_error(log, lambda: cs.doStep(0.01, 1e300), "substeps", "the limit")
    restored = cs.deSerializeFMUstate(blob)  # intact bytes still work
    cs.setFMUstate(restored)
    assert cs.getRealStatus(2) == 0.01
    me.freeFMUstate(me_state)
    cs.freeFMUstate(restored)


def test_instantiate_refuses_missing_name_or_callbacks(toy_fmus, tmp_path):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import (fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                           fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE)
    from fmpy import calloc, free

    folder = extract(str(toy_fmus["accumulator"]), str(tmp_path / "x"))
    guid = read_model_description(folder).guid.encode()
    lib = ctypes.CDLL(f"{folder}/binaries/linux64/accumulator.so")
    lib.fmi2Instantiate.restype = ctypes.c_void_p
    lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                                    ctypes.c_char_p, ctypes.POINTER(fmi2CallbackFunctions),
                                    ctypes.c_int, ctypes.c_int]
    lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    messages = []
    logger = fmi2CallbackLoggerTYPE(lambda env, name, status, cat, msg: messages.append(msg))
    full = fmi2CallbackFunctions(logger=logger,
                                 allocateMemory=fmi2CallbackAllocateMemoryTYPE(calloc),
                                 freeMemory=fmi2CallbackFreeMemoryTYPE(free))
    no_free = fmi2CallbackFunctions(logger=logger, allocateMemory=full.allocateMemory)
    no_logger = fmi2CallbackFunctions(allocateMemory=full.allocateMemory,
                                      freeMemory=full.freeMemory)
    cases = [(b"", full, b"instanceName must be a non-empty string"),
             (None, full, b"instanceName must be a non-empty string"),
             (b"a", no_free, b"allocateMemory and freeMemory are required"),
             (b"a", no_logger, None)]
    for name, callbacks, message in cases:
        messages.clear()
        assert lib.fmi2Instantiate(name, 1, guid, None, ctypes.byref(callbacks), 0, 0) is None
        assert messages == ([] if message is None else [message]) or message in messages[0]
    handle = lib.fmi2Instantiate(b"ok", 1, guid, None, ctypes.byref(full), 0, 0)
    assert handle and not messages
    lib.fmi2FreeInstance(handle)
    lib.fmi2FreeInstance(None)
