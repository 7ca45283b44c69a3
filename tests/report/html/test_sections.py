"""Sections: tables render their cells as given, rules between groups; verdicts only when
there are any; static figures inlined (SVG before PNG); warnings listed or 'none'."""

import base64
import re

from cosim.report.html.sections import (
    Verdict, facts_html, figures_section, static_figure_html, table_html, verdicts_section, warnings_section,
)


def test_table_cells_are_final_text():
    out = table_html(["Symbol", "PD"], [["mse_A (mrad^2)", "3.400"], None, ["e & f", "2.848e-04"]], ["note <1>"])
    assert "<td>3.400</td>" in out and "<td>2.848e-04</td>" in out  # never reformatted
    assert out.count('class="rule"') == 1 and "e &amp; f" in out and "note &lt;1&gt;" in out


def test_facts_none_shown_as_dash():
    assert "<td>-</td>" in facts_html([("git commit", None)])


def test_verdicts():
    assert verdicts_section([]) is None
    s = verdicts_section([Verdict("e_A < 1 mrad", True, "0.4"), Verdict("tau within limit", False, "0.7 > 0.6")])
    assert "1 of 2 requirements fail" in s.body and s.body.count("FAIL") == 1


def test_static_figures_inlined_svg_preferred(tmp_path):
    (tmp_path / "a.png").write_bytes(b"\x89PNG fake")
    (tmp_path / "a.svg").write_text("<svg xmlns='http://www.w3.org/2000/svg'/>")
    (tmp_path / "b.png").write_bytes(b"\x89PNG b")
    (tmp_path / "notes.txt").write_text("x")
    s = figures_section((), sorted(tmp_path.iterdir()))
    names = re.findall(r'data-name="([^"]+)"', s.body)
    assert names == ["a", "b"] and "data:image/svg+xml;base64," in s.body
    png = static_figure_html(tmp_path / "b.png")
    assert base64.b64encode(b"\x89PNG b").decode() in png
    assert figures_section((), ()) is None


def test_warnings():
    assert "none" in warnings_section([]).body
    s = warnings_section(["pd: failed: <x>", "rbf: not run"])
    assert s.title == "Warnings (2)" and "&lt;x&gt;" in s.body and 'id="warnings-1"' in s.body
