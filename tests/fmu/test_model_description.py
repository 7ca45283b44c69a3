"""modelDescription.xml: fmpy validation, ModelStructure, content-derived guid."""

import pytest
from fmpy.model_description import read_model_description
from fmpy.validation import validate_fmu

from cosim.build import generate_sources

from fmu_toys import accumulator, oscillator


def _md(tmp_path, component):
    src = generate_sources(component)
    (tmp_path / "modelDescription.xml").write_text(src.model_description)
    return src, tmp_path


@pytest.mark.parametrize("make", [oscillator, accumulator])
def test_model_description_validates(tmp_path, make):
    _, folder = _md(tmp_path, make())
    assert validate_fmu(str(folder)) == []


def test_model_exchange_only_for_continuous_components(tmp_path):
    _, folder = _md(tmp_path, oscillator())
    md = read_model_description(str(folder))
    assert md.modelExchange.modelIdentifier == "oscillator"
    assert md.coSimulation.modelIdentifier == "oscillator"
    assert md.modelExchange.providesDirectionalDerivative
    assert md.coSimulation.canGetAndSetFMUstate
    assert [d.variable.name for d in md.derivatives] == ["der(pos)", "der(vel)"]
    assert [d.variable.derivative.name for d in md.derivatives] == ["pos", "vel"]
    acc = {o.variable.name: sorted(v.name for v in o.dependencies) for o in md.outputs}
    assert acc["acc"] == ["F", "pos", "vel"] and acc["energy"] == ["pos", "vel"]
    files = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    assert files == ["cosim_core.c", "cosim_data.c", "cosim_fmu_state.c", "cosim_model_exchange.c",
                     "fmi2_functions.c", "oscillator_config.c", "oscillator_casadi.c"]


def test_discrete_component_is_co_simulation_only(tmp_path):
    _, folder = _md(tmp_path, accumulator())
    md = read_model_description(str(folder))
    assert md.modelExchange is None and md.coSimulation is not None
    sign = next(v for v in md.modelVariables if v.name == "sign")
    assert (sign.type, sign.start) == ("Integer", "1")


def test_guid_derives_from_content():
    a, b = generate_sources(oscillator()), generate_sources(oscillator())
    assert a.guid == b.guid and a.files == b.files
    changed = generate_sources(oscillator(max_step=5e-4))
    assert changed.guid != a.guid
    config = dict(a.files)["oscillator_config.c"]
    assert a.guid in config and a.guid in a.model_description
