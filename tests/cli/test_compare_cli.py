"""`cosim compare`: the table and verdict, exit 0 / 1 / 2, resampling said, figures."""

import numpy as np
import pytest

from cosim.cli import main
from cosim.report.writers import open_writer

T = np.round(np.arange(0.0, 1.0005, 0.001), 12)


def _write(path, t=T, bump=0.0):
    w = open_writer(path.suffix[1:], path, ("plant.q1", "plant.q2"), {"plant.q1": "rad", "plant.q2": "rad"})
    q2 = 0.2 * t + np.where((t >= 0.5) & (t < 0.52), bump, 0.0)
    w.append(t, np.column_stack([np.sin(t), q2]))
    w.close()
    return path


def test_pass_prints_the_table_and_exits_0(tmp_path, capsys):
    a, b = _write(tmp_path / "a.csv"), _write(tmp_path / "b.parquet")
    assert main(["compare", str(a), str(b)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[2] == "same time grid: 1001 points in [0, 1] s"
    assert out[3].split() == ["signal", "unit", "max", "|B-A|", "at", "(s)", "excursion", "at", "(s)", "first",
                              "out", "(s)", "verdict"]
    assert out[4].split()[:3] == ["plant.q1", "rad", "0"] and out[4].split()[-1] == "ok"
    assert out[-1] == "ok: 2 of 2 signals within tolerance"


def test_fail_names_signal_and_time_and_exits_1(tmp_path, capsys):
    a, b = _write(tmp_path / "a.csv"), _write(tmp_path / "b.csv", bump=1e-3)
    figures = tmp_path / "figs"
    assert main(["compare", str(a), str(b), "--abs", "1e-4", "--figures", str(figures)]) == 1
    captured = capsys.readouterr()
    assert captured.out.splitlines()[-1] == "FAIL: 1 of 2 signals within tolerance"
    (err,) = captured.err.splitlines()
    # the 1 mrad bump less abs 0.1 mrad less the ramp's 0.2 rad/s over the 1 ms time tolerance
    assert err.startswith("cosim: compare: plant.q2: out of tolerance from t=0.5 s; largest excursion 0.0007 at t=0.5")
    assert sorted(p.name for p in figures.iterdir()) == ["plant_q1.png", "plant_q2.png"]
    assert (figures / "plant_q2.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the 1 mrad bump passes an absolute tolerance of 2 mrad
    assert main(["compare", str(a), str(b), "--abs", "2e-3"]) == 0


def test_different_grids_are_said_and_resampled(tmp_path, capsys):
    a = _write(tmp_path / "a.csv")
    b = _write(tmp_path / "b.csv", t=np.round(np.arange(0.0005, 1.0, 0.01), 12))
    assert main(["compare", str(a), str(b), "--signals", "plant.q2"]) == 0
    out = capsys.readouterr().out
    assert "time grids differ: A interpolated linearly at B's 100 times in [0.0005, 0.9905] s" in out


@pytest.mark.parametrize("argv, message", [
    (["{d}/missing.csv", "{d}/a.csv"], "{d}/missing.csv: no such file"),
    (["{d}/a.csv", "{d}/a.csv", "--signals", "plant.q9"], "{d}/a.csv: no signal 'plant.q9'"),
    (["{d}/a.csv", "{d}/a.csv", "--map", "plant.q1"], "--map 'plant.q1': expected A_NAME=B_NAME"),
    (["{d}/a.csv", "{d}/a.csv", "--map", "plant.q1=x"], "--map plant.q1=x: no signal 'x' in B"),
    (["{d}::rbf", "{d}/a.csv"], "no variant 'rbf'"),
    (["{d}/a.csv", "{d}/a.csv", "--rel", "1.5"], "--rel 1.5: expected a fraction below 1"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, message):
    _write(tmp_path / "a.csv")
    assert main(["compare", *(x.format(d=tmp_path) for x in argv)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("cosim: compare: ") and message.format(d=tmp_path) in err[0], err
