"""The notebook view: metrics and signals with units, escaped, small, self-contained."""

import re

import cosim
from cosim.report.table import table_cells


def test_results_html_has_metrics_signals_units_and_nothing_external(short):
    r = cosim.run(short, engine="python", stop_time=0.02)
    page = r._repr_html_()
    for text in ("mse_A", "rad^2", "rms_tau_A", "N.m", "plant.q1", "rad/s", "controller.tau1",
                 f"{r['pd']['plant.q1'][-1]:.6g}"):
        assert text in page, text
    cells = table_cells(r.metrics_document)  # the metrics as the terminal's table shows them
    assert [row for row in cells.rows if row] and all(f">{c}<" in page for row in cells.rows if row for c in row)
    assert not re.search(r"<script|<link|<img|src=|href=|url\(|@import", page)
    assert len(page) < 20_000
    one = r["stiff"]._repr_html_()
    assert "PD &lt;Kp=400&gt;" in one and "<Kp=400>" not in one  # the label is escaped
    assert f"{r['stiff']['controller.tau1'].max():.6g}" in one
