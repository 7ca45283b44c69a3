"""scenarios/rig_identification.yaml: the rig open loop in volts runs to the end on the
fused and python engines with identical recordings, stays in its workspace, and its
encoder angles are sensitive to each parameter the fit identifies."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from cosim.scenario import load_scenario, run_scenario
from cosim.scenario.batch import fused_variant

SCENARIO = Path(__file__).resolve().parents[3] / "scenarios" / "rig_identification.yaml"
COUNT = 2 * math.pi / 4096
#: the issue's "true" offsets: J1, J2 by 20 %, Beq and tau_c by 30 %, Rm and a link mass by 10 %
OFFSETS = {"plant.J1": 1.2, "plant.J2": 1.2, "srv02.Beq": 1.3, "srv02.tau_c": 1.3,
           "srv02.Rm": 1.1, "plant.m3": 1.1}


@pytest.mark.parametrize("variant", ["prbs", "chirp"])
def test_fused_and_python_engines_give_identical_recordings_to_the_end(variant):
    scenario = dataclasses.replace(load_scenario(SCENARIO), backend="inprocess")
    runs = {}
    for engine in ("fused", "python"):
        (run,) = run_scenario(dataclasses.replace(scenario, engine=engine), only=(variant,))
        assert run.recording.completed, engine
        runs[engine] = run.recording
    a, b = runs["fused"], runs["python"]
    assert a.time[-1] == pytest.approx(10.0) and np.array_equal(a.time, b.time)
    assert a.names == b.names and np.array_equal(a.values, b.values)
    # open loop, the arm moved well and came back near its hanging pose
    for j in (1, 2):
        q = a.column(f"plant.q{j}")
        assert 0.2 < np.ptp(q) < 1.5
        assert np.max(np.abs(a.column(f"excitation.u{j}"))) <= 2.0


@pytest.mark.parametrize("variant", ["prbs", "chirp"])
def test_encoder_angles_are_sensitive_to_each_identified_parameter(variant):
    fv = fused_variant(load_scenario(SCENARIO), variant)
    nominal = {n: float(fv.P[fv.system.index(n)]) for n in OFFSETS}
    sets = [{}] + [{n: nominal[n] * 1.01} for n in OFFSETS] + [{n: nominal[n] * 0.99} for n in OFFSETS] \
        + [{n: nominal[n] * f} for n, f in OFFSETS.items()]
    recs = fv.run_batch(sets)
    assert all(r.completed for r in recs)

    k = len(OFFSETS)
    base_m = np.concatenate([recs[0].column("encoder.q1_m"), recs[0].column("encoder.q2_m")])
    S = []
    for i, name in enumerate(OFFSETS):
        up, down, true = recs[1 + i], recs[1 + k + i], recs[1 + 2 * k + i]
        q_up = np.concatenate([up.column("plant.q1"), up.column("plant.q2")])
        q_down = np.concatenate([down.column("plant.q1"), down.column("plant.q2")])
        S.append((q_up - q_down) / 0.02)  # d q / d ln(theta), central differences
        moved = np.concatenate([true.column("encoder.q1_m"), true.column("encoder.q2_m")]) - base_m
        # the true offset moves the measured angles by at least a count rms (20000 samples)
        assert np.sqrt(np.mean(moved**2)) > COUNT, name
    S = np.array(S).T
    cos = (S.T @ S) / np.outer(np.linalg.norm(S, axis=0), np.linalg.norm(S, axis=0))
    # no two parameters act alike (the fit's identifiability bound is 0.99)
    assert np.max(np.abs(cos - np.eye(k))) < 0.99
    assert np.linalg.matrix_rank(S / np.linalg.norm(S, axis=0), tol=0.05) == k
