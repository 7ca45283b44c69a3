"""Loading a scenario file: YAML -> :class:`~cosim.scenario.schema.Scenario`.

Format (every key except ``components`` is optional; ``start_time``, ``stop_time`` and
``step_size`` left out come from the first FMU whose ``<DefaultExperiment>`` gives them)::

    name: uncertain                 # default: the file name without .yaml
    description: ...
    start_time: 0.0                 # s
    stop_time: 10.0                 # s, a whole number of steps after start_time
    step_size: 0.001                # s, the communication step h
    algorithm: gauss_seidel         # gauss_seidel | jacobi
    backend: auto                   # auto | fmu | inprocess (project components)
    engine: auto                    # auto | fused | c | python (cosim.master.engines.registry)
    components:
      plant:
        component: fivebar          # catalog name, or "module:function": module.py (or
                                    # package/module.py, or "./dir/file.py:function")
                                    # beside this file, else an installed module
        options: {mode: 1}          # component(**options); a data file (table's
                                    # file) is relative to this file
        parameters: {q1_0: 1.2}     # set before initialisation (true/false: 1/0)
        inputs: {tau_d1: 0.0}       # constant value; such an input needs no connection
        start: {x: 2.0}             # start value of any variable FMI 2.0 lets an importer
                                    # set (initial exact or approx; inputs)
        backend: inprocess          # per-unit override
        isolate: {timeout: 10}      # or true: the FMU in a child process (a crash or hang fails the run);
                                    # timeout: s a call (60), startup_timeout: s to start and initialise (60)
      other:
        fmu: ../fmus/other.fmu      # any FMI 2.0 or 3.0 CS FMU, relative to this file
        parameters: {mode: drive, label: "left"}   # Enumeration items by name; Strings
    initial:                        # parameter <- output at start_time
      - reference.q1_ref -> plant.q1_0
    connections:
      - plant.q1 -> controller.q1
    record: [plant.q1, controller.tau1]   # default: every output of every unit; FMUs
                                          # also locals, derivatives, parameters
    parameter_files: [tuned/all.yaml]   # {unit.parameter: value} files, for every variant
    variants:                       # the comparison set; default: the system once
      cmac_sd:
        label: CMAC with signed distance
        components: {controller: {component: cmac_sd}}   # replaces the unit
        parameter_files: [tuned/cmac_sd.yaml]            # this variant's values
    tune: ...                       # cosim tune: see cosim.scenario.tune_section
                                    # metrics, notes, units shown: cosim.scenario.metrics_section
    fit: ...                        # cosim fit: see cosim.scenario.fit_section
    requirements: ...               # checked by cosim run: see cosim.scenario.requirements_section
    output: {format: parquet, interval: 0.01}   # how cosim run writes: see cosim.scenario.output_section
    metrics:                        # NAME: {REDUCER: expression, [from, to, unit, label, group]}
      mse_A: {mean_square: reference.q1_ref - plant.q1, unit: mrad^2, label: mse_A}   # unit: shown in
      chattering_A: {total_variation_rate: controller.tau1, from: 4.0}
    notes: [the untuned cmac_sd learns too slowly in 10 s: see learning.yaml]   # under the table
    figures:                        # default: one figure per unit; see cosim.scenario.figures_section
      joints:
        title: joint positions
        panels:
          - {signals: [plant.q1], reference: [reference.q1_ref], ylabel: q1 (rad)}
      path: {xy: {x: plant.x, y: plant.y, x_ref: reference.x_ref, y_ref: reference.y_ref, scale: 1e3}}

Values under ``parameters``, ``inputs``, ``start``: numbers, true/false, or text (String
variables, Enumeration items by name); each is checked against the unit's variables when
the system is described (:func:`cosim.scenario.description.describe`, by
:func:`cosim.master.unit.typed_value`), before any unit is loaded.

Reducers: cosim.signals.reducers; expressions (signal arithmetic, functions, ``t``):
cosim.signals.expressions.

:func:`scenario_problems` returns every problem found; :func:`load_scenario` raises the
first as a one-line :class:`~cosim.scenario.located.ScenarioError` (file:line: key: ...).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from cosim.master.engines.registry import ENGINE_NAMES
from cosim.master.schedule import ALGORITHMS, Endpoint, Link
from cosim.scenario.located import NodeReader, Problem, ScenarioError, compose_file
from cosim.scenario.parameter_files import read_parameter_file
from cosim.scenario.timeline import timeline_problem
from cosim.scenario.figures_section import parse_figures
from cosim.scenario.fit_section import parse_fit
from cosim.scenario.output_section import output_plan, parse_output
from cosim.scenario.tune_section import parse_tune
from cosim.scenario.metrics_section import parse_metrics, parse_notes
from cosim.scenario.requirements_section import parse_requirements
from cosim.scenario.schema import (
    BACKENDS,
    LinkSpec,
    MetricSpec,
    MetricsSpec,
    Scenario,
    UnitSpec,
    Variant,
    parse_endpoint,
)

__all__ = ["load_scenario", "scenario_problems", "parse_endpoint", "start_value"]

_TOP = (
    "name",
    "description",
    "start_time",
    "stop_time",
    "step_size",
    "algorithm",
    "backend",
    "engine",
    "components",
    "initial",
    "connections",
    "record",
    "variants",
    "metrics",
    "figures",
    "notes",
    "tune",
    "fit",
    "output",
    "parameter_files",
    "sweep",  # read by cosim.sweep.spec; a scenario run ignores it
    "regress",  # read by cosim.regression_signals; a scenario run ignores it
    "requirements",
)
_UNIT = ("component", "fmu", "options", "parameters", "inputs", "start", "backend", "isolate")
_VALUES = ("parameters", "inputs", "start")


def _endpoint(r: NodeReader, node: yaml.Node, key: str) -> Endpoint | None:
    s = r.string(node, key)
    if s is None:
        return None
    end = parse_endpoint(s)
    if end is None:
        r.problem(node, key, f"expected unit.variable, got {s!r}")
    return end


def _links(r: NodeReader, node: yaml.Node, key: str) -> tuple[LinkSpec, ...]:
    out = []
    for i, item in enumerate(r.sequence(node, key) or []):
        k = f"{key}[{i}]"
        s = r.string(item, k)
        if s is None:
            continue
        parts = s.split("->")
        ends = [parse_endpoint(p) for p in parts] if len(parts) == 2 else [None]
        if None in ends:
            r.problem(item, k, f"expected 'unit.output -> unit.input', got {s!r}")
            continue
        out.append(LinkSpec(Link(ends[0], ends[1]), r.where(item, k)))
    return tuple(out)


def start_value(r: NodeReader, node: yaml.Node, key: str) -> float | str | None:
    """A value set on a variable: a finite number, true/false as 1.0/0.0 (as every value
    travels), or a text (a String, an Enumeration item); None after filing a problem.
    A plain scalar that reads as a number (``1e-3``) is the number; quoted, it is text."""
    v = r.value(node) if isinstance(node, yaml.ScalarNode) else None
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, str) and node.style is None:
        try:
            v = float(v)
        except ValueError:
            return v
    if isinstance(v, str):
        return v
    if not isinstance(v, (int, float)):
        r.problem(node, key, f"expected a number, true/false or a text, got {r.kind(node, v)}")
        return None
    try:
        x = float(v)
    except OverflowError:
        x = float("inf")
    if x != x or x in (float("inf"), float("-inf")):
        r.problem(node, key, f"expected a finite number, got {v!r}")
        return None
    return x


def _values(r: NodeReader, node: yaml.Node, key: str, where: list) -> tuple[tuple[str, float | str], ...]:
    out = []
    for name, (knode, vnode) in (r.mapping(node, key) or {}).items():
        v = start_value(r, vnode, f"{key}.{name}")
        if v is not None:
            out.append((name, v))
            where.append((f"{key.rsplit('.', 1)[-1]}.{name}", r.where(knode, f"{key}.{name}")))
    return tuple(out)


def _unit(r: NodeReader, name: str, knode: yaml.Node, node: yaml.Node, key: str, base: Path):
    if not name.isidentifier():
        r.problem(knode, key, f"unit names must be identifiers, got {name!r}")
        return None
    m = r.mapping(node, key, _UNIT)
    if m is None:
        return None
    kinds = [k for k in ("component", "fmu") if k in m]
    if len(kinds) != 1:
        r.problem(knode, key, "give exactly one of 'component' or 'fmu'")
        return None
    wheres: list = []
    component = fmu = backend = None
    options: tuple = ()
    if "component" in m:
        component = r.string(m["component"][1], f"{key}.component")
        wheres.append(("component", r.where(m["component"][0], f"{key}.component")))
    else:
        s = r.string(m["fmu"][1], f"{key}.fmu")
        fmu = (base / s).resolve() if s is not None else None
        for k in ("options", "backend"):
            if k in m:
                r.problem(m[k][0], f"{key}.{k}", f"{k!r} applies to project components only")
    if "options" in m and component is not None:
        opts = r.mapping(m["options"][1], f"{key}.options")
        if opts is not None:
            options = tuple((k, _file_option(component, k, r.value(v), base)) for k, (_, v) in opts.items())
            wheres.append(("options", r.where(m["options"][0], f"{key}.options")))
    if "backend" in m and component is not None:
        backend = r.string(m["backend"][1], f"{key}.backend", BACKENDS)
    isolate, isolate_startup = _isolate(r, m["isolate"][1], f"{key}.isolate") if "isolate" in m else (None, None)
    if "isolate" in m and isolate is not None and backend == "inprocess":
        r.problem(m["isolate"][0], f"{key}.isolate", "an isolated unit runs as an FMU; drop backend: inprocess")
    params, inputs, start = (_values(r, m[k][1], f"{key}.{k}", wheres) if k in m else () for k in _VALUES)
    if component is None and fmu is None:
        return None
    return UnitSpec(
        name, component, fmu, options, params, inputs, backend, r.where(knode, key), tuple(wheres),
        start=start, isolate=isolate, isolate_startup=isolate_startup, base=base.resolve() if component is not None and ":" in component else None,
    )


def _file_option(component: str | None, key: str, value, base: Path):
    """``value`` of option ``key``, a data file's path relative to the scenario file made
    absolute (the options ``cosim.components.FILE_OPTIONS`` names)."""
    from cosim.components import FILE_OPTIONS

    if isinstance(value, str) and value and key in FILE_OPTIONS.get(component or "", ()):
        return str((base / value).resolve())
    return value


def _isolate(r: NodeReader, node: yaml.Node, key: str) -> tuple[float | None, float | None]:
    """``isolate: true`` (the default limits), ``false``, or ``{timeout: S, startup_timeout:
    S0}`` (either or both): (timeout per call, start-up limit or None for the default)."""
    from cosim.master.units.isolated import DEFAULT_TIMEOUT

    if isinstance(node, yaml.ScalarNode) and isinstance(r.value(node), bool):
        return (DEFAULT_TIMEOUT if r.value(node) else None), None
    m = r.mapping(node, key, ("timeout", "startup_timeout"))
    if m is None:
        return None, None
    timeout = r.number(m["timeout"][1], f"{key}.timeout", True) if "timeout" in m else DEFAULT_TIMEOUT
    startup = r.number(m["startup_timeout"][1], f"{key}.startup_timeout", True) if "startup_timeout" in m else None
    return timeout, startup


def _units(r: NodeReader, node: yaml.Node, key: str, base: Path) -> tuple[UnitSpec, ...]:
    out = []
    for name, (knode, vnode) in (r.mapping(node, key) or {}).items():
        u = _unit(r, name, knode, vnode, f"{key}.{name}", base)
        if u is not None:
            out.append(u)
    return tuple(out)


def _parameter_files(r: NodeReader, node: yaml.Node, key: str, base: Path) -> tuple:
    """The overrides of every parameter file listed (relative to the scenario file)."""
    out = []
    for i, item in enumerate(r.sequence(node, key) or []):
        text = r.string(item, f"{key}[{i}]")
        if text is None:
            continue
        path = (base / text).resolve()
        if not path.is_file():
            r.problem(item, f"{key}[{i}]", f"parameter file not found: {path}")
            continue
        overrides, problems = read_parameter_file(path)
        r.problems.extend(problems)
        out.extend(overrides)
    return tuple(out)


def _variants(r: NodeReader, node: yaml.Node, base: Path) -> tuple[Variant, ...]:
    out = []
    for name, (knode, vnode) in (r.mapping(node, "variants") or {}).items():
        key = f"variants.{name}"
        if not name.isidentifier():
            r.problem(knode, key, f"variant names must be identifiers, got {name!r}")
            continue
        m = r.mapping(vnode, key, ("label", "components", "parameter_files"))
        if m is None:
            continue
        label = r.string(m["label"][1], f"{key}.label") if "label" in m else name
        units = _units(r, m["components"][1], f"{key}.components", base) if "components" in m else ()
        files = _parameter_files(r, m["parameter_files"][1], f"{key}.parameter_files", base) \
            if "parameter_files" in m else ()
        out.append(Variant(name, label or name, units, r.where(knode, key), files))
    return tuple(out)




_EXPERIMENT = ("start_time", "stop_time", "step_size")
_ATTRIBUTE = {"stop_time": "stopTime", "step_size": "stepSize"}  # for messages: the XML's words


def _experiment(r: NodeReader, root: yaml.Node, m: dict, units, start, stop, step):
    """start_time, stop_time, step_size: as written, else from the first FMU (in
    declaration order) whose DefaultExperiment gives them
    (:attr:`~cosim.master.units.fmi.archive.FmuArchive.default_experiment`); start_time 0
    otherwise. An FMU that cannot be read is skipped here (describing the units reports
    it)."""
    given = dict(zip(_EXPERIMENT, (start, stop, step)))
    missing = [k for k in _EXPERIMENT if k not in m]
    if missing and not r.problems and any(u.fmu is not None for u in units):
        from cosim.errors import CosimError
        from cosim.master.units.fmi.archive import FmuArchive

        for u in units:
            if u.fmu is None or not missing:
                continue
            try:
                de = FmuArchive.open(u.fmu).default_experiment
            except CosimError:
                continue
            for k in [k for k in missing if k in de]:
                if k == "step_size" and not de[k] > 0:
                    continue
                given[k] = de[k]
                missing.remove(k)
    if given["start_time"] is None and "start_time" not in m:
        given["start_time"] = 0.0
    for k in _EXPERIMENT[1:]:
        if given[k] is None and k not in m:
            r.problem(root, k, f"missing required key (and no FMU's DefaultExperiment gives {_ATTRIBUTE[k]})")
    return given["start_time"], given["stop_time"], given["step_size"]


def _parse(path: Path) -> tuple[Scenario | None, list[Problem]]:
    root = compose_file(path)
    r = NodeReader(str(path))
    if root is None:
        r.problem(None, "(top level)", "empty scenario file")
        return None, r.problems
    if not isinstance(root, yaml.MappingNode):
        r.problem(root, "scenario", f"expected a mapping of keys, got {r.kind(root)}")
        return None, r.problems
    m = r.mapping(root, "", _TOP, ("components",))
    if m is None:
        return None, r.problems
    base = path.parent

    def get(key, fn, default, *args):
        return fn(m[key][1], key, *args) if key in m else default

    name = get("name", r.string, path.stem)
    if name is not None and not name.replace("-", "_").isidentifier():
        r.problem(m["name"][1], "name", f"scenario names must be identifiers, got {name!r}")
    description = get("description", r.string, "")
    start = get("start_time", r.number, None)
    stop = get("stop_time", r.number, None)
    step = get("step_size", r.number, None, True)
    algorithm = get("algorithm", r.string, "gauss_seidel", ALGORITHMS)
    backend = get("backend", r.string, "auto", BACKENDS)
    engine = get("engine", r.string, "auto", ENGINE_NAMES)
    units = _units(r, m["components"][1], "components", base) if "components" in m else ()
    if "components" in m and not units and not r.problems:
        r.problem(m["components"][1], "components", "no components")
    start, stop, step = _experiment(r, root, m, units, start, stop, step)
    connections = _links(r, m["connections"][1], "connections") if "connections" in m else ()
    initial = _links(r, m["initial"][1], "initial") if "initial" in m else ()
    record = None
    if "record" in m:
        items = r.sequence(m["record"][1], "record") or []
        record = []
        for i, item in enumerate(items):
            end = _endpoint(r, item, f"record[{i}]")
            if end is not None:
                record.append((end, r.where(item, f"record[{i}]")))
        record = tuple(record)
    variants = _variants(r, m["variants"][1], base) if "variants" in m else ()
    notes = parse_notes(r, m["notes"][1]) if "notes" in m else ()
    metrics = parse_metrics(r, m["metrics"][1], notes) if "metrics" in m else MetricsSpec((), notes)
    figures = parse_figures(r, m["figures"][1], tuple(v.name for v in variants)) if "figures" in m else None
    tune = None
    if "tune" in m:
        tune = parse_tune(r, m["tune"][1], metrics.names())
        if tune is not None:  # cosim run reports the tune objective as a metric
            metrics = MetricsSpec(metrics.metrics + (MetricSpec(
                "objective", "sum", None, unit="", label="tune objective", group="tune",
                where=tune.where, terms=tune.objective),), metrics.notes)
    fit = parse_fit(r, m["fit"][1], base) if "fit" in m else None
    requirements = parse_requirements(r, m["requirements"][1], metrics.names()) if "requirements" in m else ()
    output = parse_output(r, m["output"][1]) if "output" in m else None
    if output is not None and output.interval is not None and step is not None:
        try:  # checked here against the file's step too, so a bad file fails before a run
            output_plan(output, step)
        except ScenarioError as exc:
            r.problems.extend(exc.problems)
    files = _parameter_files(r, m["parameter_files"][1], "parameter_files", base) if "parameter_files" in m else ()
    if None not in (start, stop, step) and (why := timeline_problem(start, stop, step)):
        key = why[0]
        r.problem(m[key][1] if key in m else root, key, why[1])
    if r.problems or None in (name, description, start, stop, step, algorithm, backend, engine):
        return None, r.problems
    where = r.where(root, "(top level)")
    cwhere = r.where(m["connections"][0], "connections") if "connections" in m else where
    scenario = Scenario(
        path, name, description, start, stop, step, algorithm, backend, units,
        connections, initial, record, variants, metrics, where, cwhere, engine,
        r.where(m["engine"][0], "engine") if "engine" in m else where, (), figures, tune,
        files, fit, requirements, output,
    )
    return scenario, r.problems


def scenario_problems(path: str | Path) -> list[Problem]:
    """Every structural problem of the scenario file at ``path`` (empty when valid)."""
    try:
        return _parse(Path(path))[1]
    except ScenarioError as exc:
        return exc.problems


def load_scenario(path: str | Path) -> Scenario:
    """The :class:`Scenario` of the YAML file at ``path``; raises :class:`ScenarioError`
    (one line). An SSP archive is read by :func:`cosim.ssp.load_system`."""
    if Path(path).suffix.lower() == ".ssp":
        raise ScenarioError(f"{path}: an SSP archive, not a scenario file (cosim.ssp.load_system reads both)")
    scenario, problems = _parse(Path(path))
    if problems or scenario is None:
        raise ScenarioError(problems or [f"{path}: cannot read scenario"])
    return scenario
