"""What a run leaves: CSV recordings, metrics JSON, the Tables III/IV terminal table, figures.

* :mod:`cosim.report.csv`: recordings as CSV (round-trip exact);
* :mod:`cosim.report.metrics`: tracking metrics per joint and path;
* :mod:`cosim.report.table`: the terminal table;
* :mod:`cosim.report.figures`: PNG figures like Figs. 7-14;
* :mod:`cosim.report.folder`: the results folder of a scenario run.
"""

from cosim.report.csv import read_csv, write_csv
from cosim.report.figures import write_figures
from cosim.report.folder import scenario_title, write_results
from cosim.report.metrics import (
    JOINT_METRICS,
    PATH_METRICS,
    flatten,
    joint_metrics,
    metrics_document,
    path_metrics,
    run_metrics,
    write_metrics,
)
from cosim.report.table import format_table

__all__ = [
    "JOINT_METRICS",
    "PATH_METRICS",
    "flatten",
    "format_table",
    "joint_metrics",
    "metrics_document",
    "path_metrics",
    "read_csv",
    "run_metrics",
    "scenario_title",
    "write_csv",
    "write_figures",
    "write_metrics",
    "write_results",
]
