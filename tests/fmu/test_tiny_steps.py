"""Steps of any positive length, however small, as masters that accumulate time take them.

OMSimulator adds h at every step: at step 4000 of h = 1 ms its clock reads
3.99999999999967 s and, to reach 4 s, it runs a last step of about 1e-13 s. Every FMU
of the uncertain scenario must take such a step (and the smallest subnormal one) like
the in-process substep loop: status OK, state and outputs finite, the time advanced by
exactly h. The disturbance's switch-on at t_on is an event of the master's clock: with
that accumulated clock the gate is still closed at the communication point where ours
(t0 + k h = 4.0 exactly) opens it.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim.component import substep_times
from cosim.components import load
from cosim.build import build_fmu

pytestmark = pytest.mark.needs_cc

NAMES = ("fivebar", "cmac_sd", "reference", "disturbance")
TINY = (1.03e-13, 1e-300, 5e-324)  # OMSimulator's last step; a very small; the smallest double
H = 1e-3


def accumulated_clock(n: int, h: float = H, t: float = 0.0) -> float:
    for _ in range(n):
        t += h
    return t


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny")
    return {n: build_fmu(load(n), out) for n in NAMES}


def _inputs(c, k: int) -> list[float]:
    """Plausible inputs for every component: joint angles near the circle's start."""
    base = {"q1": 1.8, "q2": 1.35, "q1_ref": 1.81, "q2_ref": 1.34, "dq1_ref": 0.1,
            "tau1": 0.02, "tau2": -0.01}
    return [base.get(v.name, 0.0) + 1e-4 * k for v in c.inputs]


@pytest.mark.parametrize("name", NAMES)
def test_tiny_steps_are_taken_like_the_in_process_loop(open_fmu, fmus, name):
    c = load(name)
    fmu, log, vr = open_fmu(fmus[name])
    t0 = accumulated_clock(3990)  # 3.98999999999967..., a clock like OMSimulator's
    fmu.setupExperiment(startTime=t0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    p = c.default_parameters()
    x = c.initial_state(p)
    outs = [vr[v.name] for v in c.outputs]
    t = t0
    for k, h in enumerate([H] * 10 + list(TINY)):
        u = _inputs(c, k)
        if c.nu:
            fmu.setReal([vr[v.name] for v in c.inputs], u)
        fmu.doStep(t, h)  # fmpy raises on any status but OK
        for ts, hs in substep_times(t, h, c.max_step):
            x = c.step(ts, x, u, p, hs)
        t = t + h
        assert fmu.getRealStatus(2) == t  # fmi2LastSuccessfulTime: advanced by exactly h
        got = np.array(fmu.getReal(outs))
        expected = np.array(c.output(t, x, u, p)).ravel()
        assert np.all(np.isfinite(got)), (name, h, got)
        assert np.max(np.abs(got - expected), initial=0.0) <= 1e-14, (name, h)
    assert log == []


def test_a_tiny_step_moves_the_plant_by_h_times_its_velocity(open_fmu, fmus):
    fmu, log, vr = open_fmu(fmus["fivebar"])
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr["dq1_0"], vr["dq2_0"]], [0.3, -0.2])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    t = accumulated_clock(20)
    fmu.doStep(0.0, t)  # one step to the accumulated clock's reading
    q = ("q1", "q2", "dq1", "dq2")
    before = fmu.getReal([vr[n] for n in q])
    h = 1.03e-13
    fmu.doStep(t, h)
    after = fmu.getReal([vr[n] for n in q])
    for j, dq in ((0, before[2]), (1, before[3])):
        moved = after[j] - before[j]
        # h * velocity is ~1e-14 rad, dozens of ulps of q ~ 1.5 rad: resolved to rounding
        assert abs(moved - h * dq) <= 4 * np.spacing(before[j]), (j, moved, h * dq)
    assert log == []


def test_the_disturbance_switch_on_is_decided_by_the_masters_clock(open_fmu, fmus):
    """t_on = 4 s: closed at the accumulated clock's 3.99999999999967, open at 4.0."""
    fmu, log, vr = open_fmu(fmus["disturbance"])
    late = accumulated_clock(4000)
    assert late < 4.0 and 4000 * H == 4.0  # an accumulated clock vs t0 + k h
    fmu.setupExperiment(startTime=late)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["q1"], vr["q2"]], [1.8, 1.35])
    closed = fmu.getReal([vr["tau_d1"], vr["tau_d2"]])
    fmu.doStep(late, 4.0 - late)  # the ~3e-13 s step to exactly 4 s
    opened = fmu.getReal([vr["tau_d1"], vr["tau_d2"]])
    assert closed == [0.0, 0.0]
    assert min(abs(v) for v in opened) > 1e-3
