"""rig_figures: the voltage table against hand-computed values of a synthetic results folder."""

import json
import math

import numpy as np
import pytest

from cosim.analysis.rig_figures import (
    RIG_COLUMNS,
    TABLE_HEADER,
    main,
    read_results,
    voltage_table,
    write_rig_figures,
)


def _write(folder, name, columns):
    names = ["time"] + list(columns)
    n = len(next(iter(columns.values())))
    data = np.column_stack([np.arange(n) * 1e-3] + [columns[c] for c in columns])
    lines = [",".join(names)] + [",".join(repr(float(v)) for v in row) for row in data]
    (folder / f"{name}.csv").write_text("\n".join(lines) + "\n")


def _synthetic(n=2001):
    t = np.arange(n) * 1e-3
    c = {name: np.zeros(n) for name in RIG_COLUMNS}
    for j, offset in ((1, 1e-3), (2, -2e-3)):
        c[f"reference.q{j}_ref"] = 1.0 + 0.1 * np.sin(t)
        c[f"plant.q{j}"] = c[f"reference.q{j}_ref"] - 0.5 * offset
        c[f"encoder.q{j}_m"] = c[f"reference.q{j}_ref"] - offset
    c["voltage.v1"] = np.clip(12.0 * np.sin(2 * math.pi * t), -10.0, 10.0)
    c["voltage.v2"] = np.full(n, -3.0)
    return c


def test_table_matches_hand_computed_values(tmp_path):
    c = _synthetic()
    _write(tmp_path, "pd", c)
    (tmp_path / "metrics.json").write_text(json.dumps({"variants": ["pd"]}))
    rows = {r[1]: dict(zip(TABLE_HEADER, r)) for r in voltage_table(read_results(tmp_path))}
    assert rows["A"]["e_meas (1e-3 rad)"] == pytest.approx(1.0, rel=1e-9)
    assert rows["A"]["e_true (1e-3 rad)"] == pytest.approx(0.5, rel=1e-9)
    assert rows["B"]["mse_meas (1e-3 rad^2)"] == pytest.approx(4e-3, rel=1e-9)
    assert rows["A"]["peak |v| (V)"] == 10.0
    assert rows["A"]["rms v (V)"] == pytest.approx(math.sqrt(np.mean(c["voltage.v1"] ** 2)), rel=1e-12)
    # 12 sin(2 pi t) clipped at 10 V over 2 s: the fraction of time above 10/12 in |sin|
    assert rows["A"]["at limit"] == pytest.approx(1 - 2 * math.asin(10 / 12) / math.pi, abs=2e-3)
    assert rows["B"]["TV v (V/s)"] == 0.0 and rows["B"]["rms v (V)"] == 3.0
    files = write_rig_figures(tmp_path, tmp_path / "out")
    assert sorted(f.name for f in files) == sorted(
        ["rig_joints.png", "rig_errors.png", "rig_voltage.png", "rig_path.png", "rig_table.csv", "rig_table.md"])
    assert all(f.stat().st_size > 0 for f in files)


def test_a_folder_that_is_not_a_rig_run_is_one_line_and_exit_1(tmp_path, capsys):
    c = _synthetic(10)
    del c["voltage.v2"]
    _write(tmp_path, "pd", c)
    assert main([str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "voltage.v2" in err and "pd.csv" in err
    assert main([str(tmp_path / "nowhere")]) == 1
