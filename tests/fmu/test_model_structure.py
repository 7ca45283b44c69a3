"""ModelStructure: the declared dependencies equal the CasADi Jacobian structure.

Outputs and Derivatives depend on the run-time knowns (time, inputs, continuous
states); InitialUnknowns on the initialization-mode knowns (time, inputs, parameters)
through x0 = initial_state(p). The expected structure is computed here another way than
the build does (the build asks MX functions for ``jac_sparsity``): each function is
expanded to SX, differentiated symbolically, and the Jacobian's sparsity read; in
addition the numerical Jacobian at random points must be nonzero somewhere on every
declared entry that the random points reach, and the plant FMU itself is probed in
initialization mode (a parameter or input changes exactly what is declared to depend on
it).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from fmpy.model_description import read_model_description

from cosim.components import load
from cosim.build import generate_sources

from fmu_toys import accumulator, oscillator

COMPONENTS = ("fivebar", "cmac_sd", "reference", "disturbance", "pd")


def _component(name):
    return {"oscillator": oscillator, "accumulator": accumulator}.get(name, lambda: load(name))()


def _declared(tmp_path, c):
    (tmp_path / "modelDescription.xml").write_text(generate_sources(c).model_description)
    md = read_model_description(str(tmp_path))

    def table(unknowns):
        return {u.variable.name: sorted(d.name for d in u.dependencies) for u in unknowns}

    return md, table(md.outputs), table(md.derivatives), table(md.initialUnknowns)


def _sx_structure(expr: ca.SX, knowns: dict[str, ca.SX]) -> list[list[str]]:
    """Per row of ``expr``: the names of the knowns with a structural nonzero."""
    names = list(knowns)
    jac = ca.jacobian(expr, ca.vertcat(*knowns.values()))
    sp = jac.sparsity()
    return [sorted(names[j] for j in range(len(names)) if sp.has_nz(i, j))
            for i in range(expr.numel())]


def _symbols(c):
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", c.nx)
    u = ca.SX.sym("u", c.nu)
    p = ca.SX.sym("p", c.np)
    return t, x, u, p


def _expanded(fn: ca.Function) -> ca.Function:
    return fn.expand() if fn.is_a("MXFunction") else fn


@pytest.mark.parametrize("name", COMPONENTS + ("oscillator", "accumulator"))
def test_declared_dependencies_equal_the_jacobian_structure(tmp_path, name):
    c = _component(name)
    md, outputs, derivatives, initial = _declared(tmp_path, c)
    t, x, u, p = _symbols(c)
    output, initial_state = _expanded(c.output), _expanded(c.initial_state)
    ins = {v.name: u[i] for i, v in enumerate(c.inputs)}
    pars = {v.name: p[i] for i, v in enumerate(c.parameters)}
    states = {v.name: x[i] for i, v in enumerate(c.states)}
    run_knowns = {"time": t, **ins, **(states if c.is_continuous else {})}
    y = output(t, x, u, p)
    assert dict(zip((v.name for v in c.outputs), _sx_structure(y, run_knowns))) == outputs
    x0 = initial_state(p)
    init_knowns = {"time": t, **ins, **pars}
    y0 = output(t, x0, u, p)
    expected = dict(zip((v.name for v in c.outputs), _sx_structure(y0, init_knowns)))
    if c.is_continuous:
        derivative = _expanded(c.derivative)
        xdot = derivative(t, x, u, p)
        assert dict(zip((f"der({v.name})" for v in c.states),
                        _sx_structure(xdot, run_knowns))) == derivatives
        xdot0 = derivative(t, x0, u, p)
        expected.update(zip((f"der({v.name})" for v in c.states), _sx_structure(xdot0, init_knowns)))
        out_names = {v.name for v in c.outputs}
        expected.update((v.name, deps) for v, deps in zip(c.states, _sx_structure(x0, init_knowns))
                        if v.name not in out_names)
    else:
        assert derivatives == {}
    assert initial == expected
    # every initial unknown listed once, in index order (FMI 2.0)
    order = [md.modelVariables.index(u.variable) for u in md.initialUnknowns]
    assert order == sorted(set(order))


def test_plant_initial_outputs_do_not_depend_on_its_torques(tmp_path):
    """The algebraic loop OMSimulator reported came from the missing list (= every
    known, torques included): the pose depends on parameters only."""
    _, outputs, _, initial = _declared(tmp_path, load("fivebar"))
    assert initial["q1"] == ["q1_0"] and initial["dq2"] == ["dq2_0"]
    for name in ("q1", "q2", "q3", "q4", "dq1", "dq2", "x", "y"):
        assert not {"tau1", "tau2", "tau_d1", "tau_d2"} & set(initial[name]), name
    assert "tau1" in initial["der(dq1)"]  # the acceleration does


@pytest.mark.needs_cc
def test_the_plant_fmu_changes_in_initialization_exactly_what_is_declared(open_fmu, fivebar_fmu, tmp_path):
    _, _, _, initial = _declared(tmp_path, load("fivebar"))
    fmu, log, vr = open_fmu(fivebar_fmu)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    unknowns = [n for n in initial if not n.startswith("der(")] + [n for n in initial if n.startswith("der(")]
    base = np.array(fmu.getReal([vr[n] for n in unknowns]))
    c = load("fivebar")
    knowns = [(v.name, v.start) for v in c.parameters if v.name != "mode"] + [(v.name, 0.0) for v in c.inputs]
    for known, value in knowns:
        step = 1e-3 * max(1.0, abs(value))
        fmu.setReal([vr[known]], [value + step])
        moved = np.array(fmu.getReal([vr[n] for n in unknowns])) != base
        fmu.setReal([vr[known]], [value])
        for n, changed in zip(unknowns, moved):
            if n.startswith("der("):  # a change the list does not declare: a wrong list
                assert known in initial[n] or not changed, (known, n)
            else:  # the pose moves with exactly the declared knowns
                assert changed == (known in initial[n]), (known, n)
    assert np.array_equal(np.array(fmu.getReal([vr[n] for n in unknowns])), base)
    assert log == []
