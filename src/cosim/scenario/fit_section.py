"""Reading the ``fit:`` section of a scenario file (``cosim fit`` solves it: :mod:`cosim.fit`).

::

    fit:
      parameters:                      # free parameters, shared by every experiment
        plant.J1: {bounds: [1.0e-4, 1.0e-2], log: true}
        srv02.Beq: {relative: 3, log: true}          # [nominal / 3, nominal x 3]
      experiments:
        prbs:
          scenario: rig_identification.yaml   # default: this file (paths relative to it)
          variant: prbs                       # default: the scenario's only variant
          log: logs/id_prbs.csv               # the measured log (CSV with a header)
          time: time                          # its time column (default: time)
          drive: {srv02.v1: v1, srv02.v2: v2} # input unit.name <- log column
          compare:                            # recorded signal <- log column
            plant.q1: {column: q1, noise: 1.0e-3}   # noise: std in the signal's unit
            plant.q2: {column: q2, weight: 1000}    # or weight = 1 / noise
            plant.x: x                              # a column alone: noise 1
          from: 0.5                           # window (s), optional
          to: 10.0
          estimate_initial: [plant.q1_0]      # per-experiment parameters: a list
                                              # (unbounded) or a mapping like parameters
          set: {encoder.quantised: 0}         # known values of this experiment (a quantiser's
                                              # derivative is 0: fit through the exact angle)
        check: {log: logs/check.csv, compare: {plant.q1: q1}, validation: true}  # held out
      loss: linear                     # linear | soft_l1 | huber | cauchy | arctan
      f_scale: 1.0                     # residual scale of a robust loss
      starts: 3                        # the nominal point, then points drawn in the bounds
      seed: 0
      max_evaluations: 100             # residual+Jacobian evaluations per start
      identifiability: {max_relative_std_error: 0.5, max_correlation: 0.99}

Every key is checked here (unknown keys, types, bounds, windows) with file, line and key;
what needs the units (that a parameter, input or signal exists, that a log has the
columns) is checked when the problem is built (:mod:`cosim.fit.problem`), naming the
same places.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from cosim.scenario.located import NodeReader
from cosim.scenario.schema import FitExperiment, FitSignal, FitSpec, TuneParameter, parse_endpoint
from cosim.scenario.tune_section import parse_free_parameter, unit_parameter_name

__all__ = ["parse_fit", "LOSSES"]

LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")  # scipy.optimize.least_squares
_KEYS = ("parameters", "experiments", "loss", "f_scale", "starts", "seed", "max_evaluations",
         "identifiability")
_EXPERIMENT = ("scenario", "variant", "log", "time", "drive", "compare", "from", "to",
               "estimate_initial", "validation", "set")
_IDENTIFIABILITY = ("max_relative_std_error", "max_correlation")


def _whole(r: NodeReader, node, key: str, minimum: int) -> int | None:
    v = r.number(node, key)
    if v is None:
        return None
    if v != int(v) or v < minimum:
        r.problem(node, key, f"expected a whole number >= {minimum}, got {v!r}")
        return None
    return int(v)


def _signal(r: NodeReader, knode, vnode, key: str, name: str) -> FitSignal | None:
    if parse_endpoint(name) is None:
        r.problem(knode, key, f"expected unit.signal, got {name!r}")
        return None
    where = r.where(knode, key)
    if isinstance(vnode, yaml.ScalarNode) and isinstance(r.value(vnode), str):
        return FitSignal(name, r.value(vnode), 1.0, where)
    m = r.mapping(vnode, key, ("column", "noise", "weight"), ("column",))
    if m is None or "column" not in m:
        return None
    column = r.string(m["column"][1], f"{key}.column")
    if "noise" in m and "weight" in m:
        r.problem(vnode, key, "give noise or weight (weight = 1 / noise), not both")
        return None
    noise = 1.0
    if "noise" in m:
        noise = r.number(m["noise"][1], f"{key}.noise", True)
    elif "weight" in m:
        w = r.number(m["weight"][1], f"{key}.weight", True)
        noise = None if w is None else 1.0 / w
    if column is None or noise is None:
        return None
    return FitSignal(name, column, noise, where)


def _initial(r: NodeReader, node, key: str) -> tuple[TuneParameter, ...] | None:
    out = []
    if isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            name = r.string(item, f"{key}[{i}]")
            if name is not None and unit_parameter_name(r, item, f"{key}[{i}]", name):
                out.append(TuneParameter(name, -float("inf"), float("inf"), False, None,
                                         r.where(item, f"{key}[{i}]")))
        return tuple(out)
    m = r.mapping(node, key)
    if m is None:
        return None
    for name, (kn, vn) in m.items():
        k = f"{key}.{name}"
        if unit_parameter_name(r, kn, k, name):
            p = parse_free_parameter(r, kn, vn, k, name)
            if p is not None:
                out.append(p)
    return tuple(out)


def _experiment(r: NodeReader, knode, vnode, name: str, base: Path) -> FitExperiment | None:
    key = f"fit.experiments.{name}"
    if not name.isidentifier():
        r.problem(knode, key, f"experiment names must be identifiers, got {name!r}")
        return None
    m = r.mapping(vnode, key, _EXPERIMENT, ("log", "compare"))
    if m is None or "log" not in m or "compare" not in m:
        return None
    before = len(r.problems)

    def text(k, default=None):
        return r.string(m[k][1], f"{key}.{k}") if k in m else default

    log, scenario, variant, time = text("log"), text("scenario"), text("variant"), text("time", "time")
    drive = []
    if "drive" in m:
        for target, (tk, tv) in (r.mapping(m["drive"][1], f"{key}.drive") or {}).items():
            k = f"{key}.drive.{target}"
            column = r.string(tv, k)
            if parse_endpoint(target) is None:
                r.problem(tk, k, f"expected unit.input, got {target!r}")
            elif column is not None:
                drive.append((target, column))
    compare = []
    for sname, (sk, sv) in (r.mapping(m["compare"][1], f"{key}.compare") or {}).items():
        s = _signal(r, sk, sv, f"{key}.compare.{sname}", sname)
        if s is not None:
            compare.append(s)
    if not compare and len(r.problems) == before:
        r.problem(m["compare"][1], f"{key}.compare", "give at least one signal to compare")
    start = r.number(m["from"][1], f"{key}.from") if "from" in m else None
    stop = r.number(m["to"][1], f"{key}.to") if "to" in m else None
    if start is not None and stop is not None and not stop > start:
        r.problem(m["to"][1], f"{key}.to", f"the window must end after it starts (from {start!r}, to {stop!r})")
    initial = _initial(r, m["estimate_initial"][1], f"{key}.estimate_initial") if "estimate_initial" in m else ()
    values = []
    for pname, (pk, pv) in (r.mapping(m["set"][1], f"{key}.set") or {}).items() if "set" in m else ():
        k = f"{key}.set.{pname}"
        v = r.number(pv, k)
        if unit_parameter_name(r, pk, k, pname) and v is not None:
            values.append((pname, v, r.where(pk, k)))
    validation = False
    if "validation" in m:
        validation = r.value(m["validation"][1])
        if not isinstance(validation, bool):
            r.problem(m["validation"][1], f"{key}.validation", "expected true or false")
        elif validation and initial:
            r.problem(m["estimate_initial"][0], f"{key}.estimate_initial",
                      "a validation experiment is not fitted: it estimates nothing")
    if len(r.problems) > before or None in (log, time, initial):
        return None
    return FitExperiment(name, base / log, None if scenario is None else base / scenario, variant, time,
                         tuple(drive), tuple(compare), start, stop, initial, validation,
                         r.where(knode, key), tuple(values))


def parse_fit(r: NodeReader, node: yaml.Node, base: Path) -> FitSpec | None:
    """The :class:`FitSpec` of a ``fit:`` node (paths relative to ``base``); problems filed
    in ``r``."""
    m = r.mapping(node, "fit", _KEYS, ("parameters", "experiments"))
    if m is None or "parameters" not in m or "experiments" not in m:
        return None
    before = len(r.problems)
    params = []
    for pname, (pk, pv) in (r.mapping(m["parameters"][1], "fit.parameters") or {}).items():
        key = f"fit.parameters.{pname}"
        if unit_parameter_name(r, pk, key, pname):
            p = parse_free_parameter(r, pk, pv, key, pname)
            if p is not None:
                params.append(p)
    experiments = []
    for ename, (ek, ev) in (r.mapping(m["experiments"][1], "fit.experiments") or {}).items():
        e = _experiment(r, ek, ev, ename, base)
        if e is not None:
            experiments.append(e)
    if len(r.problems) == before:
        if not params and not any(e.initial for e in experiments):
            r.problem(m["parameters"][1], "fit.parameters", "give at least one free parameter")
        if not any(not e.validation for e in experiments):
            r.problem(m["experiments"][1], "fit.experiments",
                      "give at least one experiment that is fitted (not validation: true)")
    loss = r.string(m["loss"][1], "fit.loss", LOSSES) if "loss" in m else "linear"
    f_scale = r.number(m["f_scale"][1], "fit.f_scale", True) if "f_scale" in m else 1.0
    starts = _whole(r, m["starts"][1], "fit.starts", 1) if "starts" in m else 1
    seed = _whole(r, m["seed"][1], "fit.seed", 0) if "seed" in m else 0
    budget = _whole(r, m["max_evaluations"][1], "fit.max_evaluations", 1) if "max_evaluations" in m else 100
    rse, corr = 0.5, 0.99
    if "identifiability" in m:
        im = r.mapping(m["identifiability"][1], "fit.identifiability", _IDENTIFIABILITY) or {}
        if "max_relative_std_error" in im:
            rse = r.number(im["max_relative_std_error"][1], "fit.identifiability.max_relative_std_error", True)
        if "max_correlation" in im:
            key = "fit.identifiability.max_correlation"
            corr = r.number(im["max_correlation"][1], key, True)
            if corr is not None and not corr < 1:
                r.problem(im["max_correlation"][1], key, f"must be below 1, got {corr!r}")
    if len(r.problems) > before or None in (loss, f_scale, starts, seed, budget, rse, corr):
        return None
    return FitSpec(tuple(params), tuple(experiments), loss, f_scale, starts, seed, budget, rse, corr,
                   r.where(node, "fit"))
