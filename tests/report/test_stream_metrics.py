"""Metrics from a run's chunks equal the metrics of the whole recording, bit for bit."""

from pathlib import Path

import numpy as np
import pytest

from cosim.report.metrics import metric_row
from cosim.report.stream_metrics import MetricSink
from cosim.scenario import load_scenario
from cosim.scenario.execute import run_variant

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("chunk", [1, 100, 4096, 7919])
def test_chunked_metrics_equal_whole(chunk):
    scenario = load_scenario(ROOT / "scenarios" / "uncertain.yaml")
    rec = run_variant(scenario, "cmac_sd").recording
    whole = metric_row(scenario.metrics, rec)
    sink = MetricSink(scenario.metrics, rec.names)
    for i in range(0, len(rec.time), chunk):
        sink.append(rec.time[i:i + chunk], rec.values[i:i + chunk])
    streamed = sink.values()
    assert streamed.keys() == whole.keys() and len(whole) > 5
    for name in whole:
        assert np.float64(streamed[name]).tobytes() == np.float64(whole[name]).tobytes(), name
