"""Parameter sweeps and Monte Carlo over a scenario, on Dask distributed.

* :mod:`cosim.sweep.spec`: the ``sweep:`` section (distributions, grids, bands);
* :mod:`cosim.sweep.design`: the runs, drawn up front from the seed, and their ids;
* :mod:`cosim.sweep.tasks`: what a worker does with a batch of runs;
* :mod:`cosim.sweep.results`: ``runs.parquet`` and ``bands.parquet``, written atomically;
* :mod:`cosim.sweep.execute`: the driver (LocalCluster or an existing scheduler);
* :mod:`cosim.sweep.ranking`, :mod:`cosim.sweep.sensitivity`: paired differences, win
  rates and places; rank correlations of the sampled parameters;
* :mod:`cosim.sweep.summary`, :mod:`cosim.sweep.figures`, :mod:`cosim.sweep.report`:
  the tables (summary.md, the terminal's short summary), the figures, the report.
"""

from cosim.sweep.design import Run, design, run_id
from cosim.sweep.execute import SweepRun, run_sweep
from cosim.sweep.report import SweepReport, sweep_overview, write_report
from cosim.sweep.results import ResultsStore
from cosim.sweep.spec import SweepSpec, is_sweep_file, load_sweep
from cosim.sweep.summary import Overview, Summary, format_markdown, short_summary

__all__ = ["Overview", "Run", "ResultsStore", "Summary", "SweepReport", "SweepRun", "SweepSpec", "design",
           "format_markdown", "is_sweep_file", "load_sweep", "run_id", "run_sweep", "short_summary",
           "sweep_overview", "write_report"]
