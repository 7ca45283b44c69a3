"""Signal baselines (``cosim.regression_signals``): the selection, the stored file, and what
the signal check catches that the metric check lets through."""

import dataclasses
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from cosim.regression import DEFAULT_TOLERANCES, compare_items
from cosim.regression_signals import (
    SignalBaseline, SignalSelection, baseline_from_runs, changes, check_signals, load_selection,
    load_signal_baseline, write_signal_baseline,
)
from cosim.report import metrics_document
from cosim.scenario import ScenarioError, load_scenario, run_scenario
from scenario_yaml import tiny_pd_loop, write_scenario

ROOT = Path(__file__).resolve().parents[1]
ONLY = ("cmac_sd", "pd")

# A user reference (module:function beside the scenario): the project's circle with its
# phase run backwards (a reversed circle) or 10 ms ahead (a shifted reference).
REVREF = '''\
import cosim.components.reference as R


def _with_phase(fn):
    orig = R._phase
    R._phase = lambda t, P: fn(orig, t, P)
    try:
        return R.component()
    finally:
        R._phase = orig


def reversed_circle():
    return _with_phase(lambda orig, t, P: 2 * P["phase0"] - orig(t, P))


def shifted_10ms():
    return _with_phase(lambda orig, t, P: orig(t + 0.010, P))
'''


@pytest.fixture(scope="module")
def nominal(tmp_path_factory):
    """nominal.yaml's cmac_sd and PD (10 s): the scenario, its runs, metrics, baseline."""
    folder = tmp_path_factory.mktemp("nominal")
    text = (ROOT / "scenarios" / "nominal.yaml").read_text()
    (folder / "nominal.yaml").write_text(text)
    (folder / "revref.py").write_text(REVREF)
    for kind in ("reversed_circle", "shifted_10ms"):
        changed = text.replace("    component: reference ", f"    component: revref:{kind} ")
        assert changed != text
        (folder / f"{kind}.yaml").write_text(changed)
    scenario = load_scenario(folder / "nominal.yaml")
    runs = run_scenario(scenario, only=ONLY)
    selection = load_selection(scenario)
    return folder, scenario, runs, metrics_document(scenario.name, runs, scenario.metrics), \
        baseline_from_runs(scenario.name, runs, selection), selection


def _failed(checked):
    return [i for i, _ in checked if not i.passed]


def test_the_run_holds_against_its_own_baseline(nominal):
    _, scenario, runs, doc, baseline, selection = nominal
    checked = check_signals(scenario.name, runs, baseline, selection)
    assert len(checked) == sum(len(v) for v in baseline.values.values()) == 40  # every recorded signal
    assert not _failed(checked)
    assert all(i.values["max_error"] == 0.0 for i, _ in checked)  # the same run: the same numbers


def test_a_small_time_shift_of_one_baseline_signal_fails_the_signal_check_only(nominal):
    """The stored plant.q1 of cmac_sd lags 5 ms: every metric still matches (they are the
    run's, unchanged), the signal check names variant, signal and the first time."""
    _, scenario, runs, doc, baseline, selection = nominal
    run = runs[0]
    q1 = run.recording.values[:, run.recording.names.index("plant.q1")]
    t = np.asarray(run.recording.time)
    values = {v: dict(s) for v, s in baseline.values.items()}
    values["cmac_sd"]["plant.q1"] = np.interp(baseline.time - 0.005, t, q1)
    moved = dataclasses.replace(baseline, values=values)
    assert all(i.passed for i in compare_items(scenario.name, doc, doc, DEFAULT_TOLERANCES))
    bad = _failed(check_signals(scenario.name, runs, moved, selection))
    assert [(i.variant, i.name) for i in bad] == [("cmac_sd", "plant.q1")]
    item = bad[0]
    assert item.message.startswith("nominal / cmac_sd / plant.q1: out of tolerance from t=")
    # independent of the tube's code: the dense run against q1 over [t-6 ms, t-4 ms]
    tol = item.values["abs"] + item.values["rel"] * np.abs(q1)
    lag = [np.interp(t - d, t, q1) for d in np.arange(0.004, 0.00601, 0.0005)]
    outside = np.maximum(np.min(lag, axis=0) - q1, q1 - np.max(lag, axis=0)) - tol
    kept = np.isin(np.round(t, 9), np.round(baseline.time, 9))
    assert item.values["max_excursion"] == pytest.approx(np.max(outside[kept]), rel=0.05)
    first = t[kept][np.argmax(outside[kept] > 0.1 * np.max(outside[kept]))]
    assert item.values["first_failure"] <= first


def test_a_local_oscillation_that_averages_out_passes_every_metric_but_not_the_signal_check(nominal):
    """40 Hz, 10 urad on plant.q1 for 0.1 s (4 whole periods: mean zero) where q1 turns
    (dq1 = 0, so the 1 ms time tolerance widens the tube by little there): the 28 metrics
    move by less than their tolerance (rel 1e-6), the tube names q1 and the time."""
    _, scenario, runs, doc, baseline, selection = nominal
    run = runs[0]
    rec = run.recording
    t = np.asarray(rec.time)
    dq1 = np.abs(rec.values[:, rec.names.index("plant.dq1")])
    late = (t > 5.0) & (t < 9.0)
    t0 = round(float(t[late][np.argmin(dq1[late])]) - 0.05, 3)
    on = (t >= t0 - 1e-9) & (t < t0 + 0.1 - 1e-9)
    wobble = np.where(on, 1e-5 * np.sin(2 * np.pi * 40 * (t - t0)), 0.0)
    assert on.sum() == 100 and abs(wobble.sum()) < 1e-9 * np.abs(wobble).sum()
    values = rec.values.copy()
    values[:, rec.names.index("plant.q1")] += wobble
    changed = [dataclasses.replace(run, recording=dataclasses.replace(rec, values=values)), runs[1]]
    now = metrics_document(scenario.name, changed, scenario.metrics)
    metric_items = compare_items(scenario.name, now, doc, DEFAULT_TOLERANCES)
    assert len(metric_items) == 28 and all(i.passed for i in metric_items)
    bad = _failed(check_signals(scenario.name, changed, baseline, selection))
    assert [(i.variant, i.name) for i in bad] == [("cmac_sd", "plant.q1")]
    assert t0 <= bad[0].values["first_failure"] <= bad[0].values["at"] <= t0 + 0.1  # inside the wobble
    assert bad[0].values["max_excursion"] < 1e-5


@pytest.mark.parametrize("kind", ["reversed_circle", "shifted_10ms"])
def test_a_reversed_circle_or_a_10_ms_shift_fails_the_signal_check(nominal, kind):
    """Measured: both also fail the metric check at its default rel 1e-6. The reversed
    circle (this robot is symmetric about x = L5/2) only swaps joint A's and B's metrics:
    the path-error metrics hold; the 10 ms shift moves every metric by under 1 %, so a
    metric tolerance of 1 % lets it through."""
    folder, scenario, runs, doc, baseline, selection = nominal
    other = load_scenario(folder / f"{kind}.yaml")
    moved = run_scenario(other, only=ONLY)
    now = metrics_document(scenario.name, moved, scenario.metrics)
    metric_bad = {(i.variant, i.name) for i in compare_items(scenario.name, now, doc, DEFAULT_TOLERANCES)
                  if not i.passed}
    loose = {k: {"rel": 1e-2, "abs": 1e-12} for k in ("default", *DEFAULT_TOLERANCES)}
    loose_bad = [i for i in compare_items(scenario.name, now, doc, loose) if not i.passed]
    bad = _failed(check_signals(scenario.name, moved, baseline, selection))
    names = {(i.variant, i.name) for i in bad}
    assert {("cmac_sd", "plant.q1"), ("pd", "plant.q1"), ("cmac_sd", "controller.tau1")} <= names
    q1 = next(i for i in bad if (i.variant, i.name) == ("cmac_sd", "plant.q1"))
    assert q1.values["first_failure"] < 0.5 and q1.values["max_excursion"] > 1e-3  # rad: mrad off
    assert "from t=" in q1.message and " at t=" in q1.message
    if kind == "reversed_circle":
        assert ("cmac_sd", "mse_A") in metric_bad and ("cmac_sd", "rms_path_error") not in metric_bad
        assert ("cmac_sd", "plant.y") not in names  # the mirror image has the same height
        assert loose_bad
    else:
        assert ("cmac_sd", "mse_A") in metric_bad
        assert not loose_bad


def test_regress_section_selects_signals_tolerances_and_decimation(tmp_path):
    text = tiny_pd_loop() + ("regress:\n  signals:\n    - plant.q1\n    - controller.tau1: {abs: 0.5, time: 0.004}\n"
                            "  every: 5\n")
    s = load_scenario(write_scenario(tmp_path, text, "tiny.yaml"))
    sel = load_selection(s)
    assert sel.signals == ("plant.q1", "controller.tau1") and sel.every == 5
    assert sel.tolerance("controller.tau1", "N.m").abs == 0.5
    assert sel.tolerance("controller.tau1", "N.m").time == 0.004
    assert sel.tolerance("plant.q1", "rad").abs == 1e-6
    runs = run_scenario(s)
    b = baseline_from_runs(s.name, runs, sel)
    assert list(b.values["pd"]) == ["plant.q1", "controller.tau1"]
    assert len(b.time) == 11 and b.time[-1] == runs[0].recording.time[-1]  # 0, 5 ms, ..., 50 ms
    path = write_signal_baseline(tmp_path / "tiny.signals.parquet", b)
    schema = pq.read_schema(path)
    assert schema.names == ["time [s]", "pd/plant.q1 [rad]", "pd/controller.tau1 [N.m]"]
    back = load_signal_baseline(path)
    assert back.every == 5 and np.array_equal(back.values["pd"]["plant.q1"], b.values["pd"]["plant.q1"])
    rec = runs[0].recording
    assert np.array_equal(back.values["pd"]["plant.q1"], rec.values[::5, rec.names.index("plant.q1")])


@pytest.mark.parametrize("section, message", [
    ("regress:\n  signal: [plant.q1]\n", "regress.signal: unknown key 'signal'"),
    ("regress:\n  every: 0\n", "regress.every: expected a whole number >= 1"),
    ("regress:\n  signals: [q1]\n", "regress.signals[0]: expected unit.variable, got 'q1'"),
    ("regress:\n  signals:\n    - plant.q1: {rel: 2}\n", "regress.signals[0].plant.q1.rel: expected a fraction"),
    ("regress:\n  signals:\n    - plant.q1: {lag: 2}\n", "unknown key 'lag'"),
])
def test_a_bad_regress_section_is_one_line_naming_file_line_and_key(tmp_path, section, message):
    s = load_scenario(write_scenario(tmp_path, tiny_pd_loop() + section, "tiny.yaml"))
    with pytest.raises(ScenarioError) as err:
        load_selection(s)
    text = str(err.value)
    assert len(text.splitlines()) == 1 and "tiny.yaml:" in text and message in text, text


def test_changes_name_added_removed_and_the_largest_change():
    t = np.array([0.0, 1.0, 2.0])
    old = SignalBaseline(t, {"v": {"a.x": np.zeros(3), "a.y": np.ones(3)}}, {"a.x": "rad", "a.y": ""}, 1)
    new = SignalBaseline(t, {"v": {"a.x": np.array([0.0, 0.3, 0.1]), "a.z": np.ones(3)}, "w": {"a.x": t}},
                         {"a.x": "rad", "a.z": ""}, 1)
    lines = changes(old, new)
    assert "v / a.y: removed" in lines and "v / a.z: added" in lines and "w: variant added (1 signals)" in lines
    assert "v / a.x: changed by up to 0.3 rad (t=1 s)" in lines
    assert changes(new, new) == []
    assert changes(None, new)[0].startswith("new signal baseline: 3 signals of 2 variants")


def test_selection_defaults_to_the_record_list():
    s = load_scenario(ROOT / "scenarios" / "replay.yaml")
    assert load_selection(s) == SignalSelection(tuple(str(e) for e, _ in s.record))


def test_project_signal_baselines_exist_and_stay_under_10_mb():
    import json

    folder = ROOT / "scenarios" / "baselines"
    total = 0
    for path in sorted(folder.glob("*.json")):
        name = json.loads(path.read_text())["signals"]
        assert name == f"{path.stem}.signals.parquet"
        stored = load_signal_baseline(folder / name)
        assert stored.every == 10 and stored.values and all(stored.values.values())
        total += (folder / name).stat().st_size + path.stat().st_size
    assert total < 10e6, total
