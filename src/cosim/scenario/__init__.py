"""Scenario files: YAML schema, loading with file and line numbers, assembly, running.

* :mod:`cosim.scenario.located`: YAML nodes with line numbers, :class:`Problem`,
  :class:`ScenarioError`;
* :mod:`cosim.scenario.schema`: the frozen data model;
* :mod:`cosim.scenario.loader`: YAML -> :class:`Scenario` (the format is documented there);
* :mod:`cosim.scenario.assembly`: backend choice, loading units, variable checks;
* :mod:`cosim.scenario.execute`: running every variant.
"""

from cosim.scenario.assembly import Assembly, assemble, have_c_compiler, resolve_backend, system_problems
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
    "Scenario",
    "ScenarioError",
    "UnitSpec",
    "Variant",
    "VariantRun",
    "Where",
    "assemble",
    "have_c_compiler",
    "load_scenario",
    "parse_endpoint",
    "resolve_backend",
    "run_scenario",
    "run_variant",
    "scenario_problems",
    "system_problems",
]
