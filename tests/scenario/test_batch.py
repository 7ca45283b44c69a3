"""The fused batch and gradient API on a real scenario: a batch row is the run that
`cosim run --variant V --set ...` gives, and gradients equal central differences."""

import dataclasses
import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from cosim.cli import main
from cosim.report import read_csv
from cosim.scenario import ScenarioError, load_scenario
from cosim.scenario.batch import fused_variant

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    """uncertain.yaml cut to 1 s, the uncertainty from 0.5 s."""
    text = (ROOT / "scenarios" / "uncertain.yaml").read_text()
    text = text.replace("stop_time: 10.0", "stop_time: 1.0").replace("{t_on: 4.0}", "{t_on: 0.5}")
    path = tmp_path_factory.mktemp("batch") / "short.yaml"
    path.write_text(text)
    return path


def test_batch_rows_equal_cosim_run_with_set(short, tmp_path):
    fv = fused_variant(load_scenario(short), "cmac_sd")
    sets = [{"controller.zeta1": 0.05, "plant.m3": 0.07}, {"controller.zeta1": 0.09, "plant.m3": 0.06},
            {"controller.lambda": 150.0}]
    recs = fv.run_batch(sets)
    from cosim.report.metrics import metric_row

    rows = [metric_row(fv.scenario.metrics, r) for r in recs]
    assert rows[0]["mse_A"] != rows[1]["mse_A"]
    for i, s in enumerate(sets):
        out = tmp_path / f"r{i}"
        args = ["run", str(short), "--variant", "cmac_sd", "--out", str(out), "--no-figures", "--quiet",
                "--engine", "python", "--backend", "inprocess"]
        for k, v in s.items():
            args += ["--set", f"{k}={v!r}"]
        assert main(args) == 0
        names, data = read_csv(out / "cmac_sd.csv")
        assert names[1:] == recs[i].names
        assert np.array_equal(data[:, 1:], recs[i].values)
        doc = json.loads((out / "metrics.json").read_text())["variants"]["cmac_sd"]
        assert rows[i] == doc["values"]


def test_gradient_of_the_tracking_cost_equals_central_differences(short):
    sc = dataclasses.replace(load_scenario(short), stop_time=0.3)
    fv = fused_variant(sc, "cmac_sd")
    h = sc.step_size

    def cost(sig, time):
        return h * (ca.sumsqr(sig["reference.q1_ref"] - sig["plant.q1"])
                    + ca.sumsqr(sig["reference.q2_ref"] - sig["plant.q2"]))

    names = ["controller.zeta1", "controller.lambda", "plant.m1"]
    J, g = fv.gradient(cost, names)

    def value(values):
        r = fv.run_batch([values])[0]
        return h * float(np.sum((r.column("reference.q1_ref") - r.column("plant.q1")) ** 2)
                         + np.sum((r.column("reference.q2_ref") - r.column("plant.q2")) ** 2))

    assert J == pytest.approx(value({}), rel=1e-12)
    for i, n in enumerate(names):
        p0 = fv.P[fv.system.index(n)]
        d = 1e-5 * abs(p0)
        fd = (value({n: p0 + d}) - value({n: p0 - d})) / (2 * d)
        assert g[i] == pytest.approx(fd, rel=1e-5), n


def test_fused_variant_refuses_what_it_cannot_fuse(short):
    with pytest.raises(ScenarioError, match="no variant 'lqr'; variants: cmac_sd, cmac_smc, rbf, pd"):
        fused_variant(load_scenario(short), "lqr")
