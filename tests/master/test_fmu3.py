"""Fmu3Unit: FMI 3.0 Co-Simulation FMUs in the master, ours and a foreign one
(foreign_fmu3/stack.c: hand-written, Float64 arrays, Int32, a Boolean start), mixed with
FMI 2.0 FMUs in one scenario; array elements recorded as ``y[i,j]``; the uncertain
scenario with FMI 3.0 FMUs bit-identical to the same with FMI 2.0 FMUs; the engine
choice (auto: python; c refuses FMI 3.0)."""

from __future__ import annotations

import re
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
import toys

from cosim.components import load
from cosim.build import build_fmu, default_fmu_dir
from cosim.toolchain import find_c_compiler
from cosim.master import FmuLoadError, UnitError
from cosim.master.units.fmi.fmi3 import Fmu3Unit, fmi_version_of
from cosim.scenario import ScenarioError, load_scenario, run_scenario
from cosim.scenario.assembly import choose_scenario_engine

pytestmark = pytest.mark.needs_cc

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
H = 0.1


@pytest.fixture(scope="module")
def stack(tmp_path_factory):
    """stack.fmu (FMI 3.0) compiled from foreign_fmu3/."""
    import fmpy

    tmp = tmp_path_factory.mktemp("stack")
    headers = Path(fmpy.__file__).parent / "c-code"
    so = tmp / "stack.so"
    subprocess.run([find_c_compiler(), "-std=c99", "-O2", "-fPIC", "-ffp-contract=off", "-shared",
                    f"-I{headers}", str(HERE / "foreign_fmu3" / "stack.c"), "-o", str(so)], check=True)
    path = tmp / "stack.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", (HERE / "foreign_fmu3" / "modelDescription.xml").read_text())
        z.writestr("binaries/x86_64-linux/stack.so", so.read_bytes())
    wrong = tmp / "linux64_only.fmu"
    with zipfile.ZipFile(wrong, "w") as z:
        z.writestr("modelDescription.xml", (HERE / "foreign_fmu3" / "modelDescription.xml").read_text())
        z.writestr("binaries/linux64/stack.so", so.read_bytes())
    return {"stack": path, "linux64_only": wrong}


def test_foreign_fmi3_variables_arrays_types_and_boolean_start(stack):
    assert fmi_version_of(stack["stack"]) == "3.0"
    unit = Fmu3Unit(stack["stack"], "s")
    v = unit.variables
    assert [n for n in v if n.startswith("y[")] == ["y[1,1]", "y[1,2]", "y[2,1]", "y[2,2]", "y[3,1]", "y[3,2]"]
    assert [(v[n].type, v[n].start) for n in ("gains[1]", "gains[2]", "gains[3]", "inc", "enabled")] == [
        ("Real", 1.0), ("Real", 2.0), ("Real", 3.0), ("Integer", 1.0), ("Boolean", 1.0)]
    assert {v[n].value_reference for n in v if n.startswith("y[")} == {3}
    assert unit.output_dependencies["y[2,1]"] == () and unit.output_dependencies["positive"] == ()
    unit.close()
    with pytest.raises(FmuLoadError, match=r"linux64_only.fmu: no binary for x86_64-linux; it has: linux64$"):
        Fmu3Unit(stack["linux64_only"], "s")


SCENARIO = """\
stop_time: 1.0
step_size: 0.1
components:
  stack:
    fmu: {stack}
    parameters:
      gains[2]: 5.0
      enabled: {enabled}
    inputs:
      inc: 2
  gain:
    fmu: {gain}
    parameters: {{k: 0.5}}
connections:
  - stack.n -> gain.u
  - gain.y -> stack.u
record:
  - stack.y[2,1]
  - stack.y[3,2]
  - stack.n
  - stack.positive
  - gain.y
"""


def _expected(enabled: bool, steps: int = 10):
    """stack.c's arithmetic in Python (the same double operations), Gauss-Seidel order
    stack then gain (gain.y = 0.5 * n, an Int32 into a Real, feeds stack.u at the next
    step)."""
    acc, n, g = 0.0, 0, 0.0
    rows = [(0.0, 0.0, 0, 0, 0.0)]
    for _ in range(steps):
        if enabled:
            acc += H * g
        n += 2
        y21, y32 = 5.0 * acc * 1, 3.0 * acc * 2
        g = 0.5 * n
        rows.append((y21, y32, n, int(acc > 0), g))
    return np.array(rows, dtype=float)


@pytest.mark.parametrize("enabled", [True, False])
def test_fmi3_foreign_fmu_mixed_with_an_fmi2_fmu_records_exact_values(stack, tmp_path, enabled):
    gain = build_fmu(toys.gain(k=0.5), tmp_path)
    assert fmi_version_of(gain) == "2.0"
    path = tmp_path / "s.yaml"
    path.write_text(SCENARIO.format(stack=stack["stack"], gain=gain, enabled=str(enabled).lower()))
    scenario = load_scenario(path)
    (variant,) = scenario.comparison()
    assert choose_scenario_engine(scenario, variant).name == "c"  # auto: the c engine steps FMI 3.0 too
    (run,) = run_scenario(scenario)
    rec = run.recording
    assert rec.completed and rec.names == ("stack.y[2,1]", "stack.y[3,2]", "stack.n",
                                           "stack.positive", "gain.y")
    expected = _expected(enabled)
    assert np.array_equal(rec.values, expected)
    assert (expected[-1, 0] > 0) == enabled  # the arrays carry something


def test_c_engine_takes_fmi3_and_a_failed_step_is_reported_with_the_fmus_words(stack, tmp_path):
    gain = build_fmu(toys.gain(k=0.5), tmp_path)
    path = tmp_path / "c.yaml"
    path.write_text("engine: c\n" + SCENARIO.format(stack=stack["stack"], gain=gain, enabled="true"))
    scenario = load_scenario(path)
    assert choose_scenario_engine(scenario, scenario.comparison()[0]).name == "c"
    unit = Fmu3Unit(stack["stack"], "s")
    unit.instantiate(0.0, 1.0)
    unit.set_start({"inc": 1, "gains[2]": 7.0})  # one element: the others are kept
    assert list(unit.read(["gains[1]", "gains[2]", "gains[3]"])) == [1.0, 7.0, 3.0]
    with pytest.raises(UnitError, match="'enabled' is Boolean; it takes true or false"):
        unit.set_start({"enabled": 0.5})
    with pytest.raises(UnitError, match="'y\\[1,1\\]' is an output with initial=\"calculated\"; only inputs"):
        unit.set_start({"y[1,1]": 1.0})
    unit.initialize()
    port = unit.bind(["u"], ["y[1,1]", "n", "positive"], 1.0)
    port.inputs[:] = [1000.0]
    assert port.push() == 0 and port.step(0.0, 1.0) == 3
    assert "acc exceeds 100" in unit.last_message()
    assert port.pull() == 0 and list(port.outputs) == [1000.0, 1.0, 1.0]
    unit.close()


def _uncertain(tmp_path: Path, version: str) -> Path:
    """scenarios/uncertain.yaml with every component replaced by its FMU of ``version``."""
    text = (ROOT / "scenarios" / "uncertain.yaml").read_text()
    out = default_fmu_dir()
    paths = {}

    def fmu(match):
        name = match.group(1)
        if name not in paths:
            paths[name] = build_fmu(load(name), out, fmi_version=version)
        return f"fmu: {paths[name]}"

    text = re.sub(r"component: (\w+)", fmu, text)
    text = text.replace("backend: auto", "backend: auto\nengine: python")
    path = tmp_path / f"uncertain_{version}.yaml"
    path.write_text(text)
    return path


def test_uncertain_scenario_fmi3_is_bit_identical_to_fmi2(tmp_path):
    runs = {v: run_scenario(load_scenario(_uncertain(tmp_path, v))) for v in ("2.0", "3.0")}
    assert [r.variant.name for r in runs["3.0"]] == ["cmac_sd", "cmac_smc", "rbf", "pd"]
    for r2, r3 in zip(runs["2.0"], runs["3.0"]):
        assert r2.recording.completed and r3.recording.completed
        assert r3.recording.names == r2.recording.names
        assert r3.recording.values.shape == (10001, len(r2.recording.names))
        assert np.array_equal(r3.recording.values, r2.recording.values), r3.variant.name
        assert r3.engine == "python"


def test_cosim_run_reports_array_elements(stack, tmp_path, capsys):
    from cosim.cli import main

    gain = build_fmu(toys.gain(k=0.5), tmp_path)
    path = tmp_path / "r.yaml"
    path.write_text(SCENARIO.format(stack=stack["stack"], gain=gain, enabled="true"))
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    header = (tmp_path / "out" / "r.csv").read_text().splitlines()[0]
    # a name holding a comma is quoted, so every CSV reader keeps one column per element
    assert header.startswith('time [s],"stack.y[2,1]","stack.y[3,2]",stack.n,stack.positive,gain.y')
    from cosim.report.csv import read_csv
    assert read_csv(tmp_path / "out" / "r.csv")[0][:3] == ("time", "stack.y[2,1]", "stack.y[3,2]")
    # a failed step of an FMI 3.0 unit is reported with FMI 3.0's status names
    path.write_text(SCENARIO.format(stack=stack["stack"], gain=gain, enabled="true")
                    .replace("gains[2]: 5.0", "gains[2]: 5.0e4").replace("k: 0.5", "k: 500"))
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(tmp_path / "out2")]) != 0
    err = capsys.readouterr().err
    assert "stack: step from t = 0.2 s failed with fmi3Error: fmi3DoStep: acc exceeds 100" in err
