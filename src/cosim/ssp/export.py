"""A scenario variant as an SSP 1.0 archive: ``SystemStructure.ssd`` plus the FMUs.

* every unit is an ``ssd:Component`` whose ``source`` is ``resources/NAME.fmu`` (project
  components are built as for ``backend: fmu``; ``fmu:`` units are copied);
* its connectors are every input, output and parameter of the FMU, typed (``ssc:Real``,
  ``ssc:Integer``, ``ssc:Boolean``, with the unit as written in the FMU);
* the unit's parameter and input values go inline into one ``ssv:ParameterSet`` per
  component (``ssd:ParameterBindings``);
* connections as ``ssd:Connection``; start and stop time in ``ssd:DefaultExperiment``,
  the step size in the annotations libcosim and cosim read (see :mod:`cosim.ssp.ssd`);
* initial links (a parameter taken from another unit's output at the start time) have
  no SSP equivalent: each is resolved to its value at export, by initialising the
  source FMU with its own values, written into the target's parameter set and noted in
  a ``cosim:ResolvedInitialLinks`` annotation and the system's description.

The archive is checked against the SSP 1.0 schemas before it is written; the same
scenario gives the same bytes.
"""

from __future__ import annotations

import hashlib
import importlib
import tempfile
from dataclasses import dataclass
from pathlib import Path

import fmpy
from fmpy.fmi2 import FMU2Slave
from lxml import etree

from cosim import __version__
from cosim.errors import CosimError
from cosim.build.zipped import write_archive
from cosim.ssp.ssd import COSIM_ANNOTATION, FMU_TYPE, NS, OSP_ANNOTATION, SSD_NAME, q, schema_problems

__all__ = ["SspExportError", "export_ssp", "system_structure", "resolved_initial_links"]

_TYPES = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean"}


class SspExportError(CosimError, ValueError):
    """A scenario variant that cannot be written as SSP 1.0."""


@dataclass(frozen=True)
class _Unit:
    name: str
    fmu: Path
    resource: str  # archive name
    md: object  # fmpy ModelDescription
    values: tuple[tuple[str, float], ...]  # parameters and inputs, in order


def _number(x: float) -> str:
    return repr(float(x))


def _fmu_of(spec) -> Path:
    """The FMU file of a unit: its ``fmu:`` path, or the project component built."""
    if spec.fmu is not None:
        return Path(spec.fmu)
    from cosim import components
    from cosim.build import build_fmu, default_fmu_dir

    options = dict(spec.options)
    try:
        if ":" in spec.component:
            module, _, fn = spec.component.partition(":")
            component = getattr(importlib.import_module(module), fn)(**options)
        else:
            component = components.load(spec.component, **options)
        if not options:
            return build_fmu(component, default_fmu_dir())  # the FMU `cosim build` makes
        digest = hashlib.sha256(repr(sorted(options.items())).encode()).hexdigest()[:12]
        return build_fmu(component, default_fmu_dir() / "options" / f"{component.name}-{digest}")
    except (CosimError, ImportError, AttributeError, TypeError, ValueError) as exc:
        raise SspExportError(f"unit {spec.name!r} ({spec.source}): {exc}") from None


def _initial_values(scenario, units: dict[str, _Unit]) -> dict[tuple[str, str], tuple[float, str]]:
    """(unit, parameter) -> (value, "source.output") of every initial link, read from
    the source FMU initialised at the start time with its own values (and its own
    resolved initial links, so chains resolve in order)."""
    resolved: dict[tuple[str, str], tuple[float, str]] = {}
    links = [ls.link for ls in scenario.initial]

    def output_at_start(unit: str, output: str, seen: tuple[str, ...]) -> float:
        if unit in seen:
            raise SspExportError(f"initial links form a cycle through {' -> '.join(seen + (unit,))}")
        for l in links:
            if l.target.unit == unit and (unit, l.target.variable) not in resolved:
                value = output_at_start(l.source.unit, l.source.variable, seen + (unit,))
                resolved[(unit, l.target.variable)] = (value, str(l.source))
        u = units[unit]
        values = dict(u.values) | {p: v for (n, p), (v, _) in resolved.items() if n == unit}
        return _read_at_start(u, values, output, scenario.start_time)

    for l in links:
        if (l.target.unit, l.target.variable) not in resolved:
            value = output_at_start(l.source.unit, l.source.variable, (l.target.unit,))
            resolved[(l.target.unit, l.target.variable)] = (value, str(l.source))
    return resolved


def _read_at_start(u: _Unit, values: dict[str, float], output: str, t0: float) -> float:
    variables = {v.name: v for v in u.md.modelVariables}
    if output not in variables or variables[output].causality != "output":
        raise SspExportError(f"initial link: {u.name!r} has no output {output!r}")
    with tempfile.TemporaryDirectory(prefix="cosim-ssp-") as tmp:
        folder = fmpy.extract(str(u.fmu), tmp)
        fmu = FMU2Slave(guid=u.md.guid, unzipDirectory=folder,
                        modelIdentifier=u.md.coSimulation.modelIdentifier,
                        instanceName=u.name)
        fmu.instantiate(loggingOn=False)
        try:
            fmu.setupExperiment(startTime=t0)
            for name, value in values.items():
                v = variables[name]
                if v.type == "Real":
                    fmu.setReal([v.valueReference], [float(value)])
                elif v.type == "Boolean":
                    fmu.setBoolean([v.valueReference], [bool(value)])
                else:
                    fmu.setInteger([v.valueReference], [int(value)])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            v = variables[output]
            read = {"Real": fmu.getReal, "Boolean": fmu.getBoolean}.get(v.type, fmu.getInteger)
            value = float(read([v.valueReference])[0])
            fmu.terminate()
        finally:
            fmu.freeInstance()
    return value


def _connector(parent, name: str, kind: str, v) -> None:
    c = etree.SubElement(parent, q("ssd:Connector"), name=name, kind=kind)
    typ = _TYPES.get(v.type)
    if typ is None:
        raise SspExportError(f"variable {name!r}: type {v.type} has no connector type here")
    etree.SubElement(c, q(f"ssc:{typ}"))


def _parameter(parent, name: str, v, value: float) -> None:
    p = etree.SubElement(parent, q("ssv:Parameter"), name=name)
    typ = _TYPES[v.type]
    text = {"Real": _number(value), "Integer": str(int(value)),
            "Boolean": "true" if value else "false"}[typ]
    etree.SubElement(p, q(f"ssv:{typ}"), value=text)


def _annotation(parent, kind: str):
    anns = etree.SubElement(parent, q("ssd:Annotations"))
    return etree.SubElement(anns, q("ssc:Annotation"), type=kind)


def system_structure(scenario, variant, units: list[_Unit],
                     resolved: dict[tuple[str, str], tuple[float, str]]) -> etree._Element:
    """The ``SystemStructure.ssd`` tree of ``variant``."""
    name = scenario.name if variant.name == scenario.name else f"{scenario.name}_{variant.name}"
    root = etree.Element(q("ssd:SystemStructureDescription"), nsmap={
        k: NS[k] for k in ("ssd", "ssc", "ssv", "osp", "cosim")},
        version="1.0", name=name, generationTool=f"cosim {__version__}")
    note = scenario.description or variant.label
    if resolved:
        note += (" (initial links resolved to values at export: "
                 + ", ".join(f"{u}.{p} = {src}" for (u, p), (_, src) in resolved.items()) + ")")
    system = etree.SubElement(root, q("ssd:System"), name=name, description=note)
    elements = etree.SubElement(system, q("ssd:Elements"))
    for u in units:
        comp = etree.SubElement(elements, q("ssd:Component"), name=u.name, type=FMU_TYPE,
                                source=u.resource)
        conns = etree.SubElement(comp, q("ssd:Connectors"))
        variables = [v for v in u.md.modelVariables
                     if v.causality in ("input", "output", "parameter")]
        for v in variables:
            _connector(conns, v.name, v.causality, v)
        by_name = {v.name: v for v in variables}
        values = dict(u.values) | {p: v for (n, p), (v, _) in resolved.items() if n == u.name}
        if values:
            bindings = etree.SubElement(comp, q("ssd:ParameterBindings"))
            binding = etree.SubElement(bindings, q("ssd:ParameterBinding"))
            pv = etree.SubElement(binding, q("ssd:ParameterValues"))
            pset = etree.SubElement(pv, q("ssv:ParameterSet"), version="1.0", name=u.name)
            params = etree.SubElement(pset, q("ssv:Parameters"))
            for pname, value in values.items():
                if pname not in by_name:
                    raise SspExportError(f"unit {u.name!r} has no parameter or input {pname!r}")
                _parameter(params, pname, by_name[pname], value)
        mine = [(p, v, src) for (n, p), (v, src) in resolved.items() if n == u.name]
        if mine:
            ann = etree.SubElement(_annotation(comp, COSIM_ANNOTATION),
                                   q("cosim:ResolvedInitialLinks"))
            for pname, value, src in mine:
                etree.SubElement(ann, q("cosim:Link"), parameter=pname, source=src,
                                 value=_number(value))
    if scenario.connections:
        connections = etree.SubElement(system, q("ssd:Connections"))
        for ls in scenario.connections:
            l = ls.link
            etree.SubElement(connections, q("ssd:Connection"),
                             startElement=l.source.unit, startConnector=l.source.variable,
                             endElement=l.target.unit, endConnector=l.target.variable)
    experiment = etree.SubElement(root, q("ssd:DefaultExperiment"),
                                  startTime=_number(scenario.start_time),
                                  stopTime=_number(scenario.stop_time))
    anns = etree.SubElement(experiment, q("ssd:Annotations"))
    osp = etree.SubElement(anns, q("ssc:Annotation"), type=OSP_ANNOTATION)
    algorithm = etree.SubElement(osp, q("osp:Algorithm"))
    etree.SubElement(algorithm, q("osp:FixedStepAlgorithm"),
                     baseStepSize=_number(scenario.step_size))
    ours = etree.SubElement(anns, q("ssc:Annotation"), type=COSIM_ANNOTATION)
    etree.SubElement(ours, q("cosim:Experiment"), algorithm=scenario.algorithm,
                     stepSize=_number(scenario.step_size))
    return root


def _resource_names(specs, paths: list[Path]) -> list[str]:
    """``resources/<file name>``; FMUs of different content under one name get a hash."""
    names, taken = [], {}
    for path in paths:
        data = path.read_bytes()
        name = f"resources/{path.name}"
        if name in taken and taken[name] != data:
            name = f"resources/{path.stem}-{hashlib.sha256(data).hexdigest()[:8]}{path.suffix}"
        taken[name] = data
        names.append(name)
    return names


def export_ssp(scenario, variant: str | None = None, out: Path | str | None = None) -> Path:
    """Write ``variant`` of ``scenario`` (default: the first of the comparison set) as an
    SSP 1.0 archive at ``out`` (default ``NAME_VARIANT.ssp`` in the working directory)."""
    names = scenario.variant_names()
    if variant is None:
        variant = names[0]
    if variant not in names:
        raise SspExportError(f"{scenario.path}: no variant {variant!r}; variants: {', '.join(names)}")
    v = scenario.variant(variant)
    specs = scenario.units_of(v)
    paths = [_fmu_of(s) for s in specs]
    resources = _resource_names(specs, paths)
    units = []
    for spec, path, resource in zip(specs, paths, resources):
        md = fmpy.read_model_description(str(path))
        if md.fmiVersion != "2.0" or md.coSimulation is None:
            raise SspExportError(f"unit {spec.name!r}: {path} is not an FMI 2.0 co-simulation FMU")
        units.append(_Unit(spec.name, path, resource, md, tuple(spec.parameters) + tuple(spec.inputs)))
    resolved = _initial_values(scenario, {u.name: u for u in units})
    root = system_structure(scenario, v, units, resolved)
    problems = schema_problems(root)
    if problems:
        raise SspExportError(f"the SSD does not validate against SSP 1.0: {problems[0]}")
    text = etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)
    entries = {SSD_NAME: text}
    for u in units:
        entries[u.resource] = u.fmu.read_bytes()
    if out is None:
        stem = scenario.name if v.name == scenario.name else f"{scenario.name}_{v.name}"
        out = Path(f"{stem}.ssp")
    return write_archive(Path(out), entries, first=SSD_NAME)


def resolved_initial_links(path: Path | str) -> list[str]:
    """``unit.parameter = value (from source.output)`` for each initial link resolved in
    the SSP archive at ``path`` (read back from its annotations)."""
    import zipfile

    with zipfile.ZipFile(path) as zf:
        root = etree.fromstring(zf.read(SSD_NAME))
    out = []
    for comp in root.iterfind("ssd:System/ssd:Elements/ssd:Component", NS):
        for link in comp.iterfind("ssd:Annotations/ssc:Annotation/cosim:ResolvedInitialLinks/cosim:Link", NS):
            out.append(f"{comp.get('name')}.{link.get('parameter')} = {link.get('value')} "
                       f"(from {link.get('source')})")
    return out
