"""``report.html``: one self-contained page per results folder (run, regress, tune, fit,
sweep): what ran, tables, requirement verdicts, every figure (interactive), warnings.

* :mod:`~cosim.report.html.document`: the page and its sections, escaping, ids;
* :mod:`~cosim.report.html.sections`: facts, tables, verdicts, figures, warnings;
* :mod:`~cosim.report.html.plots` and :mod:`~cosim.report.html.plot_script`: a figure's
  plot data and the small script that draws it (zoom, hover);
* :mod:`~cosim.report.html.provenance`: file hash, git commit, versions;
* :mod:`~cosim.report.html.run_report`: the report of a scenario run.
"""

from cosim.report.html.document import Section, element_id, escape, render_report, write_report
from cosim.report.html.provenance import file_facts, git_state, versions
from cosim.report.html.run_report import metrics_section, run_sections, what_ran_section, write_run_report
from cosim.report.html.sections import (
    Verdict, facts_html, figures_section, static_figure_html, table_html, text_html, verdicts_section,
    warnings_section,
)

__all__ = [
    "Section", "Verdict", "element_id", "escape", "facts_html", "figures_section", "file_facts", "git_state",
    "metrics_section", "render_report", "run_sections", "static_figure_html", "table_html", "text_html",
    "verdicts_section", "versions", "warnings_section", "what_ran_section", "write_report", "write_run_report",
]
