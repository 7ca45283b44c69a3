"""Schedule: Gauss-Seidel order from feedthrough, algebraic loops named, plain arrays."""

import numpy as np
import pytest
import toys

from cosim.master import (
    AlgebraicLoopError,
    Endpoint as E,
    InProcessUnit,
    Link,
    ScheduleError,
    UnitInterface,
    build_schedule,
)


def _iface(component, name):
    return UnitInterface.of(InProcessUnit(component, name))


def _loop_links():
    links = [Link(E("plant", v), E("ctrl", v)) for v in ("q1", "q2", "dq1", "dq2")]
    links += [Link(E("ctrl", v), E("plant", v)) for v in ("tau1", "tau2")]
    links += [Link(E("g", "t_out"), E("ctrl", "q_ref")), Link(E("plant", "q1"), E("g", "u"))]
    return links


def test_order_follows_feedthrough_not_declaration():
    # ctrl declared first, but its tau depends on the plant's q: the plant must run first.
    units = [_iface(toys.spring(), "ctrl"), _iface(toys.gain(), "g"), _iface(toys.oscillator(), "plant")]
    s = build_schedule(units, _loop_links())
    assert s.order_names() == ("plant", "g", "ctrl")
    assert s.init_passes == 1


def test_declared_dependencies_come_from_sparsity():
    deps = InProcessUnit(toys.spring(), "ctrl").output_dependencies
    assert deps == {"tau1": ("q1", "dq1", "q_ref"), "tau2": ("q2", "dq2", "q_ref")}
    assert InProcessUnit(toys.oscillator(), "p").output_dependencies == {
        "q1": (), "q2": (), "dq1": (), "dq2": ()
    }


def test_algebraic_loop_is_refused_and_named():
    units = [_iface(toys.gain(), "a"), _iface(toys.gain(), "b")]
    links = [Link(E("a", "y"), E("b", "u")), Link(E("b", "y"), E("a", "u"))]
    with pytest.raises(AlgebraicLoopError) as exc:
        build_schedule(units, links)
    assert str(exc.value) == "algebraic loop: a.u -> a.y -> b.u -> b.y -> a.u"


def test_unit_cycle_without_variable_loop_is_scheduled():
    # a.t_out does not depend on a.u: b -> a and a -> b at unit level, but no loop.
    units = [_iface(toys.gain(), "a"), _iface(toys.gain(), "b")]
    links = [Link(E("a", "t_out"), E("b", "u")), Link(E("b", "y"), E("a", "u"))]
    s = build_schedule(units, links)
    assert s.order_names() == ("a", "b")
    assert s.init_passes > 1


def test_input_fed_twice_and_unknown_variables():
    units = [_iface(toys.gain(), "a"), _iface(toys.gain(), "b")]
    with pytest.raises(ScheduleError, match="input b.u is connected twice"):
        build_schedule(units, [Link(E("a", "y"), E("b", "u")), Link(E("a", "t_out"), E("b", "u"))])
    with pytest.raises(ScheduleError, match="'a' has no output 'nope'"):
        build_schedule(units, [Link(E("a", "nope"), E("b", "u"))])
    with pytest.raises(ScheduleError, match="no unit called 'c'"):
        build_schedule(units, [Link(E("a", "y"), E("c", "u"))])
    with pytest.raises(ScheduleError, match="unknown algorithm"):
        build_schedule(units, [], algorithm="newton")


def test_arrays_describe_every_exchange():
    units = [_iface(toys.oscillator(), "plant"), _iface(toys.spring(), "ctrl"), _iface(toys.gain(), "g")]
    links = _loop_links()
    s = build_schedule(units, links, record=[E("plant", "q1"), E("g", "y")])
    slot = {n: i for i, n in enumerate(s.slot_names)}
    for u, name in enumerate(s.unit_names):
        iface = units[u]
        for var, vr, sl in zip(s.input_names[u], s.input_vrs[s.input_offsets[u]:s.input_offsets[u + 1]],
                               s.input_slots_of(u)):
            (source,) = [str(l.source) for l in links if l.target == E(name, var)]
            assert sl == slot[source] and vr == iface.value_references[var]
        for var, sl in zip(s.output_names[u], s.output_slots_of(u)):
            assert s.slot_names[sl] == f"{name}.{var}"
    assert [s.slot_names[i] for i in s.record_slots] == ["plant.q1", "g.y"]
    assert s.input_offsets.dtype == np.int64 and s.order.dtype == np.int64
