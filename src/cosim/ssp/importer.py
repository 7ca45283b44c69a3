"""An SSP 1.0 archive as a :class:`~cosim.scenario.schema.Scenario` (``cosim run X.ssp``).

Supported: one flat ``ssd:System`` of FMI 2.0 co-simulation FMUs inside the archive
(``ssd:Component`` of type ``application/x-fmu-sharedlibrary``), their connections,
parameter and input values from ``ssd:ParameterBindings`` (inline
``ssd:ParameterValues`` or an ``.ssv`` file in the archive; Real, Integer, Boolean;
bindings later in the list win), and ``ssd:DefaultExperiment`` start and stop time with
the step size from the ``osp:FixedStepAlgorithm`` annotation (or cosim's own, which also
names the algorithm; default Jacobi, as SSP masters step). Everything else that changes
the meaning of the system is refused with one line naming the element (nested systems,
signal dictionaries, connections to the system's own connectors, transformations on
connections, parameter mappings, FMI 1.0 or Model-Exchange-only FMUs, FMUs outside the
archive). The FMUs are unpacked into ``$XDG_CACHE_HOME/cosim/ssp/<hash of the
archive>/`` (default ``~/.cache``) and nowhere else; each is read through
:meth:`~cosim.master.units.fmi.archive.FmuArchive.open` (the archive checks, the one
parse of modelDescription.xml). The scenario returned goes through the loader's rules:
the experiment by :func:`cosim.scenario.timeline.timeline`, every value when the
system is described (:func:`cosim.scenario.description.describe`), each problem naming
the SSD's line.
"""

from __future__ import annotations

import hashlib
import os
import posixpath
import tempfile
import zipfile
from pathlib import Path

from lxml import etree

from cosim.errors import CosimError
from cosim.ssp.ssd import COSIM_ANNOTATION, FMU_TYPE, NS, OSP_ANNOTATION, SSD_NAME, q

__all__ = ["SspImportError", "load_ssp", "ssp_cache_dir"]

_INFO = {q("ssd:ElementGeometry"), q("ssd:ConnectorGeometry"), q("ssd:ConnectionGeometry"),
         q("ssd:SystemGeometry"), q("ssd:GraphicalElements"), q("ssd:Annotations")}


class SspImportError(CosimError, ValueError):
    """An SSP archive cosim cannot run as it is; the message names file, line and element."""


def ssp_cache_dir() -> Path:
    """Where imported SSPs are unpacked: next to the FMU cache (``.../cosim/ssp``)."""
    from cosim.build.builder import user_cache_fmu_dir

    return user_cache_fmu_dir().parent / "ssp"


def _name(element) -> str:
    prefix = {v: k for k, v in NS.items()}
    ns, _, local = element.tag[1:].partition("}") if element.tag.startswith("{") else ("", "", element.tag)
    return f"{prefix.get(ns, ns)}:{local}" if ns else local


class _Reader:
    def __init__(self, path: Path, member: str = SSD_NAME):
        self.path, self.member = path, member

    def fail(self, element, message: str) -> SspImportError:
        line = getattr(element, "sourceline", None) or 0
        return SspImportError(f"{self.path}:{self.member}:{line}: {_name(element)}: {message}")

    def refuse_children(self, element, allowed: set[str]) -> None:
        for child in element:
            if isinstance(child.tag, str) and child.tag not in allowed | _INFO:
                raise self.fail(child, f"not supported in {_name(element)} (cosim runs flat "
                                       "systems of FMI 2.0 co-simulation FMUs)")


def _number(reader: _Reader, element, text: str | None, what: str) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        raise reader.fail(element, f"{what} {text!r} is not a number") from None


def _parameter_values(reader: _Reader, pset) -> list[tuple[str, float, int]]:
    values = []
    for p in pset.iterfind("ssv:Parameters/ssv:Parameter", NS):
        typed = [c for c in p if isinstance(c.tag, str) and c.tag != q("ssc:Annotations")
                 and c.tag != q("ssv:Annotations")]
        if len(typed) != 1 or typed[0].tag not in (q("ssv:Real"), q("ssv:Integer"), q("ssv:Boolean")):
            kind = _name(typed[0]) if typed else "no value"
            raise reader.fail(p, f"parameter {p.get('name')!r}: {kind} is not supported "
                                 "(Real, Integer, Boolean)")
        v = typed[0]
        if v.tag == q("ssv:Boolean"):
            text = v.get("value", "").strip()
            if text not in ("true", "false", "1", "0"):
                raise reader.fail(v, f"parameter {p.get('name')!r}: Boolean {text!r}")
            values.append((p.get("name"), 1.0 if text in ("true", "1") else 0.0, p.sourceline or 0))
        else:
            values.append((p.get("name"), _number(reader, v, v.get("value"), f"parameter {p.get('name')!r}:"),
                           p.sourceline or 0))
    return values


def _member(reader: _Reader, element, source: str, names: set[str]) -> str:
    """The archive member that ``source`` (relative to the SSD) names."""
    if "://" in source or source.startswith(("/", "file:")) or "\\" in source:
        raise reader.fail(element, f"source {source!r}: only files inside the archive "
                                   "(a relative path) are supported")
    member = posixpath.normpath(posixpath.join(posixpath.dirname(reader.member), source))
    if member.startswith("../") or member == ".." or member not in names:
        raise reader.fail(element, f"source {source!r} is not in the archive")
    return member


def _bindings(reader: _Reader, zf: zipfile.ZipFile, component, names: set[str]) -> list[tuple[str, float, str, int]]:
    """(name, value, file, line) of each value bound (a later binding wins)."""
    values: dict[str, tuple[float, str, int]] = {}
    for b in component.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        if b.get("type", "application/x-ssp-parameter-set") != "application/x-ssp-parameter-set":
            raise reader.fail(b, f"type {b.get('type')!r} is not supported")
        reader.refuse_children(b, {q("ssd:ParameterValues")})
        sets = []
        if b.get("source"):
            member = _member(reader, b, b.get("source"), names)
            ssv = _Reader(reader.path, member)
            try:
                root = etree.fromstring(zf.read(member))
            except etree.XMLSyntaxError as exc:
                raise SspImportError(f"{reader.path}:{member}: not XML: {exc}") from None
            if root.tag != q("ssv:ParameterSet"):
                raise ssv.fail(root, "expected an ssv:ParameterSet")
            sets.append((ssv, root))
        for pv in b.iterfind("ssd:ParameterValues", NS):
            sets += [(reader, s) for s in pv.iterfind("ssv:ParameterSet", NS)]
        prefix = b.get("prefix", "")
        for r, pset in sets:
            for name, value, line in _parameter_values(r, pset):
                if prefix and not name.startswith(prefix):
                    raise r.fail(pset, f"parameter {name!r} lacks the binding's prefix {prefix!r}")
                values.pop(name[len(prefix):], None)
                values[name[len(prefix):]] = (value, f"{r.path}:{r.member}", line)
    return [(n, v, f, line) for n, (v, f, line) in values.items()]


def _experiment(reader: _Reader, root) -> tuple[float, float, float, str]:
    exp = root.find("ssd:DefaultExperiment", NS)
    if exp is None or exp.get("stopTime") is None:
        raise reader.fail(exp if exp is not None else root,
                          "a stopTime in ssd:DefaultExperiment is needed to run the system")
    start = _number(reader, exp, exp.get("startTime", "0"), "startTime")
    stop = _number(reader, exp, exp.get("stopTime"), "stopTime")
    step, algorithm = None, "jacobi"
    for ann in exp.iterfind("ssd:Annotations/ssc:Annotation", NS):
        if ann.get("type") == OSP_ANNOTATION:
            fixed = ann.find("osp:Algorithm/osp:FixedStepAlgorithm", NS)
            if fixed is not None and step is None:
                step = _number(reader, fixed, fixed.get("baseStepSize"), "baseStepSize")
        elif ann.get("type") == COSIM_ANNOTATION:
            ours = ann.find("cosim:Experiment", NS)
            if ours is not None:
                step = _number(reader, ours, ours.get("stepSize"), "stepSize")
                algorithm = ours.get("algorithm", algorithm)
                from cosim.master.schedule import ALGORITHMS

                if algorithm not in ALGORITHMS:  # the loader's choices
                    raise reader.fail(ours, f"algorithm {algorithm!r} is not one of {', '.join(ALGORITHMS)}")
    if step is None:
        raise reader.fail(exp, "no step size: an osp:FixedStepAlgorithm baseStepSize "
                               "annotation (type com.opensimulationplatform) is needed")
    return start, stop, step, algorithm


def _unpack(path: Path, data: bytes, members: list[str]) -> Path:
    """The FMU members of the archive, unpacked once into the cache (by content hash)."""
    folder = ssp_cache_dir() / hashlib.sha256(data).hexdigest()[:20]
    if all((folder / m).is_file() for m in members):
        return folder
    folder.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path) as zf, tempfile.TemporaryDirectory(dir=folder.parent) as tmp:
        for m in members:  # names checked by _member: inside the archive, no '..'
            target = Path(tmp) / m
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(zf.read(m))
        try:
            os.replace(tmp, folder)
        except OSError:  # another process unpacked it meanwhile
            if not all((folder / m).is_file() for m in members):
                raise
        Path(tmp).mkdir(exist_ok=True)  # TemporaryDirectory cleans up what is left
    return folder


def _unchecked_version(path: Path) -> str | None:
    """The fmiVersion an archive that :class:`FmuArchive` refused claims, or None."""
    from xml.etree.ElementTree import iterparse

    try:
        with zipfile.ZipFile(path) as zf, zf.open("modelDescription.xml") as f:
            for _, element in iterparse(f, events=("start",)):
                return element.get("fmiVersion")
    except Exception:  # any failure: nothing more to say than the archive's message
        return None
    return None


def _check_fmu(reader: _Reader, element, path: Path, member: str):
    """The :class:`~cosim.master.units.fmi.archive.FmuArchive` of ``member`` (unpacked at
    ``path``); refuses what is not an FMI 2.0 co-simulation FMU."""
    from cosim.master.units.fmi.archive import FmuArchive

    try:
        archive = FmuArchive.open(path)
    except CosimError as exc:
        version = _unchecked_version(path)  # only to say why (FMI 1.0 fails the archive's schema check)
        if version not in (None, "2.0"):
            raise reader.fail(element, f"{member} is FMI {version}; only FMI 2.0 is supported") from None
        raise reader.fail(element, f"{member} is not an FMU we can read: "
                                   f"{str(exc).replace(str(path), member)}") from None
    if archive.fmi_version != "2.0":
        raise reader.fail(element, f"{member} is FMI {archive.fmi_version}; only FMI 2.0 is supported")
    if not archive.co_simulation:
        raise reader.fail(element, f"{member} has no CoSimulation interface")
    return archive


def load_ssp(path: str | Path):
    """The :class:`~cosim.scenario.schema.Scenario` of the SSP archive at ``path``."""
    from cosim.master.schedule import Endpoint, Link
    from cosim.scenario.located import Where
    from cosim.scenario.schema import LinkSpec, Scenario, UnitSpec
    from cosim.scenario.timeline import timeline

    path = Path(path)
    try:
        data = path.read_bytes()
        zf = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise SspImportError(f"{path}: cannot read the SSP archive: {exc}") from None
    reader = _Reader(path)
    with zf:
        names = set(zf.namelist())
        if SSD_NAME not in names:
            raise SspImportError(f"{path}: no {SSD_NAME} at the root of the archive")
        try:
            root = etree.fromstring(zf.read(SSD_NAME))
        except etree.XMLSyntaxError as exc:
            raise SspImportError(f"{path}:{SSD_NAME}: not XML: {exc}") from None
        if root.tag != q("ssd:SystemStructureDescription"):
            raise reader.fail(root, "expected an SSP 1.0 ssd:SystemStructureDescription")
        system = root.find("ssd:System", NS)
        if system is None:
            raise reader.fail(root, "no ssd:System")
        reader.refuse_children(system, {q("ssd:Elements"), q("ssd:Connections"), q("ssd:Connectors")})
        if system.find("ssd:ParameterBindings", NS) is not None:
            raise reader.fail(system.find("ssd:ParameterBindings", NS), "bindings on the system are not supported")
        where = lambda e, key: Where(f"{path}:{SSD_NAME}", getattr(e, "sourceline", 0) or 0, key)
        units, members = [], []
        elements = system.find("ssd:Elements", NS)
        for e in (elements if elements is not None else []):
            if not isinstance(e.tag, str):
                continue
            if e.tag != q("ssd:Component"):
                raise reader.fail(e, "not supported (nested systems and signal dictionaries "
                                     "are not; cosim runs flat systems of FMUs)")
            if e.get("type", FMU_TYPE) != FMU_TYPE:
                raise reader.fail(e, f"component {e.get('name')!r} of type {e.get('type')!r}: "
                                     f"only {FMU_TYPE} is supported")
            reader.refuse_children(e, {q("ssd:Connectors"), q("ssd:ParameterBindings")})
            member = _member(reader, e, e.get("source", ""), names)
            members.append(member)
            values = _bindings(reader, zf, e, names)
            units.append((e, member, values))
        links = []
        for c in system.iterfind("ssd:Connections/ssd:Connection", NS):
            reader.refuse_children(c, set())  # LinearTransformation and the mappings
            if not c.get("startElement") or not c.get("endElement"):
                raise reader.fail(c, "a connection to the system's own connectors is not supported")
            link = Link(Endpoint(c.get("startElement"), c.get("startConnector")),
                        Endpoint(c.get("endElement"), c.get("endConnector")))
            links.append(LinkSpec(link, where(c, "ssd:Connection")))
        start, stop, step, algorithm = _experiment(reader, root)
    folder = _unpack(path, data, members)
    specs = []
    for e, member, values in units:
        archive = _check_fmu(reader, e, folder / member, member)
        causality = {n: v.causality for n, v in archive.variables.items()}
        # a value of an input is the input's constant value; anything else is a parameter
        # (describing the system names what the FMU does not have)
        inputs = tuple((n, v) for n, v, _, _ in values if causality.get(n) == "input")
        params = tuple((n, v) for n, v, _, _ in values if causality.get(n) != "input")
        wheres = tuple((f"{'inputs' if causality.get(n) == 'input' else 'parameters'}.{n}",
                        Where(f, line, f"ssv:Parameter {n}")) for n, _, f, line in values)
        specs.append(UnitSpec(name=e.get("name"), fmu=folder / member, parameters=params,
                              inputs=inputs, where=where(e, f"ssd:Component {e.get('name')}"),
                              key_where=wheres, ssp=path))
    exp_where = where(root.find("ssd:DefaultExperiment", NS), "ssd:DefaultExperiment")
    timeline(start, stop, step, exp_where)  # the loader's rule and message
    return Scenario(path=path, name=root.get("name") or path.stem,
                    description=system.get("description", ""), start_time=start,
                    stop_time=stop, step_size=step, algorithm=algorithm, backend="auto",
                    units=tuple(specs), connections=tuple(links),
                    where=where(root, "ssd:SystemStructureDescription"),
                    connections_where=where(system, "ssd:Connections"))
