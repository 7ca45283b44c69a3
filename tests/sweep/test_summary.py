"""summary.md and the terminal's short summary, from constructed rows."""

import math

import numpy as np
import pytest

from cosim.sweep.report import sweep_overview
from cosim.sweep.summary import SHORT_LINES, display_unit, display_units, fixed, format_markdown, short_summary

VARIANTS = ("fast", "slow", "mid")


def constructed_rows(n=40, seed=5):
    """mse (rad2) depends on parameter p.gain only; fast < mid < slow on every sample but
    one, where mid wins."""
    rng = np.random.default_rng(seed)
    gain, other = rng.uniform(0.5, 1.5, (2, n))
    scale = {"fast": 1.0, "slow": 3.0, "mid": 2.0}
    rows = []
    for i in range(n):
        for v in VARIANTS:
            mse = 1e-6 * scale[v] * gain[i] * (0.1 if (v == "mid" and i == 0) else 1.0)
            rows.append({"variant": v, "sample": i, "status": "ok", "message": "", "p.gain": gain[i],
                         "p.other": other[i], "mse": mse, "e": -2e-3 * scale[v]})
    return rows


def _overview(rows=None, **kw):
    return sweep_overview(constructed_rows() if rows is None else rows, VARIANTS, ["p.gain", "p.other"],
                          ["mse", "e"], {"mse": "rad2", "e": "rad"}, title="Sweep of toy", primary=("mse", "e"), **kw)


def test_display_unit_is_the_engineering_unit_of_the_median():
    assert display_unit("rad2", [3.4e-6, 2e-6, 5e-6]) == ("mrad2", pytest.approx(1e6))
    assert display_unit("rad", [-4e-3, 2e-3, math.nan]) == ("mrad", pytest.approx(1e3))
    assert display_unit("", [1e-6]) == ("", 1.0)


def test_fixed_gives_one_number_of_decimals_and_no_exponent():
    assert fixed([3.4567, 12.3, 0.0004]) == ["3.5", "12.3", "0.0"]  # 3 figures on the largest
    assert fixed([1234.4, 2.0]) == ["1234", "2"]
    assert fixed([math.nan, 0.5, -1e-9]) == ["-", "0.500", "0.000"]


def test_a_metric_is_shown_in_the_scenarios_unit_where_it_gives_one():
    rows = [{"status": "ok", "mse": 3.4e-6, "e": 2e-3}, {"status": "ok", "mse": 2e-6, "e": 1e-3},
            {"status": "failed", "mse": 9.0, "e": 9.0}]
    definitions = {"mse": {"unit": "rad^2", "display_unit": "urad2", "display_factor": 1e12}}
    shown = display_units(rows, ["mse", "e"], {"mse": "rad^2", "e": "rad"}, definitions)
    assert shown["mse"] == ("urad2", 1e12)          # chosen once in the scenario, not by the values
    assert shown["e"] == ("mrad", pytest.approx(1e3))  # no definition: the median's engineering unit


def test_markdown_has_percentiles_in_display_units_and_the_new_tables():
    o = _overview()
    text = format_markdown(o)
    assert "### mse (mrad^2)" in text and "### e (mrad)" in text
    p50 = np.percentile([r["mse"] for r in constructed_rows() if r["variant"] == "fast"], 50) * 1e6
    assert f"| fast | " in text and f" {p50:.2f} |" in text  # the table's largest, slow's p95, is 4.4
    assert "## Paired differences against fast" in text and "## Places: win rates and rank frequencies" in text
    assert "## Sensitivity" in text
    # slow is 3x fast on every sample: +200 % median change, better in 0 %
    assert "| mse | mrad^2 | slow |" in text and "+200 % | 0 % | 40 |" in text
    sens = text.split("### mse\n", 1)[1].split("###", 1)[0]
    assert sens.index("p.gain") < sens.index("p.other") and "n.s." in sens.split("p.other", 1)[1].split("\n")[0]


def test_the_terminal_summary_is_short_and_answers_the_question():
    o = _overview()
    text = short_summary(o, "results/toy-sweep", ["summary.md", "overview.png"], "120 runs now")
    lines = text.splitlines()
    assert len(lines) <= SHORT_LINES
    assert lines[0].startswith("Sweep of toy: 40 samples x 3 variants, 120 ok, 0 failed (120 runs now")
    ranking = next(l for l in lines if l.strip().startswith("mse:"))
    assert ranking.strip() == "mse: fast 98 % > mid 2 % > slow 0 %; this order in 98 %"
    assert any("p.gain +1.00" in l for l in lines) and not any("p.other" in l for l in lines)
    assert lines[-1] == "results in results/toy-sweep/ (summary.md, overview.png)"


def test_the_baseline_is_the_first_variant_unless_given():
    assert _overview().baseline == "fast"
    o = _overview(baseline="slow")
    assert set(o.paired["mse"]) == {"fast", "mid"}
    assert o.paired["mse"]["fast"].better == 1.0
