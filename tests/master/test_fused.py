"""The fused engine on small components: the Python loop's recordings bit for bit
(Gauss-Seidel and Jacobi, substeps, feedthrough), compiled against the CasADi VM,
failures (mid-run and at initialisation) as the Python loop reports them, batches
against single runs, gradients against central finite differences."""

import casadi as ca
import numpy as np
import pytest
import toys

from cosim.master import (
    Endpoint as E,
    Experiment,
    InProcessUnit,
    Link,
    UnitError,
    UnitInterface,
    build_schedule,
    simulate,
)
from cosim.master.engines.fused import CHUNK, FusedEngine, FusedSystem

LINKS = [Link(E("plant", v), E("ctrl", v)) for v in ("q1", "q2", "dq1", "dq2")] + [
    Link(E("ctrl", v), E("plant", v)) for v in ("tau1", "tau2")
] + [Link(E("g", "t_out"), E("ctrl", "q_ref")), Link(E("plant", "q1"), E("g", "u"))]
RECORD = [E("plant", "q1"), E("plant", "dq2"), E("ctrl", "tau1"), E("ctrl", "tau2"), E("g", "y")]
START = [{"m": 0.7, "q1_0": 0.25}, {"k": 5.0}, {}]


def _system(algorithm, fuse=False):
    comps = [toys.oscillator(), toys.spring(), toys.gain()]
    names = ["plant", "ctrl", "g"]
    links, record = list(LINKS), list(RECORD)
    if fuse:  # integrates |q1|-ish input; blows after a while
        comps.append(toys.fuse(limit=0.08))
        names.append("fz")
        links.append(Link(E("plant", "q1"), E("fz", "u")))
        record.append(E("fz", "z"))
    units = [InProcessUnit(c, n) for c, n in zip(comps, names)]
    schedule = build_schedule([UnitInterface.of(u) for u in units], links, algorithm, record)
    return units, schedule


@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
@pytest.mark.parametrize("n", [CHUNK * 3 + 7, 5])  # whole chunks and a remainder; fewer than a chunk
def test_fused_equals_the_python_loop_bit_for_bit(algorithm, n):
    exp = Experiment(0.0, 1e-3, n)  # the oscillator takes 4 substeps per step
    units, s = _system(algorithm)
    py = simulate(units, s, exp, START)
    units, s = _system(algorithm)
    fused = FusedEngine().simulate(units, s, exp, START)
    assert fused.engine.startswith("fused")
    assert fused.names == py.names and np.array_equal(fused.time, py.time)
    assert np.array_equal(fused.values, py.values)
    assert np.ptp(py.column("plant.q1")) > 1e-6 * n  # something moved


def test_compiled_and_vm_agree_bit_for_bit():
    exp = Experiment(0.0, 1e-3, 250)
    units, s = _system("gauss_seidel")
    system = FusedSystem([u.component for u in units], s, exp)
    P, UC = system.values_of(START)
    vm_system = FusedSystem([u.component for u in units], s, exp)
    vm_system.functions(compile=False)
    assert vm_system.mode == "CasADi VM"
    vm = vm_system.run_batch(P, UC)[0]
    compiled = system.run_batch(P, UC)[0]
    assert np.array_equal(vm.values, compiled.values)
    assert vm.engine == "fused (CasADi VM)"


@pytest.mark.needs_cc
def test_a_long_run_compiles_its_calling_code_at_another_level_with_the_same_bits(monkeypatch):
    import cosim.master.engines.fused as fused

    exp = Experiment(0.0, 1e-3, CHUNK * 2 + 3)
    runs = []
    for threshold in (10 ** 9, 1):  # this run is short, then counted as long
        monkeypatch.setattr(fused, "LONG_RUN_STEPS", threshold)
        units, s = _system("gauss_seidel")
        system = FusedSystem([u.component for u in units], s, exp)
        P, UC = system.values_of(START)
        runs.append((system._library_path().name, system.run_batch(P, UC)[0]))
    (short_lib, short), (long_lib, long) = runs
    assert short_lib != long_lib  # two libraries, keyed by their level
    assert long.engine == short.engine == "fused (compiled C)"
    assert np.array_equal(long.values, short.values)


@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
def test_a_failing_unit_stops_both_loops_at_the_same_step_with_the_same_words(algorithm):
    exp = Experiment(0.0, 1e-3, 2000)
    units, s = _system(algorithm, fuse=True)
    py = simulate(units, s, exp, START + [{}])
    units, s = _system(algorithm, fuse=True)
    fused = FusedEngine().simulate(units, s, exp, START + [{}])
    assert py.failure is not None and not py.completed
    assert 0.05 < py.failure.time < 1.9  # mid-run, not at a chunk edge by construction
    assert str(fused.failure) == str(py.failure)
    assert (fused.failure.unit, fused.failure.time, fused.failure.status) == ("fz", py.failure.time, "fmi2Error")
    assert "fuse blown: z above limit (at t = " in fused.failure.detail
    assert np.array_equal(fused.values, py.values) and len(fused.time) == len(py.time)


def test_initialisation_failure_is_the_python_loop_error():
    comps = [toys.fuse(limit=-1.0)]  # z0 = 0 > limit: status 1 at t0
    exp = Experiment(0.0, 1e-3, 10)
    units = [InProcessUnit(c, "f") for c in comps]
    s = build_schedule([UnitInterface.of(u) for u in units], [], "gauss_seidel", [E("f", "z")])
    with pytest.raises(UnitError) as py:
        simulate(units, s, exp)
    units = [InProcessUnit(c, "f") for c in comps]
    with pytest.raises(UnitError) as fused:
        FusedEngine().simulate(units, s, exp)
    assert str(fused.value) == str(py.value)
    assert "fuse blown" in str(fused.value)


def test_batch_equals_one_run_at_a_time_including_a_failing_run():
    exp = Experiment(0.0, 1e-3, 450)
    units, s = _system("gauss_seidel", fuse=True)
    system = FusedSystem([u.component for u in units], s, exp)
    P0, UC = system.values_of(START + [{}])
    limits = [0.08, 10.0, 0.05, 3.0]
    P = np.column_stack([P0] * len(limits))
    P[system.index("fz.limit"), :] = limits
    P[system.index("ctrl.k"), :] = [5.0, 2.0, 7.0, 4.0]
    batch = system.run_batch(P, UC)
    for b in range(len(limits)):
        single = system.run_batch(P[:, b], UC)[0]
        assert np.array_equal(batch[b].values, single.values)
        assert str(batch[b].failure) == str(single.failure)
    assert [r.completed for r in batch] == [False, True, False, True]


def test_gradient_equals_central_finite_differences():
    exp = Experiment(0.0, 1e-3, 300)
    units, s = _system("gauss_seidel")
    system = FusedSystem([u.component for u in units], s, exp)
    P, UC = system.values_of(START)
    names = ["ctrl.k", "ctrl.c", "plant.m", "plant.q1_0"]

    def objective(sig, time):
        return ca.sumsqr(sig["plant.q1"]) * exp.step_size + 0.1 * ca.sumsqr(sig["ctrl.tau1"]) * exp.step_size

    J, g = system.gradient(objective, names, P, UC)

    def value(p):
        r = system.run_batch(p, UC)[0]
        return float(np.sum(r.column("plant.q1") ** 2) * exp.step_size
                     + 0.1 * np.sum(r.column("ctrl.tau1") ** 2) * exp.step_size)

    assert J == pytest.approx(value(P), rel=1e-12)
    for i, name in enumerate(names):
        d = 1e-5 * max(1.0, abs(P[system.index(name)]))
        pp, pm = P.copy(), P.copy()
        pp[system.index(name)] += d
        pm[system.index(name)] -= d
        fd = (value(pp) - value(pm)) / (2 * d)
        # central differences: truncation O(d^2) ~ 1e-10 relative, rounding O(eps J / d),
        # at most 1.3e-9 of the smallest gradient (ctrl.c, 4.5e-4); measured 1e-11..1e-10
        # at this d (d = 1e-6 gives 3e-11..3e-9, rounding-limited), so 1e-8 relative, no abs
        assert g[i] == pytest.approx(fd, rel=1e-8, abs=0.0), name
    assert np.all(np.abs(g) > 0)


@pytest.mark.parametrize("values, words", [
    ({"nope": 1.0}, "plant: no variable called 'nope'"),
    ({"q1": 1.0}, "plant: 'q1' is an output with initial=\"calculated\"; only inputs and variables "
                  "with initial exact or approx can be given start values"),
    ({"m": "heavy"}, "plant: 'm' is Real; it takes a number, got the text 'heavy'"),
])
def test_start_values_are_refused_by_the_one_rule_the_in_process_unit_applies(values, words):
    units, s = _system("gauss_seidel")
    system = FusedSystem([u.component for u in units], s, Experiment(0.0, 1e-3, 5))
    for refuse in (lambda: system.values_of([values, {}, {}]), lambda: units[0].set_start(values)):
        with pytest.raises(UnitError) as exc:
            refuse()
        assert str(exc.value) == words
    P, UC = system.values_of([{"m": 0.7, "tau2": 0.5}, {"k": 5.0}, {}])
    assert P[system.index("plant.m")] == 0.7 and P[system.index("ctrl.k")] == 5.0
    assert UC[system.inputs.index("plant.tau2")] == 0.5
