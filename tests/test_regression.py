"""``cosim.regression`` without the command line: tolerances, comparison, baseline I/O."""

import json

import pytest

from cosim.regression import (
    DEFAULT_TOLERANCES, BaselineError, baseline_path, compare, load_baseline, tolerance,
    write_baseline,
)


def _doc(values, completed=True, reducer="mean"):
    return {"scenario": "s", "metrics": {m: {"reducer": reducer} for v in values.values() for m in v},
            "variants": {v: {"completed": completed, "values": dict(vals)} for v, vals in values.items()}}


def test_tolerance_by_metric_then_reducer_then_default():
    t = {"default": {"rel": 1.0}, "max": {"rel": 2.0}, "e_max": {"rel": 3.0, "abs": 0.5}}
    assert tolerance(t, "e_max", "max") == (3.0, 0.5)
    assert tolerance(t, "other", "max") == (2.0, 0.0)
    assert tolerance(t, "other", "mean") == (1.0, 0.0)
    assert tolerance({}, "other", "mean") == (1e-6, 1e-12)
    assert tolerance(DEFAULT_TOLERANCES, "x", "total_variation_rate") == (1e-3, 1e-9)


def test_compare_names_scenario_variant_and_metric():
    base = _doc({"a": {"e": 1.0, "f": 2.0, "g": None}, "b": {"e": 1.0}})
    assert compare("s", _doc({"a": {"e": 1.0 + 1e-7, "f": 2.0, "g": float("nan")}, "b": {"e": 1.0}}),
                   base, DEFAULT_TOLERANCES) == []
    lines = compare("s", _doc({"a": {"e": 1.1, "g": 0.0, "h": 1.0}}), base, DEFAULT_TOLERANCES)
    assert lines == [
        "s / b: variant missing from the run",
        "s / a / e: 1.1, baseline 1 (differs by 0.1; tolerance rel 1e-06, abs 1e-12)",
        "s / a / f: metric missing from the run",
        "s / a / g: 0.0, baseline None",
        "s / a / h: not in the baseline (run cosim regress --update)",
    ]
    failed = _doc({"a": {"e": 1.0, "f": 2.0, "g": None}, "b": {"e": 1.0}}, completed=False)
    failed["variants"]["a"]["failure"] = "plant: fmi2Error at t = 1"
    assert "s / a: run failed: plant: fmi2Error at t = 1" in compare("s", failed, base, DEFAULT_TOLERANCES)


def test_write_then_load_round_trip(tmp_path):
    path = baseline_path(tmp_path / "x.yaml", "x")
    assert path == tmp_path / "baselines" / "x.json"
    metrics = _doc({"a": {"e": 1.5}})
    write_baseline(path, tmp_path / "x.yaml", DEFAULT_TOLERANCES, metrics)
    doc = load_baseline(path)
    assert doc["scenario"] == "../x.yaml" and doc["metrics"] == metrics
    assert doc["tolerances"] == {k: dict(v) for k, v in DEFAULT_TOLERANCES.items()}
    assert baseline_path("a/x.yaml", "x", tmp_path / "b") == tmp_path / "b" / "x.json"


@pytest.mark.parametrize("text, message", [
    (None, "baseline not found"),
    ("{", ":1: malformed baseline JSON"),
    ('{"scenario": "x"}', "baseline has no 'metrics' key"),
    ('{"scenario": "x", "metrics": {"variants": []}}', "metrics.variants: expected a mapping"),
    ('{"scenario": "x", "metrics": {"variants": {"a": {"values": {"e": true}}}}}',
     "metrics.variants.a.values.e: expected a number or null, got True"),
])
def test_load_refuses_with_one_line_naming_the_file(tmp_path, text, message):
    path = tmp_path / "b.json"
    if text is not None:
        path.write_text(text)
    with pytest.raises(BaselineError) as info:
        load_baseline(path)
    assert str(info.value).startswith(str(path)) and message in str(info.value)
    assert "\n" not in str(info.value)


def test_check_runs_scores_the_runs_against_the_baseline():
    import numpy as np

    from cosim.master import Recording
    from cosim.regression import check_runs
    from cosim.scenario import MetricSpec, MetricsSpec, Variant, VariantRun
    from cosim.signals import parse_expression

    t = np.linspace(0.0, 1.0, 11)
    rec = Recording(("u.y",), t, (2 * t)[:, None])
    runs = [VariantRun(Variant("v", "V"), rec)]
    spec = MetricsSpec((MetricSpec("peak", "max", parse_expression("u.y")),
                        MetricSpec("avg", "mean", parse_expression("u.y"))))
    baseline = {"scenario": "x", "metrics": _doc({"v": {"peak": 2.0, "avg": 1.0}})}
    baseline["metrics"]["metrics"]["peak"]["reducer"] = "max"
    assert check_runs("s", runs, spec, baseline) == []
    baseline["metrics"]["variants"]["v"]["values"]["peak"] = 2.0001   # within max's 1e-4
    baseline["metrics"]["variants"]["v"]["values"]["avg"] = 1.0001    # not within 1e-6
    assert [line.split(":")[0] for line in check_runs("s", runs, spec, baseline)] == ["s / v / avg"]
