"""The excitation's FMUs (FMI 2.0 and 3.0), built by the project's builder, give the
in-process unit's outputs bit for bit over a run."""

import numpy as np
import pytest
import yaml
from fmpy.validation import validate_fmu

from cosim.build import build_fmu
from cosim.components import load
from cosim.scenario import load_scenario, run_scenario

CASES = {
    "prbs": ({"signal": "prbs", "channels": 2, "order": 8, "seed": 77, "unit": "V"},
             {"amplitude": 1.5, "offset": 0.1, "start": 0.05, "bit_period": 0.003}),
    "chirp": ({"signal": "chirp", "sweep": "logarithmic"}, {"f0": 0.7, "f1": 40.0, "duration": 1.5}),
    "multisine": ({"signal": "multisine", "channels": 2, "harmonics": [2, 15]}, {"f_base": 2.0}),
    "steps": ({"signal": "steps", "levels": [0.3, -1.0, 2.0], "durations": [0.1, 0.2, 0.7]}, {"start": 0.1}),
}


def _record(tmp_path, name, unit):
    doc = {"name": name, "stop_time": 2.0, "step_size": 0.001, "engine": "python",
           "components": {"ex": unit}}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    (run,) = run_scenario(load_scenario(path))
    assert run.recording.completed
    return run.recording


@pytest.mark.needs_cc
@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("case", list(CASES))
def test_fmu_outputs_equal_the_in_process_unit_bit_for_bit(case, version, tmp_path):
    options, parameters = CASES[case]
    comp = load("excitation", **options)
    fmu = build_fmu(comp, tmp_path / "fmus", fmi_version=version)
    if version == "2.0":
        assert validate_fmu(str(fmu)) == []
    ref = _record(tmp_path, "inprocess", {"component": "excitation", "options": options,
                                          "parameters": parameters, "backend": "inprocess"})
    got = _record(tmp_path, "fmu", {"fmu": str(fmu), "parameters": parameters})
    names = [f"ex.{n}" for n in comp.names("outputs")]
    assert np.array_equal(ref.time, got.time)
    for n in names:
        a, b = ref.column(n), got.column(n)
        assert np.array_equal(a, b), n
        assert np.ptp(a) > 0.5, n  # the signal ran
