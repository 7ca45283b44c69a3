"""``cosim.signals.compare``: results of our writers, fmpy, OMSimulator and Simulink read,
matched by name (or a mapping), resampled where the grids differ, checked in the tube."""

import numpy as np
import pytest
import scipy.io

from cosim.errors import CosimError
from cosim.report.writers import open_writer
from cosim.signals.compare import CompareError, compare_results, load_result

T = np.round(np.arange(0.0, 2.0005, 0.001), 12)
NAMES = ("plant.q1", "controller.tau1")
UNITS = {"plant.q1": "rad", "controller.tau1": "N.m"}


def _signals(t, shift=0.0):
    return np.column_stack([0.3 * np.sin(2 * np.pi * (t - shift)), 0.1 * np.cos(3 * (t - shift))])


def _ours(path, fmt, t=T, shift=0.0):
    w = open_writer(fmt, path, NAMES, UNITS)
    w.append(t, _signals(t, shift))
    w.close()
    return path


def _fmpy_csv(path, t=T, shift=0.0):
    from fmpy.util import write_csv

    v = _signals(t, shift)
    result = np.array(list(zip(t, v[:, 0], v[:, 1])),
                      dtype=[("time", float), ("plant.q1", float), ("controller.tau1", float)])
    write_csv(str(path), result)
    return path


def _omsimulator_csv(path, t=T, shift=0.0):
    v = _signals(t, shift)
    lines = ["time,model.root.plant.q1,model.root.controller.tau1"]
    lines += [f"{a:.12g},{b:.12g},{c:.12g}" for a, b, c in zip(t, v[:, 0], v[:, 1])]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("fmt", ["csv", "parquet", "mat"])
def test_our_formats_read_back_with_names_and_units(tmp_path, fmt):
    r = load_result(_ours(tmp_path / f"cmac_sd.{fmt}", fmt))
    assert list(r.signals) == list(NAMES) and dict(r.units) == UNITS
    np.testing.assert_array_equal(r.signals["plant.q1"], _signals(T)[:, 0])
    assert load_result(f"{tmp_path}::cmac_sd").source == r.source  # DIR::VARIANT
    assert load_result(tmp_path).source == r.source                 # a folder of one result


def test_fmpy_csv_against_ours_passes_and_a_shift_fails_naming_signal_and_time(tmp_path):
    ours = load_result(_ours(tmp_path / "a.csv", "csv"))
    header = (_fmpy_csv(tmp_path / "b.csv")).read_text().splitlines()[0]
    assert header == '"time","plant.q1","controller.tau1"'  # as fmpy writes it
    same = compare_results(ours, load_result(tmp_path / "b.csv"))
    assert same.passed and not same.resampled and [r.name for r in same.results] == list(NAMES)
    assert max(r.max_error for r in same.results) < 1e-15  # fmpy's %.16g text
    late = compare_results(ours, load_result(_fmpy_csv(tmp_path / "c.csv", shift=0.01)))
    bad = {r.name: r for r in late.results if not r.passed}
    assert set(bad) == set(NAMES)
    q1 = bad["plant.q1"]
    assert q1.first_failure == 0.0
    # past the start (where A has no past to lag into): 0.3 sin(2 pi t) lagging 10 ms, 1 ms
    # of it forgiven, is out by up to 0.3 * 2 sin(pi * 0.009) less the 1e-6 rad tolerance
    later = q1.time > 0.02
    excursion = np.maximum(q1.lower - q1.run, q1.run - q1.upper)[later]
    assert excursion.max() == pytest.approx(0.3 * 2 * np.sin(np.pi * 0.009) - 1e-6, rel=1e-3)


def test_omsimulator_csv_matched_by_a_mapping_on_another_grid(tmp_path):
    ours = load_result(_ours(tmp_path / "a.parquet", "parquet"))
    t_b = np.round(np.arange(0.0005, 2.0, 0.002), 12)  # between A's samples
    b = load_result(_omsimulator_csv(tmp_path / "oms.csv", t_b))
    with pytest.raises(CompareError, match="no signal in common"):
        compare_results(ours, b)
    mapping = {"plant.q1": "model.root.plant.q1", "controller.tau1": "model.root.controller.tau1"}
    c = compare_results(ours, b, mapping=mapping)
    assert c.resampled and c.points == len(t_b) and c.passed  # A interpolated linearly at B's times
    # without the time tolerance the interpolation error of A (h^2/8 |q1''| ~ 1.5e-6) shows
    strict = compare_results(ours, b, mapping=mapping, tolerance={"time": 0.0, "abs": 1e-7})
    assert not strict.passed
    assert compare_results(ours, b, ["plant.q1"], mapping).results[0].name == "plant.q1=model.root.plant.q1"


def test_simulink_mat_time_vector_and_structure_with_time(tmp_path):
    v = _signals(T)
    scipy.io.savemat(tmp_path / "vectors.mat", {"tout": T[:, None], "q1": v[:, :1], "tau1": v[:, 1:]})
    vec = load_result(tmp_path / "vectors.mat")
    assert set(vec.signals) == {"q1", "tau1"}
    struct = {"time": T[:, None], "signals": {"values": v, "label": np.array(["q1", "tau1"], dtype=object),
                                              "dimensions": 2}}
    scipy.io.savemat(tmp_path / "struct.mat", {"logs": struct})
    st = load_result(tmp_path / "struct.mat")
    assert set(st.signals) == {"logs.q1", "logs.tau1"}
    ours = load_result(_ours(tmp_path / "a.mat", "mat"))
    c = compare_results(ours, st, mapping={"plant.q1": "logs.q1", "controller.tau1": "logs.tau1"})
    assert c.passed and not c.resampled
    v2 = v.copy()
    v2[1500:1520, 1] += 1e-3  # a 20 ms glitch at 1.5 s
    scipy.io.savemat(tmp_path / "glitch.mat", {"tout": T, "q1": v2[:, 0], "tau1": v2[:, 1]})
    g = compare_results(ours, load_result(tmp_path / "glitch.mat"), mapping={"plant.q1": "q1", "controller.tau1": "tau1"})
    (bad,) = [r for r in g.results if not r.passed]
    assert bad.name == "controller.tau1=tau1" and bad.first_failure == pytest.approx(1.5)


@pytest.mark.parametrize("make, message", [
    (lambda p: p.write_text("a,b\n1,2\n2,3\n"), "no time column; it has a, b"),
    (lambda p: p.write_text("time,a\n0,1\n0,2\n"), "not strictly increasing"),
    (lambda p: p.write_text("time,a\n0,1\n1,x\n"), "line 3, column 'a': 'x' is not a number"),
    (lambda p: p.write_text("time\n0\n1\n"), "no signals besides the time"),
])
def test_bad_files_are_one_line_naming_the_file(tmp_path, make, message):
    p = tmp_path / "bad.csv"
    make(p)
    with pytest.raises(CompareError) as err:
        load_result(p)
    assert isinstance(err.value, CosimError) and str(p) in str(err.value) and message in str(err.value)
    assert len(str(err.value).splitlines()) == 1


def test_bad_names_and_picks_name_them(tmp_path):
    a = load_result(_ours(tmp_path / "x.csv", "csv"))
    _ours(tmp_path / "y.csv", "csv")
    with pytest.raises(CompareError, match=r"--map plant.q9=q1: no signal 'plant.q9' in A"):
        compare_results(a, a, mapping={"plant.q9": "q1"})
    with pytest.raises(CompareError, match=r"no signal 'plant.q7'"):
        compare_results(a, a, ["plant.q7"])
    with pytest.raises(CompareError, match=r"a folder of 2 results; pick one: .*::x, .*::y"):
        load_result(tmp_path)
    with pytest.raises(CompareError, match=r"no variant 'pd'.*it has x, y"):
        load_result(f"{tmp_path}::pd")


def test_only_in_lists_the_signals_without_a_counterpart_not_those_left_out_by_choice(tmp_path):
    ours = load_result(_ours(tmp_path / "a.csv", "csv"))
    t_b = T
    v = _signals(t_b)
    lines = ["time,plant.q1,extra.z"] + [f"{float(a)!r},{float(b)!r},0" for a, b in zip(t_b, v[:, 0])]
    (tmp_path / "b.csv").write_text("\n".join(lines) + "\n")
    c = compare_results(ours, load_result(tmp_path / "b.csv"), ["plant.q1"])
    assert [r.name for r in c.results] == ["plant.q1"] and c.passed
    assert c.only_a == ("controller.tau1",) and c.only_b == ("extra.z",)
    both = compare_results(ours, ours, ["plant.q1"])  # controller.tau1 is in both: not "only in"
    assert both.only_a == () and both.only_b == ()
