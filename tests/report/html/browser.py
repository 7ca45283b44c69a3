"""A report opened in a real headless browser (Debian's chromium through Playwright),
with the network cut: every request other than the report file itself is aborted and
recorded. Where chromium or Playwright is missing the test is skipped with the reason;
in CI (``CI=true``) tests/ci_skips.py makes that skip a failure: CI installs both (.ci/run)."""

from __future__ import annotations

import io
import os
import shutil
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"


def missing() -> str | None:
    """Why no browser test can run here, or None."""
    if not os.path.exists(CHROMIUM):
        return "no chromium (Debian: apt-get install chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "no playwright (pip install -e '.[test]')"
    return None


def require_browser() -> None:
    problem = missing()
    if problem is not None:
        pytest.skip(problem)  # not on tests/ci_skips.py's allow-list: fails in CI


@dataclass(frozen=True)
class Loaded:
    console_errors: list[str]   # console.error messages and uncaught exceptions
    blocked: list[str]          # requests other than the file itself (all aborted)
    load_s: float               # navigation to the plots being drawn
    plots: list[dict]           # per div.cosim-plot: name, svg panels, traces drawn
    static_figures: list[str]   # data-name of each inlined image figure
    screenshot: bytes           # PNG of the full page
    title: str


@contextmanager
def report_page(path: Path, errors: list[str], blocked: list[str], width: int = 1280):
    """The report open in a fresh headless chromium (its own profile folder: Playwright
    makes one), offline, every request but the file aborted (into ``blocked``), console
    errors and uncaught exceptions into ``errors``; yields (page, seconds to drawn)."""
    from playwright.sync_api import sync_playwright

    url = Path(path).resolve().as_uri()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run"])
        try:
            context = browser.new_context(offline=True, viewport={"width": width, "height": 900})
            page = context.new_page()
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(f"uncaught: {e}"))

            def route(r):
                if r.request.url == url:
                    r.continue_()
                else:
                    blocked.append(r.request.url)
                    r.abort()

            page.route("**/*", route)
            t0 = time.perf_counter()
            page.goto(url, wait_until="load")
            page.wait_for_function("document.body.hasAttribute('data-plots-drawn') || "
                                   "!document.querySelector('div.cosim-plot')", timeout=30000)
            yield page, time.perf_counter() - t0
        finally:
            browser.close()


def open_report(path: Path, width: int = 1280) -> Loaded:
    errors: list[str] = []
    blocked: list[str] = []
    with report_page(path, errors, blocked, width) as (page, load_s):
        plots = page.evaluate("""() => Array.from(document.querySelectorAll('div.cosim-plot')).map(d => ({
            name: d.getAttribute('data-name'),
            panels: d.querySelectorAll('svg.axes').length,
            traces: d.querySelectorAll('path.trace').length,
            legend: Array.from(d.querySelectorAll('.legend span')).map(s => s.textContent)}))""")
        static = page.evaluate("() => Array.from(document.querySelectorAll('figure.static'))"
                               ".map(f => f.getAttribute('data-name'))")
        shot = page.screenshot(full_page=True)
        title = page.title()
    return Loaded(errors, blocked, load_s, plots, static, shot, title)


def pixel_std(png: bytes) -> float:
    """The standard deviation of the screenshot's grey levels (0 for a blank page)."""
    from matplotlib.image import imread

    img = imread(io.BytesIO(png), format="png")
    return float(np.asarray(img)[..., :3].mean(axis=-1).std())
