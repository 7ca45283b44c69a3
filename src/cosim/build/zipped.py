"""The .fmu (and .ssp) zip: fixed order, timestamps and permissions, so equal content gives equal bytes."""

from __future__ import annotations

import os
import re
import zipfile
from pathlib import Path

__all__ = ["write_archive", "write_fmu", "read_guid"]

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


def read_guid(path: Path) -> str | None:
    """The guid (FMI 3.0: instantiationToken) of the FMU at ``path``, or None if it is
    missing or unreadable."""
    try:
        with zipfile.ZipFile(path) as zf:
            head = zf.read("modelDescription.xml")[:4096].decode("utf-8", "replace")
    except (OSError, KeyError, zipfile.BadZipFile):
        return None
    match = re.search(r'\b(?:guid|instantiationToken)="([^"]*)"', head)
    return match.group(1) if match else None
