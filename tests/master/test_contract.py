"""The Unit contract, the same for every kind of unit: one small component run in-process,
as an FMI 2.0 FMU, as an FMI 3.0 FMU, and as each FMU isolated in a child process.

The same variables and dependencies, the same start values accepted and the same ones
refused with the same words (modulo the unit's name), the same values read after
initialisation, bit-identical outputs over a sequence of steps and in a recording, the
same failing step (naming unit and time, with the kind's status name), what each kind
can record, its capabilities, and close twice."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from cosim.build import build_fmu
from cosim.component import Component, Variable
from cosim.master import (
    Endpoint as E,
    Experiment,
    InProcessUnit,
    UnitError,
    UnitInterface,
    build_schedule,
    simulate,
)
from cosim.master.units.fmi import open_fmu
from cosim.master.units.isolated import IsolatedUnit

pytestmark = pytest.mark.needs_cc

KINDS = ("inprocess", "fmi2", "fmi3", "isolated-fmi2", "isolated-fmi3")
FMI3_KINDS = ("fmi3", "isolated-fmi3")


def tank() -> Component:
    """x' = k n u - x (a level, the output y), z' = u (a local), v = k u + w (direct
    feedthrough of u and w); fails (status 1) when the level passes ``limit``."""
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u", 2), ca.SX.sym("p", 4)
    k, n, limit, x0 = (p[i] for i in range(4))
    names = ["t", "x", "u", "p"]
    x_next = ca.vertcat(x[0] + h * (k * n * u[0] - x[0]), x[1] + h * u[0])
    return Component(
        name="tank",
        description="a level with a limit (contract test)",
        inputs=(Variable("u", 0.5), Variable("w", 0.0)),
        outputs=(Variable("y"), Variable("v")),
        parameters=(Variable("k", 2.0), Variable("n", 1, type="Integer"), Variable("limit", 10.0),
                    Variable("x0", 0.25)),
        states=(Variable("y"), Variable("z")),
        initial_state=ca.Function("x0", [p], [ca.vertcat(x0, 0.0)]),
        step=ca.Function("step", [t, x, u, p, h], [x_next], names + ["h"], ["x_next"]),
        output=ca.Function("output", [t, x, u, p], [ca.vertcat(x[0], k * u[0] + u[1])], names, ["y"]),
        status=ca.Function("status", [t, x, u, p], [ca.if_else(x[0] > limit, 1, 0)], names, ["code"]),
        status_messages=("level above limit",),
        max_step=0.04,  # three substeps per step of 0.1 s
    )


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    c = tank()
    return {"2.0": build_fmu(c, tmp_path_factory.mktemp("fmi2")),
            "3.0": build_fmu(c, tmp_path_factory.mktemp("fmi3"), fmi_version="3.0")}


@pytest.fixture
def make(fmus):
    """make(kind) -> a new unit called "tank" of that kind; every unit made is closed."""
    made = []

    def make_(kind: str):
        version = "3.0" if kind.endswith("fmi3") else "2.0"
        if kind == "inprocess":
            unit = InProcessUnit(tank(), "tank")
        elif kind.startswith("isolated"):
            unit = IsolatedUnit(fmus[version], "tank")
        else:
            unit = open_fmu(fmus[version], "tank")
        made.append(unit)
        return unit
    yield make_
    for unit in made:
        unit.close()


def _started(unit, start=None):
    unit.instantiate(0.0, 1.0)
    if start:
        unit.set_start(start)
    unit.initialize()
    return unit


@pytest.mark.parametrize("kind", KINDS)
def test_variables_and_dependencies(make, kind):
    unit, ref = make(kind), make("inprocess")
    # an FMU also lists time (causality independent); the rest is the component's table
    ours = {n: v for n, v in unit.variables.items() if v.causality != "independent"}
    assert list(ours) == ["k", "n", "limit", "x0", "u", "w", "y", "v", "z"]
    for name, v in ours.items():
        r = ref.variables[name]
        assert (v.value_reference, v.causality, v.type, v.start) == (
            r.value_reference, r.causality, r.type, r.start), name
    assert (unit.names("input"), unit.names("output")) == (("u", "w"), ("y", "v"))
    assert dict(unit.output_dependencies) == {"y": (), "v": ("u", "w")}


REFUSED = [
    ({"nope": 1.0}, "no variable called 'nope'"),
    ({"y": 1.0}, "'y' is an output with initial=\"calculated\"; only inputs and variables with "
                 "initial exact or approx can be given start values"),
    ({"z": 1.0}, "'z' is a local with initial=\"calculated\"; only inputs and variables with "
                 "initial exact or approx can be given start values"),
    ({"n": 2.5}, "'n' is Integer; it takes an integer, got 2.5"),
    ({"k": "fast"}, "'k' is Real; it takes a number, got the text 'fast'"),
]


@pytest.mark.parametrize("kind", KINDS)
def test_start_values_refused_with_the_same_words(make, kind):
    unit = make(kind)
    unit.instantiate(0.0, 1.0)
    for values, words in REFUSED:
        with pytest.raises(UnitError) as exc:
            unit.set_start(values)
        assert str(exc.value) == f"tank: {words}"


@pytest.mark.parametrize("kind", KINDS)
def test_start_values_accepted_and_read_after_initialisation(make, kind):
    unit = _started(make(kind), {"k": 3.0, "n": 2, "x0": 0.5, "u": 0.25, "w": -1.0})
    ref = _started(make("inprocess"), {"k": 3.0, "n": 2, "x0": 0.5, "u": 0.25, "w": -1.0})
    names = ["y", "v", "k", "n", "x0"]
    got = unit.read(names)
    assert np.array_equal(got, ref.read(names)) and list(got) == [0.5, 3.0 * 0.25 - 1.0, 3.0, 2.0, 0.5]


@pytest.mark.parametrize("kind", KINDS)
def test_a_step_sequence_gives_bit_identical_outputs(make, kind):
    def steps(unit):
        port = _started(unit, {"n": 3}).bind(["u", "w"], ["y", "v"], 0.1)
        rows = []
        for k in range(40):
            port.inputs[:] = [np.sin(0.3 * k), 0.1 * k]
            assert port.push() <= 1 and port.step(0.1 * k, 0.1) <= 1 and port.pull() <= 1
            rows.append(port.outputs.copy())
        return np.array(rows)
    got, ref = steps(make(kind)), steps(make("inprocess"))
    assert np.array_equal(got, ref) and np.ptp(ref[:, 0]) > 0.5


def _simulate(unit, record, start, n=30):
    s = build_schedule([UnitInterface.of(unit)], [], "gauss_seidel", [E("tank", r) for r in record])
    return simulate([unit], s, Experiment(0.0, 0.1, n), [start])


@pytest.mark.parametrize("kind", KINDS)
def test_a_recording_is_bit_identical(make, kind):
    rec = _simulate(make(kind), ["y", "v"], {"k": 1.5, "u": 0.8})
    ref = _simulate(make("inprocess"), ["y", "v"], {"k": 1.5, "u": 0.8})
    assert rec.completed and np.array_equal(rec.values, ref.values) and np.array_equal(rec.time, ref.time)


@pytest.mark.parametrize("kind", KINDS)
def test_what_each_kind_records(make, kind):
    unit = make(kind)
    assert unit.record_problem("nope") is not None
    problems = {n: unit.record_problem(n) for n in ("y", "v", "z", "k", "u")}
    if kind == "inprocess":  # outputs only
        assert problems["y"] is None and problems["v"] is None
        assert problems["z"] == "'tank' has no output 'z' (outputs: y, v); an inprocess unit records outputs only"
        assert all(problems[n] for n in ("k", "u"))
    else:  # an FMU reads any variable after each step, locals included
        assert set(problems.values()) == {None}
        rec = _simulate(unit, ["y", "z", "k"], {"u": 0.8})
        ref = _simulate(make("fmi2"), ["y", "z", "k"], {"u": 0.8})
        assert rec.completed and np.array_equal(rec.values, ref.values)
        assert rec.column("tank.z")[-1] == pytest.approx(0.8 * 3.0)


@pytest.mark.parametrize("kind", KINDS)
def test_a_failing_step_names_unit_time_and_the_kinds_status(make, kind):
    """The same unit, time, phase and recording; the status name of the kind's FMI
    version; the component's own words in the detail (an FMU's wrapper says more: the
    doStep and the substep), word for word the same isolated or not."""
    start = {"k": 4.0, "limit": 1.2}
    rec = _simulate(make(kind), ["y"], start)
    ref = _simulate(make("inprocess"), ["y"], start)
    f, status = rec.failure, "fmi3Error" if kind in FMI3_KINDS else "fmi2Error"
    assert f is not None and (f.unit, f.status, f.phase) == ("tank", status, "step")
    assert f.time == ref.failure.time and 0.1 < f.time < 2.9
    head = str(ref.failure).replace("fmi2Error", status).split(": ", 2)
    assert str(f).split(": ", 2)[:2] == head[:2]  # "tank", "step from t = 0.7 s failed with ..."
    assert ref.failure.detail.startswith("level above limit (at t = ") and "level above limit" in f.detail
    assert np.array_equal(rec.values, ref.values)
    if kind.startswith("isolated"):
        here = _simulate(make(kind.split("-")[1]), ["y"], start)
        assert str(f) == str(here.failure)


@pytest.mark.parametrize("kind", KINDS)
def test_capabilities_status_names_and_close_twice(make, kind):
    unit = make(kind)
    assert unit.status_text(3) == ("fmi3Error" if kind in FMI3_KINDS else "fmi2Error")
    assert (unit.casadi_component() is not None) == (kind == "inprocess")
    assert unit.native_fmi() is None  # nothing instantiated yet
    _started(unit)
    native = unit.native_fmi()
    if kind in ("fmi2", "fmi3"):
        assert native is not None and native.version == ("3.0" if kind == "fmi3" else "2.0")
        assert native.element("v").value_reference == unit.variables["v"].value_reference
    else:  # in-process, or in another process
        assert native is None
    unit.close()
    unit.close()
