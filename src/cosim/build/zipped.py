"""The .fmu (and .ssp) zip: fixed order, timestamps and permissions, so equal content gives
equal bytes; and the cheap look at an FMU's modelDescription.xml root element
(:func:`description_root`), the one implementation of it (the master's
:class:`~cosim.master.units.fmi.archive.FmuArchive` checks the FMI version with it before
the full parse; :func:`read_guid` lets the builder skip rebuilds)."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path
from typing import IO
from xml.etree.ElementTree import ParseError, XMLPullParser

__all__ = ["write_archive", "write_fmu", "read_guid", "description_root"]

_EPOCH = (1980, 1, 1, 0, 0, 0)  # the earliest date a zip entry can carry


def write_fmu(path: Path, entries: dict[str, bytes]) -> Path:
    """Write the FMU ``entries`` (archive name -> content) to ``path`` atomically:
    modelDescription.xml first, then the other names sorted."""
    return write_archive(path, entries, first="modelDescription.xml")


def write_archive(path: Path, entries: dict[str, bytes], first: str = "") -> Path:
    """Write ``entries`` to the zip ``path`` atomically: ``first`` (if present), then
    the other names sorted (an FMU, an SSP)."""
    names = sorted(entries, key=lambda n: (n != first, n))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with zipfile.ZipFile(tmp, "w") as zf:
            for name in names:
                info = zipfile.ZipInfo(name, date_time=_EPOCH)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.create_system = 3  # unix, so that external_attr means mode bits
                mode = 0o755 if name.endswith((".so", ".dylib", ".dll")) else 0o644
                info.external_attr = (0o100000 | mode) << 16
                zf.writestr(info, entries[name], compresslevel=9)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def description_root(archive: zipfile.ZipFile) -> dict[str, str]:
    """The attributes of the root element of ``archive``'s modelDescription.xml
    (``fmiVersion``, ``guid`` or ``instantiationToken``, ``modelName``...), read up to the
    end of that start tag only. Raises KeyError (no modelDescription.xml) or ValueError
    (no XML element at its start)."""
    with archive.open("modelDescription.xml") as f:
        return _root_attributes(f)


def _root_attributes(f: IO[bytes]) -> dict[str, str]:
    parser = XMLPullParser(events=("start",))
    try:
        while chunk := f.read(4096):
            parser.feed(chunk)
            for _, element in parser.read_events():
                return dict(element.attrib)
    except ParseError as exc:
        raise ValueError(f"not XML: {exc}") from None
    raise ValueError("no root element")


def read_guid(path: Path) -> str | None:
    """The guid (FMI 3.0: instantiationToken) of the FMU at ``path``, or None if it is
    missing or unreadable (:func:`description_root`)."""
    try:
        with zipfile.ZipFile(path) as zf:
            root = description_root(zf)
    except (OSError, KeyError, ValueError, zipfile.BadZipFile):
        return None
    return root.get("guid", root.get("instantiationToken"))
