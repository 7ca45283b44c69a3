"""The engine registry: what `auto` picks, and one line when an engine cannot run."""

import pytest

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
