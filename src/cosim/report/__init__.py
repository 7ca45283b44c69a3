"""What a run leaves: CSV recordings, metrics JSON, the Tables III/IV terminal table, figures.

* :mod:`cosim.report.csv`: recordings as CSV (round-trip exact);
* :mod:`cosim.report.metrics`: the scenario's named metrics (reducers of signal expressions);
* :mod:`cosim.report.table`: the terminal table;
* :mod:`cosim.report.figures`: PNG figures (the scenario's, or one per unit);
* :mod:`cosim.report.folder`: the results folder of a scenario run.
"""

# name -> the module that defines it, imported on first use: ``import cosim.report.atomic``
# (or the command line's parser) does not load numpy, CasADi and matplotlib for nothing
_LAZY = {
    "read_csv": "cosim.report.csv",
    "write_csv": "cosim.report.csv",
    "write_figures": "cosim.report.figures",
    "scenario_title": "cosim.report.folder",
    "write_results": "cosim.report.folder",
    "flatten": "cosim.report.metrics",
    "metric_row": "cosim.report.metrics",
    "metric_symbolic": "cosim.report.metrics",
    "metric_units": "cosim.report.metrics",
    "metric_value": "cosim.report.metrics",
    "metrics_document": "cosim.report.metrics",
    "write_metrics": "cosim.report.metrics",
    "TableCells": "cosim.report.table",
    "format_table": "cosim.report.table",
    "table_cells": "cosim.report.table",
}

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


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value  # once: later look-ups do not come here
        return value
    raise AttributeError(f"module 'cosim.report' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})
