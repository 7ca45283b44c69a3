"""The page: every text escaped, deterministic ids, nothing loaded from outside, the
plot script inlined once and only where a plot needs it."""

import re

from cosim.report.html import Section, element_id, escape, render_report
from cosim.report.html.sections import figures_section

from plot_objects import time_plot

HOSTILE = '<script>alert("x")</script> & \'quote\''


def test_escape_leaves_no_markup():
    out = escape(HOSTILE)
    assert "<" not in out and ">" not in out and '"' not in out and "'" not in out
    assert out.startswith("&lt;script&gt;")


def test_titles_are_escaped_in_heading_toc_and_title():
    page = render_report(HOSTILE, [Section("s1", HOSTILE, "<p>body</p>")])
    assert "<script>alert" not in page
    assert page.count("&lt;script&gt;alert") == 4  # <title>, <h1>, the toc entry, the <h2>


def test_ids_are_deterministic_and_safe():
    assert element_id("plot", 3, "Errors & torques") == "plot-3-errors_torques"
    assert element_id(7) == "r-7"  # an id starts with a letter
    assert element_id("a", "<b>") == element_id("a", "<b>")


def test_same_content_same_page():
    sections = [figures_section([time_plot()])]
    assert render_report("t", sections) == render_report("t", sections)


def test_script_once_and_only_with_plots():
    plain = render_report("t", [Section("a", "A", "<p>x</p>")])
    assert "<script>" not in plain
    two = render_report("t", [figures_section([time_plot("a"), time_plot("b")])])
    assert two.count("<script>") == 1  # the renderer; the data are type=application/json


def test_nothing_is_fetched_from_outside():
    page = render_report("t", [figures_section([time_plot()])])
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", page)
    assert "default-src 'none'" in page  # the policy forbids any fetch the page might try
