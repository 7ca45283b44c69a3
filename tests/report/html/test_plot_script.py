"""The plot script in a real headless chromium (see browser.py): panels and traces drawn,
a blocked network, no console error, and the interactions: hover reads the values of
every trace at the pointer's time, a drag zooms the shared time axis, a double click
resets it, a legend click hides a curve."""

import pytest

from cosim.report.html import figures_section, write_report

from browser import open_report, pixel_std, report_page, require_browser
from plot_objects import path_plot, time_plot

pytestmark = pytest.mark.needs_browser


@pytest.fixture
def report(tmp_path):
    require_browser()
    return write_report(tmp_path / "report.html", "plots", [figures_section([time_plot(), path_plot()])])


def test_drawn_offline_without_errors(report):
    r = open_report(report)
    assert r.console_errors == [] and r.blocked == []
    assert [(p["name"], p["panels"], p["traces"]) for p in r.plots] == [("errors", 2, 4), ("path", 1, 2)]
    assert r.plots[0]["legend"] == ["PD", "CMAC <sd>"]  # text, not markup
    assert pixel_std(r.screenshot) > 0.03


def _ticks(page, k=0):
    return page.evaluate(f"() => Array.from(document.querySelectorAll('svg.axes')[{k}].querySelectorAll('text'))"
                         ".map(t => t.textContent)")


def test_hover_zoom_reset_legend(report):
    errors, blocked = [], []
    with report_page(report, errors, blocked) as (page, _):
        svg = page.locator("svg.axes").first
        box = svg.bounding_box()
        w = float(svg.get_attribute("viewBox").split()[2])
        # the plot area spans 62 to W-12 of the viewBox, the 0..10 s axis: its middle is ~5 s
        left, right = box["x"] + 62 * box["width"] / w, box["x"] + box["width"] * (1 - 12 / w)
        y = box["y"] + box["height"] / 2
        page.mouse.move((left + right) / 2, y)
        tip = page.locator(".cosim-tip").inner_text()
        assert tip.startswith("t (s) = 5") or tip.startswith("t (s) = 4.9")
        lines = dict(line.split(": ", 1) for line in tip.splitlines()[1:])
        assert set(lines) == {"PD", "CMAC <sd>"}
        assert abs(float(lines["CMAC <sd>"]) - float(lines["PD"]) - 0.05) < 0.02  # the traces' offset

        before = _ticks(page)
        page.mouse.move(left + 0.1 * (right - left), y)
        page.mouse.down()
        page.mouse.move(left + 0.3 * (right - left), y, steps=4)
        page.mouse.up()
        zoomed, other = _ticks(page), _ticks(page, 1)
        assert zoomed != before and "10" not in zoomed and "10" not in other  # both panels: ~1..3 s
        page.locator("svg.axes").first.dblclick()
        assert _ticks(page) == before

        assert page.locator("path.trace").count() == 6
        page.locator(".legend span", has_text="PD").first.click()
        assert page.locator("path.trace").count() == 4  # PD gone from both time panels
    assert errors == [] and blocked == []
