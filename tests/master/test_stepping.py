"""The stepping loop against hand-written loops over the Component functions."""

import numpy as np
import pytest
import toys

from cosim.component import substep_times
from cosim.master import (
    Endpoint as E,
    Experiment,
    ExperimentError,
    InProcessUnit,
    Link,
    UnitInterface,
    build_schedule,
    simulate,
)

LINKS = [Link(E("plant", v), E("ctrl", v)) for v in ("q1", "q2", "dq1", "dq2")] + [
    Link(E("ctrl", v), E("plant", v)) for v in ("tau1", "tau2")
] + [Link(E("g", "t_out"), E("ctrl", "q_ref")), Link(E("plant", "q1"), E("g", "u"))]
RECORD = [E("plant", "q1"), E("plant", "dq2"), E("ctrl", "tau1"), E("ctrl", "tau2"), E("g", "y")]


def _run(algorithm, h=1e-3, n=400):
    comps = [toys.oscillator(), toys.spring(), toys.gain()]
    units = [InProcessUnit(c, n_) for c, n_ in zip(comps, ("plant", "ctrl", "g"))]
    s = build_schedule([UnitInterface.of(u) for u in units], LINKS, algorithm, RECORD)
    return simulate(units, s, Experiment(0.0, h, n))


class _Hand:
    """A direct loop over the CasADi functions (independent of the master's code)."""

    def __init__(self):
        self.c = {"plant": toys.oscillator(), "ctrl": toys.spring(), "g": toys.gain()}
        self.p = {k: np.array(c.default_parameters()) for k, c in self.c.items()}
        self.x = {k: np.array(c.initial_state(self.p[k])).ravel() for k, c in self.c.items()}
        self.u = {k: np.array([v.start for v in c.inputs]) for k, c in self.c.items()}
        self.t = {k: 0.0 for k in self.c}

    def y(self, k):
        return np.array(self.c[k].output(self.t[k], self.x[k], self.u[k], self.p[k])).ravel()

    def step(self, k, t, h):
        c = self.c[k]
        for ts, hs in substep_times(t, h, c.max_step):
            self.x[k] = np.array(c.step(ts, self.x[k], self.u[k], self.p[k], hs)).ravel()
        self.t[k] = t + h

    def feed(self, yp, yc, yg, which):
        if "ctrl" in which:
            self.u["ctrl"] = np.array([yp[0], yp[1], yp[2], yp[3], yg[1]])
        if "plant" in which:
            self.u["plant"] = yc.copy()
        if "g" in which:
            self.u["g"] = np.array([yp[0]])

    def row(self, yp, yc, yg):
        return [yp[0], yp[3], yc[0], yc[1], yg[0]]


def _hand(algorithm, h=1e-3, n=400):
    m = _Hand()
    yp = m.y("plant")
    m.feed(yp, None, None, ("g",))
    yg = m.y("g")
    m.feed(yp, None, yg, ("ctrl",))
    yc = m.y("ctrl")
    rows = [m.row(yp, yc, yg)]
    for k in range(n):
        t = k * h
        if algorithm == "gauss_seidel":  # order plant, g, ctrl
            m.feed(yp, yc, yg, ("plant",))
            m.step("plant", t, h)
            yp = m.y("plant")
            m.feed(yp, yc, yg, ("g",))
            m.step("g", t, h)
            yg = m.y("g")
            m.feed(yp, yc, yg, ("ctrl",))
            m.step("ctrl", t, h)
            yc = m.y("ctrl")
        else:
            m.feed(yp, yc, yg, ("plant", "g", "ctrl"))
            for k_ in ("plant", "g", "ctrl"):
                m.step(k_, t, h)
            yp, yg, yc = m.y("plant"), m.y("g"), m.y("ctrl")
        rows.append(m.row(yp, yc, yg))
    return np.array(rows)


@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
def test_master_equals_hand_written_loop(algorithm):
    rec = _run(algorithm)
    ref = _hand(algorithm)
    assert rec.completed
    assert rec.values.shape == ref.shape == (401, 5)
    assert np.max(np.abs(rec.values - ref)) <= 1e-12
    # the oscillator moves: the comparison is not between zeros
    assert np.ptp(rec.values[:, 0]) > 0.05


def test_jacobi_and_gauss_seidel_differ():
    # Jacobi delays the plant's q by a step on its way to the controller.
    d = np.max(np.abs(_run("gauss_seidel").values - _run("jacobi").values))
    assert d > 1e-6


def test_communication_times_are_multiplied_not_accumulated():
    rec = _run("gauss_seidel", h=0.1, n=30)
    assert list(rec.time) == [k * 0.1 for k in range(31)]
    accumulated = 0.0
    for _ in range(30):
        accumulated += 0.1
    assert rec.time[-1] == 3.0 != accumulated  # 30 * 0.1 = 3.0; the sum gives 3.0000000000000013


def test_substeps_are_applied():
    # max_step 2.5e-4 at h = 1e-3: 4 explicit Euler substeps, not one step of 1e-3.
    c = toys.oscillator()
    unit = InProcessUnit(c, "plant")
    s = build_schedule([UnitInterface.of(unit)], [], record=[E("plant", "dq1")])
    rec = simulate([unit], s, Experiment(0.0, 1e-3, 1))
    p = np.array(c.default_parameters())
    x = np.array(c.initial_state(p)).ravel()
    for i in range(4):
        x = np.array(c.step(i * 2.5e-4, x, [0, 0], p, 2.5e-4)).ravel()
    one = np.array(c.step(0.0, np.array(c.initial_state(p)).ravel(), [0, 0], p, 1e-3)).ravel()
    assert rec.values[-1, 0] == x[2]
    assert abs(one[2] - x[2]) > 1e-9


def test_failed_step_keeps_the_record_and_names_unit_time_status():
    unit = InProcessUnit(toys.fuse(limit=0.5), "fuse")
    s = build_schedule([UnitInterface.of(unit)], [], record=[E("fuse", "z")])
    rec = simulate([unit], s, Experiment(0.0, 0.01, 100))
    assert not rec.completed
    f = rec.failure
    assert f.unit == "fuse" and f.status == "fmi2Error"
    assert 0.49 <= f.time <= 0.5
    assert "fuse blown" in str(f) and "fuse: step from t = " in str(f)
    assert len(rec.time) == round(f.time / 0.01) + 1  # every point before the failed step
    assert rec.values[-1, 0] <= 0.5 + 0.01


def test_initial_link_sets_a_parameter_from_an_output():
    g, plant = InProcessUnit(toys.gain(k=0.0), "g"), InProcessUnit(toys.oscillator(), "plant")
    s = build_schedule([UnitInterface.of(g), UnitInterface.of(plant)], [], record=[E("plant", "q1")])
    # g.y = k * u = 0.25 * 2 with u given as a start value
    rec = simulate([g, plant], s, Experiment(0.0, 1e-3, 2), [{"k": 0.25, "u": 2.0}, {}],
                   [Link(E("g", "y"), E("plant", "q1_0"))])
    assert rec.values[0, 0] == 0.5


def test_experiment_validation():
    assert Experiment.between(0.0, 10.0, 1e-3).n_steps == 10000
    with pytest.raises(ExperimentError, match="whole number of steps"):
        Experiment.between(0.0, 1.0005, 1e-3)
    with pytest.raises(ExperimentError, match="positive"):
        Experiment.between(0.0, 1.0, 0.0)
