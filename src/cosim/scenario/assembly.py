"""From a described system to runnable units: loading them, and what engines need.

:func:`assemble` describes the variant (:func:`cosim.scenario.description.describe`:
every rule, every problem, before anything is loaded), then loads each unit as its
description says:

* a project component with backend ``inprocess``: the CasADi functions in this process
  (:class:`~cosim.master.units.inprocess.InProcessUnit`, no compiler needed);
* with backend ``fmu``: the component built into an FMU by :func:`cosim.build.build_fmu`
  (cached in :func:`fmu_cache_dir`: rebuilt only when its sources change; a user's
  ``module:function`` in the user cache, never in the project's ``fmus/``, the path
  printed on stderr when it is built), then loaded as any FMU;
* an FMU given by path: :func:`cosim.master.units.fmi.open_fmu` (FMI 2.0 or 3.0), or a
  child process (:class:`~cosim.master.units.isolated.IsolatedUnit`) with ``isolate``.

``auto`` (the default backend) is ``fmu`` where a C compiler exists, else ``inprocess``.
The loaded units must declare what their descriptions say (names, value references,
causalities, types); the :class:`Assembly` carries the description's schedule, typed
start values and engine.
"""

from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

from cosim.errors import CosimError
from cosim.toolchain import have_c_compiler
from cosim.master import Experiment, Link, Schedule, Unit
from cosim.master.engines.registry import Engine, EngineError, choose_engine, get_engine
from cosim.master.recording import Recording
from cosim.scenario.checks import system_problems
from cosim.scenario.description import (
    SystemDescription, UnitDescription, describe, kind_of, resolve_backend,
)
from cosim.scenario.located import Problem, ScenarioError
from cosim.scenario.schema import Scenario, UnitSpec, Variant

__all__ = ["Assembly", "assemble", "assemble_description", "choose_scenario_engine",
           "resolve_backend", "have_c_compiler", "system_problems", "fmu_cache_dir", "unit_fmu"]


def fmu_cache_dir(spec: UnitSpec) -> Path:
    """Where the FMU of component ``spec`` is built: for a catalog component the folder
    ``cosim build`` uses, or one per set of ``options``; for a ``module:function`` one
    of its own in the user cache, keyed by where the module is and the options, so a
    user's component never writes into the project's ``fmus/`` (a user's ``pd`` would
    replace ``fmus/pd.fmu``) nor shares a file with another folder's."""
    from cosim.build import default_fmu_dir
    from cosim.cache import cache_dir
    from cosim.user_components import is_function_reference, origin

    key = json.dumps(sorted(spec.options), sort_keys=True, default=repr)
    if is_function_reference(spec.component):
        o = origin(spec.component, spec.base)
        digest = hashlib.sha256(f"{o.key}\0{key}".encode()).hexdigest()[:16]
        return cache_dir("fmus") / "user" / f"{o.module.rpartition('.')[2]}-{digest}"
    if not spec.options:
        return default_fmu_dir()  # the same FMU as `cosim build`
    digest = hashlib.sha256(f"{spec.component}\0{key}".encode()).hexdigest()[:12]
    return default_fmu_dir() / "options" / f"{spec.component}-{digest}"


def _stamps(folder: Path) -> dict[Path, tuple[int, int]]:
    return {p: (p.stat().st_mtime_ns, p.stat().st_size) for p in folder.rglob("*.fmu")} if folder.is_dir() else {}


def unit_fmu(unit: UnitDescription) -> Path:
    """The FMU file ``unit`` runs as: its path, or its component built (cached). When a
    user's ``module:function`` component is built (not found in its cache), one line on
    stderr says where, since that folder is the user cache, not beside the scenario."""
    if unit.spec.fmu is not None:
        return Path(unit.spec.fmu)
    from cosim.build import FmuBuildError, build_fmu
    from cosim.user_components import is_function_reference

    folder = fmu_cache_dir(unit.spec)
    before = _stamps(folder)
    try:
        path = build_fmu(unit.component, folder)
    except FmuBuildError as exc:
        raise ScenarioError(Problem(unit.spec.where, f"building the FMU failed: {exc}")) from None
    if is_function_reference(unit.spec.component) and before.get(path) != _stamps(folder).get(path):
        print(f"cosim: built the FMU of {unit.name} ({unit.spec.component}): {path}", file=sys.stderr)
    return path


def _load(unit: UnitDescription) -> Unit:
    from cosim.master.units.inprocess import InProcessUnit

    if unit.backend == "inprocess":
        return InProcessUnit(unit.component, unit.name)
    path = unit_fmu(unit)
    try:
        if unit.isolated:
            from cosim.master.units.isolated import IsolatedUnit

            from cosim.master.units.isolated import STARTUP_TIMEOUT

            return IsolatedUnit(path, unit.name, unit.spec.isolate, unit.spec.isolate_startup or STARTUP_TIMEOUT)
        from cosim.master.units.fmi import open_fmu

        return open_fmu(path, unit.name)
    except CosimError as exc:
        raise ScenarioError(Problem(unit.spec.where, str(exc))) from None


def _disagreement(unit: UnitDescription, loaded: Unit) -> str | None:
    """How ``loaded`` differs from its description in what the schedule uses, or None."""
    def facts(variables):
        return {n: (v.value_reference, v.causality, v.type) for n, v in variables.items()}

    mine, theirs = facts(unit.variables), facts(loaded.variables)
    if mine == theirs:
        return None
    names = sorted(set(mine) ^ set(theirs)) or sorted(n for n in mine if mine[n] != theirs[n])
    return f"the loaded unit does not declare what its description says (variable {names[0]!r})"


@dataclass
class Assembly:
    """Everything an engine needs for one variant, and the engine chosen."""

    variant: Variant
    units: list[Unit]
    backends: dict[str, str]
    schedule: Schedule
    experiment: Experiment
    start_values: list[dict[str, float | str]]
    initial_links: tuple[Link, ...]
    engine: Engine | None = None
    description: SystemDescription | None = field(default=None, repr=False)

    def signal_units(self) -> dict[str, str]:
        """The unit of each recorded signal, from the description (else the units)."""
        if self.description is not None:
            return self.description.signal_units()
        by_name = {u.name: u for u in self.units}
        return {n: by_name[n.partition(".")[0]].variables[n.partition(".")[2]].unit
                for n in (*self.schedule.record_names, *self.schedule.text_record_names)}

    def settings(self) -> list[dict[str, float | str]]:
        """Each unit's start values as written (what a results folder records)."""
        if self.description is not None:
            return [u.settings() for u in self.description.units]
        return [dict(v) for v in self.start_values]

    def simulate(self, progress=None, sinks=None, checkpointing=None, resume_from=None) -> Recording:
        """Run the variant on its engine, the points to ``sinks`` (default: kept in
        memory); ``checkpointing``/``resume_from``: :mod:`cosim.master.checkpoint`. The
        units are closed on return."""
        engine = self.engine or get_engine("python")
        extra = {k: v for k, v in (("sinks", sinks), ("checkpointing", checkpointing),
                                   ("resume_from", resume_from)) if v is not None}
        # engines of other packages may not take these: passed only when asked for
        return engine.simulate(self.units, self.schedule, self.experiment, self.start_values,
                               self.initial_links, progress, **extra)

    def close(self) -> None:
        for u in self.units:
            u.close()


def choose_scenario_engine(scenario: Scenario, variant: Variant) -> Engine:
    """The engine ``scenario.engine`` names for ``variant`` (``auto``: the fastest that
    applies, see :func:`cosim.master.engines.registry.choose_engine`), from what the
    units are (FMUs by their archive's FMI version); raises :class:`ScenarioError` at the
    ``engine`` key when the one asked for cannot run it."""
    from cosim.master.units.fmi.archive import FmuArchive

    kinds = []
    for s in scenario.base_units_of(variant):
        version = ""
        if s.fmu is not None:
            try:
                version = FmuArchive.open(s.fmu).fmi_version
            except CosimError:
                version = ""  # describing the unit reports it
        kinds.append(kind_of(s, scenario, version))
    try:
        return choose_engine(scenario.engine, kinds)
    except EngineError as exc:
        raise ScenarioError(Problem(scenario.engine_where, str(exc))) from None


def assemble_description(d: SystemDescription) -> Assembly:
    """Load the units of the (valid) description ``d``; raises :class:`ScenarioError`."""
    d.check()
    units: list[Unit] = []
    try:
        for u in d.units:
            loaded = _load(u)
            units.append(loaded)
            why = _disagreement(u, loaded)
            if why:
                raise ScenarioError(Problem(u.spec.where, why))
    except BaseException:
        for u in units:
            u.close()
        raise
    return Assembly(d.variant, units, d.backends, d.schedule, d.experiment,
                    [u.start_values() for u in d.units], d.initial_links, d.engine, d)


def assemble(scenario: Scenario, variant: Variant | str | None = None) -> Assembly:
    """Describe ``variant`` of ``scenario`` (every problem raised at once as a
    :class:`ScenarioError`), then load its units."""
    return assemble_description(describe(scenario, variant))
