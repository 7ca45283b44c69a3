"""Variable table: value references, merged state outputs, sparsity-derived dependencies."""

import casadi as ca
import pytest

from cosim.build import VariableTableError, variable_table

from fmu_toys import accumulator, oscillator


def test_oscillator_table_order_and_merged_states():
    table = variable_table(oscillator())
    names = [v.name for v in table.variables]
    assert names == ["time", "m", "k", "c", "pos_0", "vel_0", "E_max", "F",
                     "pos", "vel", "acc", "energy", "der(pos)", "der(vel)"]
    assert [v.value_reference for v in table.variables] == list(range(len(names)))
    pos, vel = table.by_name("pos"), table.by_name("vel")
    # the states ARE the outputs: one variable each, no separate local
    assert (pos.causality, pos.state_index, vel.state_index) == ("output", 0, 1)
    assert table.state_variables() == (pos, vel)
    assert table.by_name("der(vel)").derivative_of == vel.value_reference
    assert table.by_name("der(vel)").unit == "m/s2"


def test_oscillator_dependencies_follow_sparsity():
    table = variable_table(oscillator())
    vr = table.value_references()
    deps = dict(zip((v.name for v in table.of_kind("output")), table.output_dependencies))
    assert deps["pos"] == (vr["pos"],)
    assert deps["acc"] == tuple(sorted((vr["F"], vr["pos"], vr["vel"])))  # feedthrough
    assert deps["energy"] == (vr["pos"], vr["vel"])  # no feedthrough
    assert table.derivative_dependencies == ((vr["vel"],), (vr["F"], vr["pos"], vr["vel"]))


def test_discrete_component_has_local_state_and_input_only_dependencies():
    table = variable_table(accumulator())
    s = table.by_name("s")
    assert (s.kind, s.causality, s.variability) == ("state", "local", "discrete")
    assert not table.model_exchange and not table.of_kind("derivative")
    vr = table.value_references()
    # y = sign*(s + K e) feeds e through; s_out depends on the (unlisted) state only
    assert table.output_dependencies == ((vr["e"],), ())
    assert table.by_name("sign").type == "Integer"


def test_output_named_like_a_state_must_be_that_state():
    t, x, u, p = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 6)
    wrong = ca.Function("output", [t, x, u, p], [ca.vertcat(2 * x[0], x[1], u, x[0])])
    with pytest.raises(VariableTableError, match="output 'pos' shares its name"):
        variable_table(oscillator(output=wrong))
    scaled = ca.Function("output", [t, x, u, p], [ca.vertcat(x[0] * p[0] / 2, x[1], u, x[0])])
    with pytest.raises(VariableTableError, match="'pos'"):
        variable_table(oscillator(output=scaled))
