"""One self-contained HTML report: sections in order, the style and script inlined once.

A report is a title and a sequence of :class:`Section` s (an id, a heading and a body of
HTML already escaped by its builder: :mod:`cosim.report.html.sections`). The page loads
nothing: no CDN, no font, no image by URL (figures are inline SVG drawn by the script, or
PNG/SVG as ``data:`` URIs), so it works offline and can be mailed. Element ids are made
from the section order and names (:func:`element_id`), never from memory addresses or
time, so the same content gives the same page.
"""

from __future__ import annotations

import html
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from cosim.report.html.plot_script import PLOT_SCRIPT

__all__ = ["Section", "escape", "element_id", "render_report", "write_report"]


def escape(text) -> str:
    """``text`` (anything, shown with ``str``) safe inside HTML text and quoted attributes."""
    return html.escape(str(text), quote=True)


def element_id(*parts) -> str:
    """A deterministic id: the parts joined by ``-``, each reduced to [a-z0-9_]."""
    slug = "-".join(re.sub(r"[^a-z0-9_]+", "_", str(p).lower()).strip("_") or "x" for p in parts)
    return slug if slug[:1].isalpha() else f"r-{slug}"


@dataclass(frozen=True)
class Section:
    """One part of the report: ``body`` is HTML (already escaped by whoever built it)."""

    id: str
    title: str
    body: str


_STYLE = """
body{font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;color:#222;margin:0;background:#fafafa}
main{max-width:1200px;margin:0 auto;padding:16px 24px 48px}
h1{font-size:22px;margin:8px 0 4px} h2{font-size:18px;margin:28px 0 8px;border-bottom:1px solid #ddd;padding-bottom:4px}
h3{font-size:15px;margin:18px 0 6px}
nav a{margin-right:14px;color:#2255aa;text-decoration:none} nav{margin:6px 0 12px;font-size:13px}
table{border-collapse:collapse;margin:6px 0 10px;background:#fff}
td,th{border:1px solid #ddd;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f0f0f0} table.num td:not(:first-child),table.num th:not(:first-child){text-align:right;font-variant-numeric:tabular-nums}
tr.rule td{border-top:2px solid #888;padding:0;height:0}
code,pre{font:12px/1.4 ui-monospace,Menlo,Consolas,monospace} pre{background:#fff;border:1px solid #ddd;padding:8px;overflow:auto}
.warn{color:#8a4b00} .fail{color:#b00020;font-weight:600} .pass{color:#116611;font-weight:600}
.note{color:#666;font-size:12px}
.cosim-plot{background:#fff;border:1px solid #ddd;margin:8px 0 18px;padding:6px}
.cosim-plot .grid{display:grid;gap:4px}
.cosim-plot svg{display:block;width:100%;user-select:none}
.cosim-plot .legend{font-size:12px;margin:4px 0 0 56px;display:flex;flex-wrap:wrap;gap:4px 14px}
.cosim-plot .legend span{cursor:pointer;white-space:nowrap} .cosim-plot .legend span.off{opacity:.35}
.cosim-plot .legend i{display:inline-block;width:18px;height:0;border-top:2px solid;vertical-align:middle;margin-right:4px}
.cosim-plot .bar{font-size:12px;color:#555;display:flex;gap:12px;align-items:center}
.cosim-plot button{font-size:12px}
.cosim-tip{position:fixed;pointer-events:none;background:rgba(255,255,255,.95);border:1px solid #999;
 font:12px/1.35 ui-monospace,Menlo,Consolas,monospace;padding:4px 6px;display:none;z-index:10;white-space:pre}
figure.static{margin:8px 0 18px} figure.static img{max-width:100%;border:1px solid #ddd;background:#fff}
"""


def render_report(title: str, sections: Sequence[Section], subtitle: str = "") -> str:
    """The whole page: ``title``, a table of contents, every section, and the plot script
    once (only if a section holds an interactive plot)."""
    toc = "".join(f'<a href="#{escape(s.id)}">{escape(s.title)}</a>' for s in sections)
    body = "\n".join(f'<section id="{escape(s.id)}">\n<h2>{escape(s.title)}</h2>\n{s.body}\n</section>'
                     for s in sections)
    script = f"<script>{PLOT_SCRIPT}</script>" if 'class="cosim-plot"' in body else ""
    sub = f'<p class="note">{escape(subtitle)}</p>' if subtitle else ""
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            "<meta name=\"viewport\" content=\"width=device-width,initial-scale=1\">\n"
            # nothing may be fetched: the page is read offline and mailed
            "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
            "img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n"
            f"<title>{escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n<main>\n"
            f"<h1>{escape(title)}</h1>\n{sub}\n<nav>{toc}</nav>\n{body}\n</main>\n{script}\n</body>\n</html>\n")


def write_report(path: str | os.PathLike, title: str, sections: Sequence[Section], subtitle: str = "") -> Path:
    """:func:`render_report` written to ``path`` (UTF-8); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render_report(title, sections, subtitle), encoding="utf-8")
    return path
