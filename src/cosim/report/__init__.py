"""What a run leaves: CSV recordings, metrics JSON, the Tables III/IV terminal table, figures.

* :mod:`cosim.report.csv`: recordings as CSV (round-trip exact);
* :mod:`cosim.report.metrics`: the scenario's named metrics (reducers of signal expressions);
* :mod:`cosim.report.table`: the terminal table;
* :mod:`cosim.report.figures`: PNG figures (the scenario's, or one per unit);
* :mod:`cosim.report.folder`: the results folder of a scenario run.
"""

from cosim.report.csv import read_csv, write_csv
from cosim.report.figures import write_figures
from cosim.report.folder import scenario_title, write_results
from cosim.report.metrics import (
    flatten,
    metric_row,
    metric_symbolic,
    metric_units,
    metric_value,
    metrics_document,
    write_metrics,
)
from cosim.report.table import TableCells, format_table, table_cells

__all__ = [
    "flatten",
    "format_table", "table_cells", "TableCells",
    "metric_row",
    "metric_symbolic",
    "metric_units",
    "metric_value",
    "metrics_document",
    "read_csv",
    "scenario_title",
    "write_csv",
    "write_figures",
    "write_metrics",
    "write_results",
]
