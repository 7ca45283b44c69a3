"""The building blocks of a report, each one :class:`~cosim.report.html.document.Section`
(or a piece of one) with every text escaped: facts (key/value), a table of final cells,
requirement verdicts, figures (interactive plots, or PNG/SVG files inlined as ``data:``
URIs where no plot data exists) and warnings. Generic: a run, a regression, a tuning, a
fit or a sweep report is a list of these.
"""

from __future__ import annotations

import base64
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from cosim.report.html.document import Section, element_id, escape
from cosim.report.html.plots import plot_html

__all__ = ["Verdict", "facts_html", "table_html", "text_html", "verdicts_section",
           "figures_section", "static_figure_html", "warnings_section"]


@dataclass(frozen=True)
class Verdict:
    """One requirement checked: its name, whether it holds, and the numbers behind it."""

    name: str
    passed: bool
    detail: str = ""


def facts_html(rows: Sequence[tuple[str, object]]) -> str:
    """A two-column table of ``(key, value)`` rows (a None value is shown as ``-``)."""
    body = "".join(f"<tr><th>{escape(k)}</th><td>{'-' if v is None else escape(v)}</td></tr>" for k, v in rows)
    return f'<table class="facts">{body}</table>'


def table_html(header: Sequence[str], rows: Sequence[Sequence[str] | None], notes: Sequence[str] = (),
               numeric: bool = True) -> str:
    """A table whose cells are final text (never reformatted); a None row is a rule
    between groups; ``notes`` follow it, one paragraph each."""
    cls = ' class="num"' if numeric else ""
    head = "".join(f"<th>{escape(c)}</th>" for c in header)
    span = max(1, len(header))
    body = "".join(f'<tr class="rule"><td colspan="{span}"></td></tr>' if r is None
                   else "<tr>" + "".join(f"<td>{escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    notes_html = "".join(f'<p class="note">{escape(n)}</p>' for n in notes)
    return f"<table{cls}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>{notes_html}"


def text_html(text: str) -> str:
    """Preformatted text (a terminal table, a log)."""
    return f"<pre>{escape(text)}</pre>"


def verdicts_section(verdicts: Sequence[Verdict], id: str = "requirements") -> Section | None:
    """The requirements' verdicts, or None when there are none (the section is left out)."""
    if not verdicts:
        return None
    rows = [[v.name, "pass" if v.passed else "FAIL", v.detail] for v in verdicts]
    body = table_html(["requirement", "verdict", "detail"], rows, numeric=False)
    failed = sum(not v.passed for v in verdicts)
    summary = (f'<p class="fail">{failed} of {len(verdicts)} requirements fail</p>' if failed
               else f'<p class="pass">all {len(verdicts)} requirements hold</p>')
    return Section(id, "Requirements", summary + body)


_MIME = {".png": "image/png", ".svg": "image/svg+xml"}


def static_figure_html(path: str | os.PathLike, caption: str | None = None) -> str:
    """A PNG or SVG file inlined (base64 ``data:`` URI) with its caption (default: its name)."""
    p = Path(path)
    data = base64.b64encode(p.read_bytes()).decode("ascii")
    cap = caption if caption is not None else p.stem
    return (f'<figure class="static" data-name="{escape(p.stem)}"><img alt="{escape(cap)}" '
            f'src="data:{_MIME.get(p.suffix.lower(), "image/png")};base64,{data}">'
            f"<figcaption>{escape(cap)}</figcaption></figure>")


def figures_section(plots: Sequence = (), static: Sequence[str | os.PathLike] = (),
                    id: str = "figures", title: str = "Figures") -> Section | None:
    """Every figure: the interactive ``plots`` first, then the ``static`` files (for
    figures that have no plot data; an SVG is preferred over a PNG of the same name).
    None when there is no figure."""
    chosen: dict[str, Path] = {}
    for f in static:
        p = Path(f)
        if p.suffix.lower() in _MIME and (p.stem not in chosen or p.suffix.lower() == ".svg"):
            chosen[p.stem] = p
    if not plots and not chosen:
        return None
    parts = [plot_html(p, k) for k, p in enumerate(plots)]
    parts += [static_figure_html(p) for p in chosen.values()]
    return Section(id, title, "\n".join(parts))


def warnings_section(lines: Sequence[str], id: str = "warnings") -> Section:
    """The run's warnings (failures, variants not run, warnings while running); says
    so when there are none, so a reader knows they were looked for."""
    if not lines:
        return Section(id, "Warnings", '<p class="pass">none</p>')
    items = "".join(f'<li class="warn" id="{element_id(id, k)}">{escape(w)}</li>' for k, w in enumerate(lines))
    return Section(id, f"Warnings ({len(lines)})", f"<ul>{items}</ul>")
