"""Drawn figures kept by content: a rerun whose plot data did not change copies its files.

A figure's key hashes everything that decides its bytes: the :class:`~cosim.report.plot_data.Plot`
(names, texts, styles and every array's dtype, shape and bytes), the format, the dpi,
matplotlib's version and the renderer's own source (:mod:`cosim.report.figure_render`),
so an edit of the drawing code or an upgrade never serves an old picture. Rendering is
deterministic (no dates in the files), so a copy is byte for byte what drawing again would
write. Entries live in :func:`cosim.cache.cache_dir` ``("figures")``; beyond
:data:`MAX_ENTRIES` the least recently used are deleted.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Sequence

import numpy as np

from cosim.report.plot_data import Plot

__all__ = ["plot_key", "from_cache", "keep", "figure_cache_dir", "MAX_ENTRIES"]

MAX_ENTRIES = 400  # files; a results folder of 11 figures in 3 formats is 33


def figure_cache_dir() -> Path:
    from cosim.cache import cache_dir

    return cache_dir("figures")


def _feed(digest, value) -> None:
    if isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        digest.update(f"a{a.dtype.str}{a.shape}".encode())
        digest.update(a.tobytes())
    elif dataclasses.is_dataclass(value):
        digest.update(type(value).__name__.encode() + b"(")
        for f in dataclasses.fields(value):
            digest.update(f.name.encode() + b"=")
            _feed(digest, getattr(value, f.name))
        digest.update(b")")
    elif isinstance(value, (tuple, list)):
        digest.update(b"[")
        for v in value:
            _feed(digest, v)
        digest.update(b"]")
    elif isinstance(value, np.generic):
        _feed(digest, value.item())
    elif value is None or isinstance(value, (str, int, float, bool)):
        digest.update(f"{type(value).__name__}:{value!r};".encode())
    else:  # anything else would make the key depend on object identity
        raise TypeError(f"figure cache: cannot key a {type(value).__name__}")


@functools.lru_cache(maxsize=1)
def _renderer() -> bytes:
    """matplotlib's version and the renderer's source, hashed once per process."""
    from importlib.metadata import version  # not matplotlib itself: a cache hit never imports it

    from cosim.report import figure_render

    digest = hashlib.sha256(f"{version('matplotlib')}\0".encode())
    digest.update(Path(figure_render.__file__).read_bytes())
    return digest.digest()


def _plot_digest(plot: Plot) -> bytes:
    digest = hashlib.sha256(b"cosim-figure/1\0" + _renderer())
    _feed(digest, plot)
    return digest.digest()


def plot_key(plot: Plot, fmt: str, dpi: float, _digest: bytes | None = None) -> str:
    """The content key of ``plot`` drawn as ``fmt`` at ``dpi``."""
    base = _digest if _digest is not None else _plot_digest(plot)
    return hashlib.sha256(base + f"\0{fmt}\0{float(dpi)!r}".encode()).hexdigest()[:32]


def from_cache(plot: Plot, out_dir: str | Path, formats: Sequence[str], dpi: float) -> list[str]:
    """Copy ``out_dir/NAME.FORMAT`` from the cache for each format drawn before; returns
    the formats still to draw (then :func:`keep` them). A cache that cannot be read only
    costs the drawing."""
    folder, missing, base = figure_cache_dir(), [], _plot_digest(plot)
    for f in formats:
        entry = folder / f"{plot_key(plot, f, dpi, base)}.{f}"
        try:
            shutil.copyfile(entry, Path(out_dir) / f"{plot.name}.{f}")
            os.utime(entry)  # recently used: kept longest
        except OSError:
            missing.append(f)
    return missing


def keep(plot: Plot, out_dir: str | Path, formats: Sequence[str], dpi: float) -> None:
    """Keep the drawn ``out_dir/NAME.FORMAT`` of each format for the next run; a cache
    that cannot be written is skipped."""
    folder, base = figure_cache_dir(), _plot_digest(plot)
    for f in formats:
        try:
            _keep(Path(out_dir) / f"{plot.name}.{f}", folder / f"{plot_key(plot, f, dpi, base)}.{f}")
        except OSError:
            return


def _keep(path: Path, entry: Path) -> None:
    entry.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=entry.parent, suffix=".part")
    os.close(fd)
    try:
        shutil.copyfile(path, tmp)
        os.replace(tmp, entry)  # atomic: a concurrent run sees the whole file or none
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    _prune(entry.parent)


def _prune(folder: Path) -> None:
    entries = [e for e in os.scandir(folder) if e.is_file() and not e.name.endswith(".part")]
    if len(entries) <= MAX_ENTRIES:
        return
    entries.sort(key=lambda e: e.stat().st_mtime)
    for e in entries[: len(entries) - MAX_ENTRIES]:
        try:
            os.unlink(e.path)
        except OSError:
            pass
