"""An FMU archive apart from its running instances: checked, parsed, extracted once per content.

:meth:`FmuArchive.open` is the one door to an FMU file for every static question (FMI
version, DefaultExperiment, variables with their metadata, output dependencies, model
identifier, token, whether it has a binary for this platform), for FMI 2.0 and 3.0
alike; nothing is loaded or executed. The file is read once per open; the checks
(:func:`archive_problem`: not a zip, an entry escaping the extraction folder by ``..``,
an absolute path or a symbolic link, more than :data:`MAX_EXTRACTED_BYTES` unpacked, no
modelDescription.xml) and the parse (fmpy's ``read_model_description``, after the root
element's fmiVersion is checked by :func:`cosim.build.zipped.description_root`) run once
per content: archives are cached by the sha256 of their bytes, so the same FMU asked for
by the loader, the assembly and every unit of every variant is parsed once per process.
What is wrong is one :class:`FmuLoadError` line, ``PATH: what is wrong``.

Extraction (:meth:`FmuArchive.extracted`) also happens once per content per process, into
a cache folder removed at exit (:func:`clear_extractions`), with the checks of
:func:`extract_fmu`. Each instance gets a folder of its own
(:meth:`FmuArchive.instance_folder`) with its own copy of the platform's binaries: the
dynamic loader hands out the library already loaded from the same file, so two instances
of one FMU loading one file would share the library's global variables.

Variables (:class:`~cosim.master.unit.UnitVariable`) carry the model description's
metadata in both versions: causality, variability, initial (fmpy fills in the default
of the standard), start, unit, min, max, the declared type and an Enumeration's items.
FMI 3.0 arrays are flattened into one variable per element, ``NAME[i,j]`` (1-based,
row-major), all with the array's value reference; :attr:`FmuArchive.elements` says
where each lives (:class:`~cosim.master.unit.FmiElement`). Output dependencies come
from ``<ModelStructure>``; an output without a ``dependencies`` attribute depends on
every input (FMI 2.0, section 2.2.8; FMI 3.0, section 2.4.8).
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import math
import multiprocessing.util
import os
import re
import shutil
import stat
import tempfile
import threading
import zipfile
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any, Mapping

from cosim.build.zipped import description_root
from cosim.errors import CosimError
from cosim.master.unit import FmiElement, UnitVariable
from cosim.master.units.fmi.versions import VERSIONS, FmiVersion

__all__ = ["FmuArchive", "FmuLoadError", "MAX_EXTRACTED_BYTES", "archive_problem", "extract_fmu",
           "parse_start", "open_count", "clear_extractions", "element_names"]

#: the most an FMU archive may unpack to (bytes); a larger one is refused unextracted
MAX_EXTRACTED_BYTES = 1 << 30


class FmuLoadError(CosimError, FileNotFoundError):
    """An FMU that does not exist or cannot be run here; names the file and the reason."""


_LOCK = threading.RLock()
_CACHE: dict[str, "FmuArchive"] = {}  # content digest -> parsed archive
_DIGESTS: dict[tuple, str] = {}  # (path, device, inode, size, mtime) -> content digest
_EXTRACTED: dict[str, Path] = {}  # content digest -> extracted folder
_ROOTS: dict[str, tuple[Path, int]] = {}  # temporary folder -> (extraction cache in it, its process)
_OPENED = [0]  # archives checked and parsed in this process


def open_count() -> int:
    """How many archives were checked and parsed in this process (each content once)."""
    return _OPENED[0]


def parse_start(type_: str, text) -> float | str | None:
    """The start value of a ``type_`` variable (a :class:`UnitVariable` type) as a number
    (Boolean: 0.0/1.0), the text for String, None for no start. Raises ValueError for
    text that is not a value of that type."""
    if text is None:
        return None
    if type_ == "String":
        return str(text)
    s = str(text).strip()
    if type_ == "Boolean":
        if s in ("true", "1"):
            return 1.0
        if s in ("false", "0"):
            return 0.0
        raise ValueError(f"not an FMI Boolean: {s!r}")
    if type_ in ("Integer", "Enumeration"):
        return float(int(s))
    return float(s)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text or type(exc).__name__


def _entry_problem(info: zipfile.ZipInfo) -> str | None:
    """Why one archive entry may not be extracted, or None."""
    name = info.filename
    if name.startswith(("/", "\\")) or re.match(r"^[A-Za-z]:", name):
        return "has an absolute path"
    if ".." in re.split(r"[/\\]", name):
        return "escapes the extraction folder (..)"
    if stat.S_ISLNK(info.external_attr >> 16):
        return "is a symbolic link"
    return None


def _entries_problem(infos: list[zipfile.ZipInfo], limit: int | None) -> str | None:
    limit = MAX_EXTRACTED_BYTES if limit is None else limit
    for info in infos:
        why = _entry_problem(info)
        if why:
            return f"archive entry {info.filename!r} {why}; refused"
    total = sum(i.file_size for i in infos)
    if total > limit:
        return f"the archive unpacks to {total} bytes, more than the limit of {limit} bytes; refused"
    if "modelDescription.xml" not in {i.filename for i in infos}:
        return "no modelDescription.xml in the archive"
    return None


def archive_problem(path: Path, limit: int | None = None) -> str | None:
    """What makes ``path`` unusable as an FMU archive before anything is extracted, or
    None: not a zip, an entry that would land outside the extraction folder, more than
    ``limit`` bytes (default :data:`MAX_EXTRACTED_BYTES`) unpacked, no modelDescription.xml."""
    if not zipfile.is_zipfile(path):
        return "not an FMU (not a zip archive)"
    try:
        with zipfile.ZipFile(path) as z:
            infos = z.infolist()
    except (zipfile.BadZipFile, OSError) as exc:
        return f"not a readable zip archive: {_one_line(exc)}"
    return _entries_problem(infos, limit)


def extract_fmu(path: Path, limit: int | None = None, into: Path | None = None) -> str:
    """Extract the archive ``path`` (checked by :func:`archive_problem`) into a new
    temporary folder (inside ``into`` if given) and return it. Each entry is written
    inside that folder only and counted as it is unpacked (an entry declaring fewer bytes
    than it holds is refused); on any problem the folder is removed and
    :class:`FmuLoadError` raised (the message without the file, which the caller adds)."""
    limit = MAX_EXTRACTED_BYTES if limit is None else limit
    root = Path(tempfile.mkdtemp(prefix="cosim-fmu-", dir=into)).resolve()
    written = 0
    try:
        with zipfile.ZipFile(path) as z:
            for info in z.infolist():
                target = (root / info.filename).resolve()
                if root not in target.parents and target != root:
                    raise FmuLoadError(f"archive entry {info.filename!r} escapes the extraction folder; refused")
                if info.is_dir():
                    target.mkdir(parents=True, exist_ok=True)
                    continue
                target.parent.mkdir(parents=True, exist_ok=True)
                with z.open(info) as src, open(target, "wb") as dst:
                    while chunk := src.read(1 << 20):
                        written += len(chunk)
                        if written > limit:
                            raise FmuLoadError(f"the archive unpacks to more than the limit of {limit} bytes; refused")
                        dst.write(chunk)
    except FmuLoadError:
        shutil.rmtree(root, ignore_errors=True)
        raise
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        shutil.rmtree(root, ignore_errors=True)
        raise FmuLoadError(f"cannot extract the archive: {_one_line(exc)}") from None
    return str(root)


def clear_extractions() -> None:
    """Remove the extraction caches this process made (done at exit; instances still
    running keep their own folders)."""
    with _LOCK:
        for tmp, (root, pid) in list(_ROOTS.items()):
            if pid == os.getpid():  # a forked child leaves its parent's cache alone
                shutil.rmtree(root, ignore_errors=True)
            del _ROOTS[tmp]
        _EXTRACTED.clear()


# At exit, also in multiprocessing children: they end with os._exit, which skips atexit
# but runs multiprocessing's finalizers.
multiprocessing.util.Finalize(None, clear_extractions, exitpriority=0)


def _extraction_root() -> Path:
    """This process's extraction cache inside the current temporary folder."""
    tmp = tempfile.gettempdir()
    root, pid = _ROOTS.get(tmp, (None, None))
    if root is None or pid != os.getpid() or not root.is_dir():
        if pid is not None and pid != os.getpid():
            _EXTRACTED.clear()  # inherited from the parent through fork: not ours
        root = Path(tempfile.mkdtemp(prefix="cosim-fmu-cache-"))
        _ROOTS[tmp] = (root, os.getpid())
    return root


def _file_key(path: Path) -> tuple:
    """The file's identity and time: the same key, the same content (the builder and
    most tools replace a file rather than rewrite it in place)."""
    st = path.stat()
    return (str(path.resolve()), st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)


def _digest_of(path: Path) -> str:
    """The sha256 of ``path``'s content, remembered by :func:`_file_key`."""
    key = _file_key(path)
    with _LOCK:
        known = _DIGESTS.get(key)
    if known is None:
        h = hashlib.sha256()
        with open(path, "rb") as f:
            while chunk := f.read(1 << 20):
                h.update(chunk)
        known = h.hexdigest()
        with _LOCK:
            _DIGESTS[key] = known
    return known


def element_names(name: str, shape: tuple[int, ...]) -> list[str]:
    """The element names of an array ``name`` of ``shape``: ``name[i,j]``, 1-based,
    row-major (a scalar, shape ``()``: just ``name``)."""
    grid: list[tuple[int, ...]] = [()]
    for n in shape:
        grid = [g + (i,) for g in grid for i in range(1, n + 1)]
    return [f"{name}[{','.join(map(str, g))}]" if g else name for g in grid]


@dataclass(frozen=True, eq=False)
class FmuArchive:
    """One FMU file's static facts. ``variables`` are flat scalars (FMI 3.0 arrays as
    elements ``NAME[i,j]``), ``elements`` where each lives in the FMU;
    ``output_dependencies`` maps each output to the inputs it depends on directly;
    ``default_experiment`` has the keys it gives of ``start_time``, ``stop_time``,
    ``step_size`` (s); ``entries`` are the archive's file names."""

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
    elements: Mapping[str, FmiElement] = field(default_factory=dict, repr=False)
    entries: tuple[str, ...] = field(default=(), repr=False)

    @classmethod
    def open(cls, path: str | Path) -> "FmuArchive":
        """The archive at ``path``, checked and parsed once per content. Raises
        :class:`FmuLoadError` (``FMU not found: PATH``, ``PATH: what is wrong``)."""
        path = Path(path)
        if not path.is_file():
            raise FmuLoadError(f"FMU not found: {path}")
        key = _file_key(path)
        with _LOCK:
            digest = _DIGESTS.get(key)
            hit = _CACHE.get(digest) if digest else None
        if hit is None:  # read the file once: the digest, the checks and the parse
            try:
                data = path.read_bytes()
            except OSError as exc:
                raise FmuLoadError(f"{path}: cannot read the file: {_one_line(exc)}") from None
            digest = hashlib.sha256(data).hexdigest()
            with _LOCK:
                _DIGESTS[key] = digest
                hit = _CACHE.get(digest)
            if hit is None:
                parsed = _parse(path, digest, data)
                with _LOCK:
                    hit = _CACHE.setdefault(digest, parsed)
        return hit if hit.path == path else dataclasses.replace(hit, path=path)

    @property
    def version(self) -> FmiVersion:
        """The data of this archive's FMI version (:mod:`.versions`)."""
        return VERSIONS[self.fmi_version]

    @property
    def library(self) -> str:
        """The archive path of this platform's library of the model identifier."""
        return self.version.library(self.model_identifier)

    def binary_problem(self) -> str | None:
        """What is missing for this platform's binary, or None; nothing is loaded."""
        lib = self.library
        if lib in self.entries:
            return None
        folder = lib.split("/")[1]
        folders = sorted({n.split("/")[1] for n in self.entries if n.startswith("binaries/") and n.count("/") >= 2})
        hint = ("; it ships sources/ (compile them for this platform first)"
                if any(n.startswith("sources/") for n in self.entries) else "")
        if folder not in folders:
            has = f"it has: {', '.join(folders)}" if folders else "it has no binaries"
            return f"no binary for {folder}; {has}{hint}"
        here = sorted(n.rsplit("/", 1)[1] for n in self.entries if n.startswith(f"binaries/{folder}/"))
        return f"no {lib} (the modelIdentifier's library); binaries/{folder} has: {', '.join(here)}"

    def run_problem(self) -> str | None:
        """Why this archive cannot run here as a co-simulation unit (no Co-Simulation
        interface, no binary for this platform), or None."""
        if not self.co_simulation:
            kind = "a Model Exchange FMU without Co-Simulation" if self.model_exchange else "not a Co-Simulation FMU"
            return f"{kind}; the master runs Co-Simulation FMUs"
        return self.binary_problem()

    def extracted(self) -> Path:
        """The archive extracted (once per content per process, :func:`extract_fmu`) into
        this process's cache; to be read, not written (see :meth:`instance_folder`).
        Raises :class:`FmuLoadError` if the file changed since it was opened."""
        with _LOCK:
            folder = _EXTRACTED.get(self.digest)
            if folder is not None and folder.is_dir():
                return folder
            if _digest_of(self.path) != self.digest:
                raise FmuLoadError(f"{self.path}: the file changed since it was read; open it again")
            try:
                folder = Path(extract_fmu(self.path, into=_extraction_root()))
            except FmuLoadError as exc:
                raise FmuLoadError(f"{self.path}: {exc}") from None
            _EXTRACTED[self.digest] = folder
            return folder

    def instance_folder(self) -> Path:
        """A new temporary folder laid out as the extracted FMU for one instance: its own
        copy of this platform's binaries folder, the other entries (resources/...) linked
        to :meth:`extracted`. The caller removes it after freeing the instance."""
        source = self.extracted()
        folder = Path(tempfile.mkdtemp(prefix="cosim-fmu-"))
        binaries = PurePosixPath(self.library).parent
        try:
            shutil.copytree(source / binaries, folder / binaries)
            for entry in source.iterdir():
                if entry.name != "binaries":
                    (folder / entry.name).symlink_to(entry, target_is_directory=entry.is_dir())
        except OSError as exc:
            shutil.rmtree(folder, ignore_errors=True)
            raise FmuLoadError(f"{self.path}: cannot prepare a folder for an instance: {_one_line(exc)}") from None
        return folder


def _parse(path: Path, digest: str, data: bytes) -> FmuArchive:
    """Check and parse the archive whose bytes are ``data``."""
    from fmpy import read_model_description

    if not zipfile.is_zipfile(io.BytesIO(data)):
        raise FmuLoadError(f"{path}: not an FMU (not a zip archive)")
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            infos = z.infolist()
            problem = _entries_problem(infos, None)
            root = description_root(z) if problem is None else {}
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        raise FmuLoadError(f"{path}: not a readable zip archive: {_one_line(exc)}") from None
    except ValueError as exc:
        raise FmuLoadError(f"{path}: cannot read modelDescription.xml: {_one_line(exc)}") from None
    if problem:
        raise FmuLoadError(f"{path}: {problem}")
    fmi_version = root.get("fmiVersion", "")
    if fmi_version not in VERSIONS:
        raise FmuLoadError(f"{path} is an FMI {fmi_version or '(no fmiVersion)'} FMU; the master runs "
                           "FMI 2.0 and 3.0")
    try:
        md = read_model_description(io.BytesIO(data))
    except Exception as exc:  # fmpy raises plain exceptions for broken descriptions
        raise FmuLoadError(f"{path}: cannot read modelDescription.xml: {_one_line(exc)}") from None
    _OPENED[0] += 1
    version = VERSIONS[fmi_version]
    variables, elements, deps = _variables(path, md, version)
    cs, me = md.coSimulation, md.modelExchange
    ident = (cs or me).modelIdentifier if (cs or me) is not None else ""
    token = (md.instantiationToken if fmi_version == "3.0" else md.guid) or ""
    return FmuArchive(path, digest, fmi_version, ident, token, variables, deps,
                      _default_experiment(path, md), md, cs is not None, me is not None,
                      elements, tuple(i.filename for i in infos if not i.is_dir()))


def _default_experiment(path: Path, md) -> dict[str, float]:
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


def _number(text) -> float | None:
    return None if text is None else float(text)


#: the UnitVariable types whose start values are read (the others keep None)
_READ_STARTS = ("Real", "Integer", "Enumeration", "Boolean", "String")


def _variables(path: Path, md, version: FmiVersion):
    """The flat variables, their elements and the output dependencies of ``md``."""
    variables: dict[str, UnitVariable] = {}
    elements: dict[str, FmiElement] = {}
    names_of: dict[str, list[str]] = {}  # FMI variable name -> its element names
    for sv in md.modelVariables:
        shape = tuple(int(n) for n in (getattr(sv, "shape", None) or ()))
        size = math.prod(shape)
        names = element_names(sv.name, shape)
        kind = version.unit_type(sv.type)
        declared = sv.declaredType
        texts = str(sv.start).split() if (sv.start is not None and shape) else [sv.start]
        items = ()
        if sv.type == "Enumeration" and declared is not None:
            items = tuple((i.name, int(i.value)) for i in declared.items)
        try:
            starts = [parse_start(kind, t) if kind in _READ_STARTS else None for t in texts]
            low = _number(sv.min if sv.min is not None else getattr(declared, "min", None))
            high = _number(sv.max if sv.max is not None else getattr(declared, "max", None))
        except ValueError as exc:
            raise FmuLoadError(f"{path}: variable {sv.name!r}: start {exc}") from None
        if len(starts) not in (1, size):
            raise FmuLoadError(f"{path}: variable {sv.name!r}: {len(starts)} start values for {size} elements")
        for k, element in enumerate(names):
            variables[element] = UnitVariable(
                element, int(sv.valueReference), sv.causality, kind, starts[k if len(starts) == size else 0],
                getattr(sv, "unit", None) or getattr(declared, "unit", None) or "", sv.description or "",
                sv.variability or "", sv.initial or "", low, high,
                declared.name if declared is not None else "", items)
            elements[element] = FmiElement(sv.type, int(sv.valueReference), k if shape else 0, size)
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
    return variables, elements, deps
