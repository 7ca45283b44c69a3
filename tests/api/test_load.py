"""cosim.load_results: a results folder read back equals the run that wrote it."""

import json

import numpy as np
import pytest

import cosim
from cosim.cli import main
from cosim.errors import CosimError


def test_a_folder_from_cosim_run_reads_back_equal_to_cosim_run(short, tmp_path):
    out = tmp_path / "out"
    assert main(["run", str(short), "--out", str(out), "--engine", "python", "--set", "controller.Kd=0.6",
                 "--quiet", "--no-figures"]) == 0
    loaded = cosim.load_results(out)
    ran = cosim.run(short, engine="python", set={"controller.Kd": 0.6})
    assert loaded == ran
    assert loaded["stiff"].label == "PD <Kp=400>" and loaded["pd"].units["plant.dq1"] == "rad/s"
    # == can fail: another Kd records other torques
    other = cosim.run(short, engine="python", set={"controller.Kd": 0.7})
    assert other != ran and other["pd"] != ran["pd"] and other["pd"].metrics != ran["pd"].metrics


def test_run_with_out_writes_the_folder_it_returns(short, tmp_path):
    ran = cosim.run(short, variants="pd", engine="python", out=tmp_path / "out")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["metrics.json", "pd.csv", "report.html", "run.json",
                                                                  "table.txt"]
    loaded = cosim.load_results(tmp_path / "out")
    assert loaded == ran and list(loaded) == ["pd"]
    # the CSV's doubles are the recorded ones, bit for bit
    np.testing.assert_array_equal(loaded["pd"]["plant.q1"], ran["pd"]["plant.q1"])
    assert loaded["pd"].wall_time == round(ran["pd"].wall_time, 3)


def test_a_nan_metric_reads_back_as_nan(short, tmp_path):
    # a window with no sample gives NaN, written as null
    text = short.read_text().replace("rms_tau_A: {rms: controller.tau1}",
                                     "rms_tau_A: {rms: controller.tau1}\n  late: {rms: controller.tau1, from: 9.0}")
    short.write_text(text)
    ran = cosim.run(short, variants="pd", engine="python", out=tmp_path / "out")
    assert np.isnan(ran["pd"].metrics["late"])
    assert json.loads((tmp_path / "out" / "metrics.json").read_text())["variants"]["pd"]["values"]["late"] is None
    assert cosim.load_results(tmp_path / "out") == ran


def test_a_folder_without_signal_units_reads_them_from_the_csv_header_or_empty(short, tmp_path):
    out = tmp_path / "out"
    ran = cosim.run(short, variants="pd", engine="python", out=out)
    info = json.loads((out / "run.json").read_text())
    del info["variants"]["pd"]["signal_units"]
    (out / "run.json").write_text(json.dumps(info))
    assert cosim.load_results(out)["pd"].units == ran["pd"].units and ran["pd"].units["plant.q1"] == "rad"
    # an older CSV: plain names, no units anywhere
    lines = (out / "pd.csv").read_text().split("\n")
    lines[0] = ",".join(c.split(" [")[0] for c in lines[0].split(","))
    (out / "pd.csv").write_text("\n".join(lines))
    loaded = cosim.load_results(out)
    assert set(loaded["pd"].units.values()) == {""} and loaded["pd"].signals.keys() == ran["pd"].signals.keys()
    assert np.array_equal(loaded["pd"].signals["plant.q1"], ran["pd"].signals["plant.q1"])


def test_a_missing_folder_or_file_is_named(short, tmp_path):
    with pytest.raises(FileNotFoundError, match=r"nothing: no such results folder$") as caught:
        cosim.load_results(tmp_path / "nothing")
    assert isinstance(caught.value, CosimError)
    out = tmp_path / "out"
    cosim.run(short, engine="python", out=out)
    (out / "stiff.csv").unlink()
    with pytest.raises(CosimError, match=r"stiff.csv: missing \(run.json lists variant 'stiff'\)$"):
        cosim.load_results(out)
    (out / "metrics.json").unlink()
    with pytest.raises(CosimError, match=r"metrics.json: missing"):
        cosim.load_results(out)
    (out / "run.json").write_text("{not json")
    with pytest.raises(CosimError, match=r"run.json: cannot be read"):
        cosim.load_results(out)
