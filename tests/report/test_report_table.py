"""The results table: shown units, one number format per row, the agreement note, notes."""

import re

import pytest

from cosim.report.metrics import display_of
from cosim.report.table import AGREEMENT, agreement_notes, format_row, format_table, table_cells


def _doc(metrics, values, labels=None, notes=()):
    """A metrics document: ``metrics`` {name: definition}, ``values`` {variant: {name: value}}."""
    labels = labels or {v: v.upper() for v in values}
    doc = {"scenario": "s", "metrics": metrics,
           "variants": {v: {"label": labels[v], "completed": True, "end_time": 1.0, "values": vals}
                        for v, vals in values.items()}}
    if notes:
        doc["notes"] = list(notes)
    return doc


def _row(cells, label_start):
    return next(r for r in cells.rows if r is not None and r[0].startswith(label_start))


def _decimals(cell):
    return len(cell.split(".")[1]) if "." in cell else 0


def test_a_mean_square_of_3_4e_6_rad2_shows_3_4_mrad2():
    doc = _doc({"mse_A": {"unit": "rad^2", "display_unit": "mrad^2"}},
               {"a": {"mse_A": 3.4e-6}, "b": {"mse_A": 2.848e-7}})
    assert display_of(doc["metrics"]["mse_A"]) == ("mrad^2", pytest.approx(1e6))
    row = _row(table_cells(doc), "mse_A")
    assert row == ("mse_A (mrad^2)", "3.400", "0.285")


def test_the_unit_is_chosen_from_the_median_of_every_variant():
    # 1.2 mm, 0.4 mm, 0.9 mm: millimetres for the whole row, whatever each alone would pick
    doc = _doc({"path": {"unit": "m"}}, {"a": {"path": 1.2e-3}, "b": {"path": 4e-4}, "c": {"path": 9e-4}})
    assert display_of(doc["metrics"]["path"], [1.2e-3, 4e-4, 9e-4]) == ("mm", pytest.approx(1e3))
    assert _row(table_cells(doc), "path") == ("path (mm)", "1.200", "0.400", "0.900")
    # torques of 0.2 N.m stay in N.m; a unit outside the grammar is kept as it is
    assert display_of({"unit": "N.m"}, [0.2, 0.5]) == ("N.m", 1.0)
    assert display_of({"unit": "counts per rev"}, [3e-6]) == ("counts per rev", 1.0)
    # an older file's scale: value / scale, labelled with it
    assert display_of({"unit": "rad^2", "scale": 1e-3}, [3.4e-6]) == ("1e-3 rad^2", pytest.approx(1e3))


def test_one_format_per_row_never_fixed_beside_exponent():
    # the bug: 0.0034 beside 2.848e-04 in one row
    cells = format_row([0.0034, 2.848e-4, 5.93e-4, 0.0034])
    assert not any("e" in c for c in cells)
    assert len({_decimals(c) for c in cells}) == 1 and cells[0] == "0.003400"
    # a row spanning 773 and 0.22: one number of decimals, the small ones still readable
    cells = format_row([0.2227, 772.96, 0.2241, None, float("nan")])
    assert cells[3] == cells[4] == "-"
    assert len({_decimals(c) for c in cells[:3]}) == 1 and cells[:3] == ["0.22", "772.96", "0.22"]
    # no unit can make 1e-7 .. 1e-5 readable: the whole row in exponent form, 4 figures
    cells = format_row([3.4e-6, 2.848e-7, 0.0])
    assert all(re.fullmatch(r"-?\d\.\d{3}e[+-]\d\d", c) for c in cells), cells
    assert format_row([-0.00001, 1.0]) == ["-0.000010", "1.000000"]  # 2 figures at the smallest


@pytest.mark.parametrize("values", [[1.0, 2.0, 3.0], [1e-3, 5e-2], [12345.0, 1.5], [-0.7411, 0.0279, -0.0072]])
def test_every_cell_of_a_row_has_the_same_decimals(values):
    cells = format_row(values)
    assert len({_decimals(c) for c in cells}) == 1 and not any("e" in c for c in cells)
    for c, v in zip(cells, values):  # and is the value, rounded
        assert float(c) == pytest.approx(v, rel=0.05)


def test_variants_within_one_percent_on_every_metric_are_said_to_agree():
    metrics = {"mse": {"unit": "rad^2"}, "tv": {"unit": "N.m/s"}}
    values = {"cmac_sd": {"mse": 3.437e-6, "tv": 0.22273}, "smc": {"mse": 2.8e-7, "tv": 773.0},
              "pd": {"mse": 3.449e-6, "tv": 0.22272}}
    doc = _doc(metrics, values, {"cmac_sd": "CMAC with signed distance", "smc": "CMAC with SMC", "pd": "PD"})
    assert AGREEMENT == 0.01
    line = "CMAC with signed distance and PD agree within 1 % on every metric"
    assert agreement_notes(doc) == [line]
    assert table_cells(doc).notes == (line,) and format_table(doc).rstrip().endswith(line)
    # one metric 2 % apart: no note
    values["pd"]["tv"] = 0.22273 * 1.02
    assert agreement_notes(_doc(metrics, values)) == []
    # a metric one variant lacks (NaN) is not an agreement either
    values["pd"]["tv"], values["pd"]["mse"] = 0.22273, None
    assert agreement_notes(_doc(metrics, values)) == []


def test_three_that_agree_make_one_line_and_an_incomplete_run_agrees_with_nothing():
    doc = _doc({"m": {"unit": "m"}}, {"a": {"m": 1.0}, "b": {"m": 1.005}, "c": {"m": 0.996}})
    assert agreement_notes(doc) == ["A, B and C agree within 1 % on every metric"]
    doc["variants"]["c"]["completed"] = False
    assert agreement_notes(doc) == ["A and B agree within 1 % on every metric"]


def test_scenario_notes_follow_the_table():
    doc = _doc({"m": {"unit": "m"}}, {"a": {"m": 1.0}, "b": {"m": 2.0}}, notes=["why: see learning.yaml"])
    cells = table_cells(doc)
    assert cells.notes == ("why: see learning.yaml",)
    assert format_table(doc).splitlines()[-1] == "why: see learning.yaml"
