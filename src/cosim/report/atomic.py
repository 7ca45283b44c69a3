"""Replacing a results folder atomically: the old complete folder or the new complete one.

A results folder is written whole into a staging folder beside it
(``.NAME.staging-PID``) and then swapped in: on Linux with ``renameat2(RENAME_EXCHANGE)``,
which exchanges the two directory entries in one step, so a reader or a process killed
at any moment (SIGKILL included) sees either the previous folder or the new one, never a
mix or a half-written file. Elsewhere (no ``renameat2``) the old folder is renamed aside
and the new one renamed in: two steps, with a window in which the folder is missing but
still never half-written. The old folder is removed after the swap. Staging folders left
by a killed run (their process gone) are removed by the next write.

A folder that holds anything a results folder does not (:data:`RESULT_FILES`) is not
replaced: the caller names another.
"""

from __future__ import annotations

import ctypes
import os
import shutil
from pathlib import Path

from cosim.errors import CosimError

__all__ = ["ResultsFolderError", "staging_folder", "swap_in", "RESULT_SUFFIXES", "foreign_entries"]

#: what a results folder holds: CSVs, JSON, the table, the report, figures (a sweep's at the top)
RESULT_SUFFIXES = (".csv", ".json", ".txt", ".md", ".parquet", ".html", ".png", ".svg", ".pdf")
_RESULT_DIRS = ("figures",)
_AT_FDCWD = -100
_RENAME_EXCHANGE = 2


class ResultsFolderError(CosimError, OSError):
    """A results folder that cannot be written or replaced safely."""


def foreign_entries(out: Path) -> list[str]:
    """Entries of ``out`` that a results folder does not hold (sorted names)."""
    if not out.is_dir():
        return []
    bad = []
    for p in out.iterdir():
        if p.is_dir() and not p.is_symlink():
            if p.name not in _RESULT_DIRS:
                bad.append(p.name + "/")
        elif p.suffix not in RESULT_SUFFIXES or p.is_symlink():
            bad.append(p.name)
    return sorted(bad)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def staging_folder(out: Path) -> Path:
    """A fresh, empty staging folder beside ``out`` (stale ones of dead runs removed).
    Raises :class:`ResultsFolderError` when ``out`` exists and is not a results folder."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ResultsFolderError(f"{out}: exists and is not a folder; choose another --out")
    bad = foreign_entries(out)
    if bad:
        shown = ", ".join(bad[:5]) + (f" and {len(bad) - 5} more" if len(bad) > 5 else "")
        raise ResultsFolderError(f"{out}: holds what a results folder does not ({shown}); "
                                 f"it is replaced whole, so choose another --out")
    parent = out.parent
    parent.mkdir(parents=True, exist_ok=True)
    for kind in ("staging", "old"):
        prefix = f".{out.name}.{kind}-"
        for old in parent.glob(prefix + "*"):
            pid = old.name[len(prefix):].split("-")[0]
            if pid.isdigit() and not _alive(int(pid)):
                shutil.rmtree(old, ignore_errors=True)
    prefix = f".{out.name}.staging-"
    stage = parent / f"{prefix}{os.getpid()}"
    if stage.exists():
        shutil.rmtree(stage)
    stage.mkdir()
    return stage


def _exchange(a: Path, b: Path) -> bool:
    """Exchange two directory entries atomically; False where the system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    errno = ctypes.get_errno()
    if errno in (38, 22, 95):  # ENOSYS, EINVAL (file system without exchange), EOPNOTSUPP
        return False
    raise ResultsFolderError(f"{b}: cannot swap in the new results: {os.strerror(errno)}")


def swap_in(stage: Path, out: Path) -> None:
    """Make ``stage`` the folder ``out`` (see the module docstring)."""
    out = Path(out)
    if not out.exists():
        os.rename(stage, out)
        return
    if _exchange(stage, out):
        shutil.rmtree(stage, ignore_errors=True)  # stage now holds the old folder
        return
    aside = out.parent / f".{out.name}.old-{os.getpid()}"
    os.rename(out, aside)
    os.rename(stage, out)
    shutil.rmtree(aside, ignore_errors=True)
