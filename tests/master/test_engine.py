"""The engine registry: what `auto` picks, and one line when an engine cannot run."""

import pytest

import cosim.toolchain as build

from cosim.master.engines.registry import AUTO_ORDER, ENGINE_NAMES, EngineError, choose_engine, get_engine

COMPONENTS = [("plant", True, "auto", False), ("controller", True, "auto", False)]
WITH_FMU = COMPONENTS + [("other", False, "auto", False)]


def test_names_and_order():
    assert ENGINE_NAMES == ("auto", "fused", "c", "python")
    assert AUTO_ORDER == ("fused", "c", "python")
    assert {get_engine(n).name for n in ENGINE_NAMES[1:]} == {"fused", "c", "python"}
    with pytest.raises(EngineError, match="unknown engine 'warp'; use one of auto, fused, c, python"):
        get_engine("warp")


def test_auto_picks_fused_for_components_then_c_then_python(monkeypatch):
    import cosim.toolchain as build

    assert choose_engine("auto", COMPONENTS).name == "fused"
    monkeypatch.setattr(build, "find_c_compiler", lambda: "/usr/bin/cc")
    assert choose_engine("auto", [("plant", True, "fmu", False)]).name == "c"  # FMUs asked for
    assert choose_engine("auto", WITH_FMU).name == "c"
    assert choose_engine("auto", COMPONENTS + [("x", True, "inprocess", False)]).name == "fused"
    monkeypatch.setattr(build, "find_c_compiler", lambda: None)
    assert choose_engine("auto", WITH_FMU).name == "python"
    assert choose_engine("auto", COMPONENTS).name == "fused"  # the VM needs no compiler
    isolated = COMPONENTS + [("fault", False, "auto", True)]
    monkeypatch.setattr(build, "find_c_compiler", lambda: "/usr/bin/cc")
    assert choose_engine("auto", isolated).name == "python"  # neither fused nor c runs it


def test_an_engine_that_does_not_apply_says_why(monkeypatch):
    import cosim.toolchain as build

    with pytest.raises(EngineError) as exc:
        choose_engine("fused", WITH_FMU)
    assert str(exc.value) == ("engine 'fused' cannot run this scenario: unit 'other' is an FMU given "
                              "by path; the fused engine composes CasADi components only")
    monkeypatch.setattr(build, "find_c_compiler", lambda: None)
    with pytest.raises(EngineError, match="engine 'c' cannot run this scenario: no C compiler found"):
        choose_engine("c", COMPONENTS)


def test_the_c_engine_takes_fmi3_fmus_and_refuses_what_it_cannot_call(monkeypatch):
    import cosim.toolchain as build

    monkeypatch.setattr(build, "find_c_compiler", lambda: "/usr/bin/cc")
    fmi3 = [("stack", False, "fmu3", False), ("gain", False, "auto", False)]
    assert choose_engine("auto", fmi3).name == "c" and choose_engine("c", fmi3).name == "c"
    with pytest.raises(EngineError, match="unit 'stack' runs isolated in a child process; the c engine "
                                          "calls FMUs in this one"):
        choose_engine("c", [("stack", False, "fmu3", True)])
    with pytest.raises(EngineError, match="unit 'x' asks for backend 'inprocess'; the c engine steps FMUs"):
        choose_engine("c", [("x", True, "inprocess", False)])


def test_engines_ask_units_for_capabilities_and_name_a_unit_without_them():
    """The c engine needs a native FMU, the fused engine a CasADi component: a unit
    without one is refused by name, the units closed."""
    import toys

    from cosim.master import Endpoint as E, Experiment, InProcessUnit, UnitError, UnitInterface, build_schedule
    from cosim.master.engines.c_loop import CEngine
    from cosim.master.engines.fused import FusedEngine
    from cosim.master.unit import Unit

    class Plain(InProcessUnit):  # a unit that offers no capability
        def casadi_component(self):
            return Unit.casadi_component(self)

    for engine, unit, words in ((CEngine(), InProcessUnit(toys.gain(), "g"),
                                 "g: the c engine steps FMUs loaded in this process; this unit \\(inprocess\\) is not one"),
                                (FusedEngine(), Plain(toys.gain(), "g"),
                                 "g: the fused engine composes CasADi components; this unit \\(inprocess\\) has none")):
        s = build_schedule([UnitInterface.of(unit)], [], "gauss_seidel", [E("g", "y")])
        if engine.name == "c" and not build.have_c_compiler():
            continue
        with pytest.raises(UnitError, match="^" + words):
            engine.simulate([unit], s, Experiment(0.0, 0.1, 3))
