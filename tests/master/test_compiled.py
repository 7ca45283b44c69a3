"""Compiled parts and composed systems (cosim.master.engines.compiled): a component's
functions are compiled once and shared, parts of the same function names but other
content link into one library, prepare compiles every system so that their runs compile
nothing, and the composed libraries give the VM's values bit for bit."""

import numpy as np
import pytest
import toys

import cosim.master.engines.compiled as compiled
from cosim.master import Endpoint as E, Experiment, InProcessUnit, Link, UnitInterface, build_schedule
from cosim.master.engines.compiled import compile_parts, in_parallel
from cosim.master.engines.fused import FusedSystem, prepare

needs_cc = pytest.mark.needs_cc
LINKS = [Link(E("plant", v), E("ctrl", v)) for v in ("q1", "q2", "dq1", "dq2")] + [
    Link(E("ctrl", v), E("plant", v)) for v in ("tau1", "tau2")]




def _system(h: float = 1e-3, n: int = 130) -> FusedSystem:
    """The toys' loop; another step ``h`` is another system of the same components."""
    comps = [toys.oscillator(), toys.spring()]
    units = [InProcessUnit(c, name) for c, name in zip(comps, ("plant", "ctrl"))]
    schedule = build_schedule([UnitInterface.of(u) for u in units], LINKS, "gauss_seidel",
                              [E("plant", "q1"), E("ctrl", "tau1")])
    system = FusedSystem(comps, schedule, Experiment(0.0, h, n))
    system.start = [{"q1_0": 0.2}, {"k": 4.0}]
    return system


def _run(system: FusedSystem, compile: bool = True) -> np.ndarray:
    system.functions(compile=compile)
    P, UC = system.values_of(system.start)
    return system.run_batch(P, UC)[0].values


@needs_cc
def test_parts_named_alike_with_other_content_link_into_one_library(compiled_names):
    # every toy names its functions step, output, status: the content tags keep them apart
    system = _system()
    parts = compile_parts(system._component_functions())
    assert len({p.tag for p in parts}) == 2 and len({p.object for p in parts}) == 2
    assert all(p.object.is_file() for p in parts)
    values = _run(system)
    assert system.mode == "compiled C"
    assert np.array_equal(values, _run(_system(), compile=False))
    assert np.ptp(values[:, 0]) > 1e-3  # the plant moved


@needs_cc
def test_a_component_is_compiled_once_for_every_system_that_uses_it(compiled_names):
    _run(_system(1e-3))
    assert len(compiled_names) == 5  # two parts (object, library each) and the system's own code
    compiled_names.clear()
    _run(_system(1e-3, n=170))  # the same system, run longer: nothing to compile
    assert compiled_names == []
    _run(_system(2e-3))  # another step: another system of the same components
    assert compiled_names == ["fused"]


@needs_cc
def test_a_component_used_twice_in_one_system_is_linked_once(compiled_names):
    # two instances of one gain: one part, one object on the link line (not two definitions)
    gain = toys.gain()
    units = [InProcessUnit(gain, "g1"), InProcessUnit(gain, "g2"), InProcessUnit(toys.oscillator(), "plant")]
    links = [Link(E("plant", "q1"), E("g1", "u")), Link(E("g1", "y"), E("g2", "u"))]
    schedule = build_schedule([UnitInterface.of(u) for u in units], links, "gauss_seidel",
                              [E("g1", "y"), E("g2", "y")])
    def system():
        s = FusedSystem([u.component for u in units], schedule, Experiment(0.0, 1e-3, 120))
        s.start = [{}, {}, {"q1_0": 0.2}]
        return s

    compiled_system = system()
    values = _run(compiled_system)
    assert compiled_system.mode == "compiled C"
    assert np.array_equal(values, _run(system(), compile=False))
    assert np.ptp(values[:, 1]) > 0  # the second gain saw the first's output


@needs_cc
def test_prepare_compiles_every_system_and_their_runs_compile_nothing(compiled_names):
    systems = [_system(1e-3), _system(2e-3), _system(5e-4)]
    prepare(systems)
    assert sorted(compiled_names).count("fused") == 3
    assert len(compiled_names) == 3 + 4  # each part once, though three systems use them
    compiled_names.clear()
    again = [_system(1e-3, 130), _system(2e-3, 170), _system(5e-4, 210)]
    prepare(again)  # all cached: nothing
    values = [_run(s) for s in again]
    assert compiled_names == []
    assert [len(v) for v in values] == [131, 171, 211]
    assert np.array_equal(values[1], _run(_system(2e-3, 170), compile=False))


def test_in_parallel_keeps_the_order_and_raises_the_first_failure():
    assert in_parallel([lambda i=i: i * i for i in range(7)]) == [i * i for i in range(7)]

    def broken():
        raise compiled.CompileError("compiling x.c failed: boom")

    with pytest.raises(compiled.CompileError, match="boom"):
        in_parallel([lambda: 1, broken, lambda: 3])
