"""An FMU archive apart from its running instances: checked, parsed and cached by content.

:meth:`FmuArchive.open` is the one door to an FMU file for every static question (FMI
version, DefaultExperiment, variables with their metadata, output dependencies, model
identifier, token): the archive is checked (:func:`~cosim.master.units.fmi.fmi2.archive_problem`)
and its modelDescription.xml parsed once per content, whatever asks; nothing is loaded
or executed. The FMI instances (:mod:`.fmi2`, :mod:`.fmi3`) are built on it.
"""

from __future__ import annotations

import hashlib
import threading
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from cosim.master.unit import UnitVariable

__all__ = ["FmuArchive", "open_count"]

_CACHE: dict[str, "FmuArchive"] = {}  # content digest -> parsed archive (a cache, not config)
_LOCK = threading.Lock()
_OPENED = [0]  # how many archives were checked and parsed in this process (tests count)


def open_count() -> int:
    """How many times an archive was checked and parsed in this process (each content once)."""
    return _OPENED[0]


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(1 << 20):
            h.update(chunk)
    return h.hexdigest()


@dataclass(frozen=True, eq=False)
class FmuArchive:
    """One FMU file's static facts. ``variables`` are flat scalars (FMI 3.0 arrays as
    elements ``NAME[i,j]``); ``output_dependencies`` maps each output to the inputs it
    depends on directly; ``default_experiment`` has the keys it gives of ``start_time``,
    ``stop_time``, ``step_size`` (s)."""

    path: Path
    digest: str
    fmi_version: str
    model_identifier: str
    token: str
    variables: Mapping[str, UnitVariable]
    output_dependencies: Mapping[str, tuple[str, ...]]
    default_experiment: Mapping[str, float]
    model_description: Any = field(repr=False)
    co_simulation: bool = True
    model_exchange: bool = False

    @classmethod
    def open(cls, path: str | Path) -> "FmuArchive":
        """The archive at ``path``, parsed once per content. Raises
        :class:`~cosim.master.units.fmi.fmi2.FmuLoadError` (``PATH: what is wrong``)."""
        from cosim.master.units.fmi.fmi2 import FmuLoadError

        path = Path(path)
        if not path.is_file():
            raise FmuLoadError(f"FMU not found: {path}")
        digest = _digest(path)
        with _LOCK:
            hit = _CACHE.get(digest)
        if hit is not None:
            return hit if hit.path == path else _replace_path(hit, path)
        archive = _parse(path, digest)
        with _LOCK:
            _CACHE[digest] = archive
        return archive


def _replace_path(a: FmuArchive, path: Path) -> FmuArchive:
    import dataclasses

    return dataclasses.replace(a, path=path)


def _parse(path: Path, digest: str) -> FmuArchive:
    from fmpy import read_model_description

    from cosim.master.units.fmi.fmi2 import FmuLoadError, _one_line, archive_problem

    problem = archive_problem(path)
    if problem:
        raise FmuLoadError(f"{path}: {problem}")
    try:
        md = read_model_description(str(path))
    except Exception as exc:  # fmpy raises plain exceptions for broken descriptions
        raise FmuLoadError(f"{path}: cannot read modelDescription.xml: {_one_line(exc)}") from None
    _OPENED[0] += 1
    if md.fmiVersion == "3.0":
        variables, deps = _variables3(path, md)
    else:
        variables, deps = _variables2(path, md)
    cs = md.coSimulation
    me = md.modelExchange
    ident = (cs or me).modelIdentifier if (cs or me) is not None else ""
    return FmuArchive(path, digest, md.fmiVersion, ident,
                      (md.instantiationToken if md.fmiVersion == "3.0" else md.guid) or "",
                      variables, deps, _default_experiment(path, md), md, cs is not None,
                      me is not None)


def _default_experiment(path: Path, md) -> dict[str, float]:
    from cosim.master.units.fmi.fmi2 import FmuLoadError

    de = md.defaultExperiment
    out: dict[str, float] = {}
    if de is None:
        return out
    for key, attr in (("start_time", "startTime"), ("stop_time", "stopTime"), ("step_size", "stepSize")):
        text = getattr(de, attr, None)
        if text is not None:
            try:
                out[key] = float(text)
            except ValueError:
                raise FmuLoadError(f"{path}: DefaultExperiment {attr}={text!r} is not a number") from None
    return out


def _variables2(path: Path, md):
    from cosim.master.units.fmi.fmi2 import FmuLoadError, _unit_variable

    variables = {}
    for sv in md.modelVariables:
        try:
            variables[sv.name] = _unit_variable(sv)
        except ValueError as exc:
            raise FmuLoadError(f"{path}: variable {sv.name!r}: start {exc}") from None
    inputs = tuple(sv.name for sv in md.modelVariables if sv.causality == "input")
    listed = {u.variable.name: u for u in md.outputs}
    deps = {}
    for sv in md.modelVariables:
        if sv.causality == "output":
            u = listed.get(sv.name)
            deps[sv.name] = inputs if u is None or u.dependencies is None else tuple(
                d.name for d in u.dependencies if d.causality == "input")
    return variables, deps


def _variables3(path: Path, md):
    """Placeholder until the FMI 3.0 import is built on the archive: the elements as
    :class:`~cosim.master.units.fmi.fmi3.Fmu3Unit` names them."""
    from cosim.master.units.fmi.fmi3 import _EXCHANGED, _element_names
    from cosim.master.units.fmi.fmi2 import FmuLoadError, parse_start

    import numpy as np

    variables: dict[str, UnitVariable] = {}
    names_of: dict[str, list[str]] = {}
    for sv in md.modelVariables:
        shape = tuple(sv.shape or ())
        size = int(np.prod(shape)) if shape else 1
        names = _element_names(sv.name, shape) if shape else [sv.name]
        texts = str(sv.start).split() if (sv.start is not None and shape) else [sv.start] * size
        exchanged = _EXCHANGED.get(sv.type)
        kind = exchanged[0] if exchanged else ("Int64 Enumeration" if sv.type == "Enumeration" else sv.type)
        for k, element in enumerate(names):
            try:
                text = texts[k] if len(texts) == size else texts[0]
                start = parse_start(kind, text) if exchanged else None
            except (ValueError, IndexError) as exc:
                raise FmuLoadError(f"{path}: variable {sv.name!r}: start {exc}") from None
            variables[element] = UnitVariable(element, int(sv.valueReference), sv.causality, kind, start,
                                              getattr(sv, "unit", None) or "", sv.description or "")
        names_of[sv.name] = names
    inputs = tuple(n for n, v in variables.items() if v.causality == "input")
    listed = {u.variable.name: u for u in md.outputs}
    deps: dict[str, tuple[str, ...]] = {}
    for sv in md.modelVariables:
        if sv.causality != "output":
            continue
        u = listed.get(sv.name)
        d = inputs if u is None or u.dependencies is None else tuple(
            e for dv in u.dependencies if dv.causality == "input" for e in names_of[dv.name])
        for element in names_of[sv.name]:
            deps[element] = d
    return variables, deps
