"""Running a scenario's variants (cosim.scenario.execute): the fused systems of every
variant are compiled before the first step, so the variants' runs compile nothing, and
Ctrl-C during that compile names every variant as not run."""

from pathlib import Path

import pytest

from cosim.scenario import load_scenario
from cosim.scenario.execute import Interrupted, compile_fused, run_scenario

ROOT = Path(__file__).resolve().parents[2]




@pytest.mark.needs_cc
def test_every_variant_is_compiled_before_the_first_step(compiled_names, monkeypatch):
    scenario = load_scenario(ROOT / "scenarios" / "blocks_motor.yaml")
    variants = scenario.comparison()
    assert len(variants) >= 2
    compile_fused(scenario, variants)
    assert compiled_names.count("fused") == len(variants)  # one library per variant
    compiled_names.clear()
    runs = run_scenario(scenario)
    assert compiled_names == []  # all found in the cache
    assert [r.name for r in runs] == [v.name for v in variants]
    assert all(r.engine == "fused (compiled C)" and r.recording.completed for r in runs)


def test_ctrl_c_while_compiling_names_every_variant_as_not_run(monkeypatch):
    import cosim.master.engines.fused as fused

    def interrupted(self):
        raise KeyboardInterrupt

    monkeypatch.setattr(fused.Preparation, "finish", interrupted)
    monkeypatch.setattr("cosim.toolchain.have_c_compiler", lambda: True)
    scenario = load_scenario(ROOT / "scenarios" / "blocks_motor.yaml")
    with pytest.raises(Interrupted) as info:
        run_scenario(scenario)
    assert info.value.runs == ()
    assert info.value.not_run == tuple(v.name for v in scenario.comparison())
