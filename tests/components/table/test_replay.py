"""scenarios/replay.yaml: the recorded reference played by a table tracks as the
reference component does (scenarios/nominal.yaml), to within what linear interpolation
between the log's 1 ms samples allows."""

import dataclasses
from pathlib import Path

import numpy as np

from cosim.logs import read_log
from cosim.scenario import load_scenario, run_variant

SCENARIOS = Path(__file__).resolve().parents[3] / "scenarios"


def _run(path, **changes):
    sc = load_scenario(path)
    sc = dataclasses.replace(sc, stop_time=2.0, backend="inprocess", engine="fused", **changes)
    return run_variant(sc, sc.variant("cmac_sd")).recording


def test_replayed_reference_tracks_as_the_reference_component():
    log = read_log(SCENARIOS / "logs" / "reference_circle.csv")
    assert (SCENARIOS / "logs" / "reference_circle.csv").stat().st_size < 300_000
    h = float(np.diff(log.time).max())
    assert h <= 0.001 + 1e-12 and log.time[-1] >= 2.0
    # linear interpolation error bound between samples: h^2 / 8 max |d2 q_ref / dt2|
    bound = h * h / 8 * max(np.abs(log.column("ddq1_ref")).max(), np.abs(log.column("ddq2_ref")).max())
    replay = _run(SCENARIOS / "replay.yaml")
    original = _run(SCENARIOS / "nominal.yaml")
    assert replay.completed and original.completed and np.array_equal(replay.time, original.time)
    for j in (1, 2):
        ref_r, ref_o = replay.column(f"reference.q{j}_ref"), original.column(f"reference.q{j}_ref")
        assert np.abs(ref_r - ref_o).max() <= bound
        e_r = ref_r - replay.column(f"plant.q{j}")
        e_o = ref_o - original.column(f"plant.q{j}")
        assert np.abs(e_o).max() > 1e3 * bound  # the errors compared are not themselves tiny
        assert np.abs(e_r - e_o).max() <= bound, j
    tau_r, tau_o = replay.column("controller.tau1"), original.column("controller.tau1")
    assert np.abs(tau_r - tau_o).max() <= 1e-6 * np.abs(tau_o).max()
