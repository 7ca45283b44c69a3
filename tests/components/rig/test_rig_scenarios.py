"""The rig scenarios: the reflected rotor inertia enters once, and with an ideal motor and
exact sensing the rig loop is today's torque loop to rounding."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from cosim.components.fivebar import FiveBarParameters
from cosim.components.srv02 import reflected_inertia
from cosim.scenario import load_scenario, run_scenario

SCENARIOS = Path(__file__).resolve().parents[3] / "scenarios"
RIG = ("rig_nominal", "rig_uncertain")


def _read(name):
    return yaml.safe_load((SCENARIOS / f"{name}.yaml").read_text())


def _run(doc, tmp_path, name, variant="cmac_sd"):
    doc = dict(doc, stop_time=2.0, backend="inprocess")
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    (run,) = run_scenario(load_scenario(path), only=(variant,))
    assert run.recording.completed
    return run.recording


@pytest.mark.parametrize("name", RIG)
def test_rotor_inertia_is_added_once_to_the_motor_side_links(name):
    doc = _read(name)
    plant = doc["components"]["plant"]["parameters"]
    link = FiveBarParameters()
    assert plant["J1"] == plant["J2"] == link.J1 + reflected_inertia()
    assert link.J1 == link.J2  # the defaults the sum starts from
    assert "J3" not in plant and "J4" not in plant  # the distal links carry no motor
    assert plant["Lm1"] == plant["Lm2"] == 0.0       # srv02 models the motor's damping
    # nothing else in the loop carries a rotor inertia
    for unit, spec in doc["components"].items():
        if unit != "plant":
            assert not any(k.startswith("J") for k in (spec.get("parameters") or {}))
    # the encoder's sample period is the communication step
    assert doc["components"]["encoder"].get("parameters", {}).get("T_s", 1e-3) == doc["step_size"]


def _ideal_rig(doc):
    """Motor ideal (Kg km = 0, Beq = tau_c = 0, Jm = 0 with Lm back at the plant default),
    quantisation off, the rate taken from the plant instead of the filtered derivative."""
    comps = dict(doc["components"])
    comps["plant"] = {k: v for k, v in comps["plant"].items() if k != "parameters"}
    comps["srv02"] = dict(comps["srv02"], parameters={"km": 0.0, "Beq": 0.0, "tau_c": 0.0})
    comps["encoder"] = dict(comps["encoder"], parameters={"quantised": 0.0})
    swap = {f"encoder.dq{j}_m -> controller.dq{j}": f"plant.dq{j} -> controller.dq{j}" for j in (1, 2)}
    connections = [swap.get(c, c) for c in doc["connections"]]
    assert connections != doc["connections"]
    return dict(doc, components=comps, connections=connections)


@pytest.mark.parametrize("rig, torque", [("rig_uncertain", "uncertain")])
def test_ideal_rig_reduces_to_the_torque_loop(rig, torque, tmp_path):
    ideal = _run(_ideal_rig(_read(rig)), tmp_path, rig)
    ref = _run(_read(torque), tmp_path, torque)
    assert np.array_equal(ideal.time, ref.time)
    for name in ("plant.q1", "plant.q2", "plant.x", "plant.y"):
        assert np.max(np.abs(ideal.column(name) - ref.column(name))) < 1e-12, name
    for j in (1, 2):
        tau = ref.column(f"controller.tau{j}")
        assert np.max(np.abs(ideal.column(f"srv02.tau{j}") - tau)) < 1e-12
        assert np.array_equal(ideal.column(f"encoder.q{j}_m"), ideal.column(f"plant.q{j}"))
        assert np.max(np.abs(tau)) > 0.05  # the loop did work
    # and the real rig is a different loop: quantisation and the motor move the result
    real = _run(_read(rig), tmp_path, rig + "_real")
    assert np.max(np.abs(real.column("plant.q1") - ref.column("plant.q1"))) > 1e-4
