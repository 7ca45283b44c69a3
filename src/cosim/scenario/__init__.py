"""Scenario files: YAML schema, loading with file and line numbers, description, assembly, running.

* :mod:`cosim.scenario.located`: YAML nodes with line numbers, :class:`Problem`,
  :class:`ScenarioError`;
* :mod:`cosim.scenario.schema`: the frozen data model;
* :mod:`cosim.scenario.loader`: YAML -> :class:`Scenario` (the format is documented there),
  with :mod:`~cosim.scenario.tune_section` (``tune:``) and
  :mod:`~cosim.scenario.parameter_files`;
* :mod:`cosim.scenario.timeline`: the one check of start, stop and step;
* :mod:`cosim.scenario.overrides`: ``--set``, ``--stop-time`` and the other run options;
* :mod:`cosim.scenario.description`: :func:`describe`, the one place where the rules run
  (with :mod:`~cosim.scenario.checks`), nothing built or loaded;
* :mod:`cosim.scenario.assembly`: loading the units of a description;
* :mod:`cosim.scenario.batch`: many runs of a fused variant at once, and gradients;
* :mod:`cosim.scenario.execute`: running every variant.

An SSP archive becomes a :class:`Scenario` in :mod:`cosim.ssp` (``cosim.ssp.load_system``
opens either kind of file).
"""

from cosim.scenario.assembly import Assembly, assemble, have_c_compiler, resolve_backend, system_problems
from cosim.scenario.description import StartValue, SystemDescription, UnitDescription, describe
from cosim.scenario.overrides import RunOptions
from cosim.scenario.execute import VariantRun, run_scenario, run_variant
from cosim.scenario.loader import load_scenario, parse_endpoint, scenario_problems
from cosim.scenario.located import Problem, ScenarioError, Where
from cosim.scenario.schema import (
    BACKENDS,
    FigureSpec,
    LinkSpec,
    MetricSpec,
    MetricsSpec,
    PanelSpec,
    XYSpec,
    Scenario,
    UnitSpec,
    Variant,
)

__all__ = [
    "Assembly",
    "BACKENDS",
    "FigureSpec",
    "LinkSpec",
    "MetricSpec",
    "MetricsSpec",
    "PanelSpec",
    "XYSpec",
    "Problem",
    "RunOptions",
    "Scenario",
    "StartValue",
    "SystemDescription",
    "UnitDescription",
    "ScenarioError",
    "UnitSpec",
    "Variant",
    "VariantRun",
    "Where",
    "assemble",
    "describe",
    "have_c_compiler",
    "load_scenario",
    "parse_endpoint",
    "resolve_backend",
    "run_scenario",
    "run_variant",
    "scenario_problems",
    "system_problems",
]
