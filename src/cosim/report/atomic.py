"""Replacing a results folder atomically: the old complete folder or the new complete one.

A results folder is written whole into a staging folder beside it
(``.NAME.staging-PID``) and then swapped in: on Linux with ``renameat2(RENAME_EXCHANGE)``,
which exchanges the two directory entries in one step, so a reader or a process killed
at any moment (SIGKILL included) sees either the previous folder or the new one, never a
mix or a half-written file. Elsewhere (no ``renameat2``) the old folder is renamed aside
and the new one renamed in: two steps, with a window in which the folder is missing but
still never half-written; a run killed in that window leaves the old folder aside
(``.NAME.old-PID``), and the next write puts it back before anything else. The old folder
is removed after the swap. Staging folders left by a killed run (their process gone) are
removed by the next write.

Ctrl-C (SIGINT) or SIGTERM while results are written does not lose them: every writer
(``cosim run``, ``sweep``, ``tune``, ``regress --update``) writes inside
:func:`deferred_interrupts`, which remembers the signal, lets the write finish and the
folder be swapped in, then raises :class:`WriteInterrupted` (a ``KeyboardInterrupt``)
for the command to end with its one line and exit status 130 (143 for SIGTERM).
:func:`write_text` replaces one file whole (temporary name, fsync, ``os.replace``).

A folder that holds anything a results folder does not (:data:`RESULT_FILES`) is not
replaced: the caller names another.

Test hook (so tests can stop a writer *inside* the write, deterministically): with
``COSIM_TEST_WRITE_SIGNAL="N SIGNAME PATH"`` in the environment (or :func:`arm_test_signal`),
the process sends itself SIGNAME just before its N-th file-system operation (Python audit
events: open, rename, replace, remove, rmdir, mkdir, rmtree) on PATH, inside it or on its
``.NAME.*`` siblings. ``COSIM_TEST_NO_EXCHANGE=1`` forces the two-rename fallback.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import shutil
import signal
import sys
import threading
from pathlib import Path
from typing import Iterator

from cosim.errors import CosimError

__all__ = ["ResultsFolderError", "WriteInterrupted", "deferred_interrupts", "write_text", "staging_folder",
           "swap_in", "recover", "write_bytes", "RESULT_SUFFIXES", "foreign_entries", "arm_test_signal"]

#: what a results folder holds: CSVs, JSON, the table, the report, figures (a sweep's at the top)
RESULT_SUFFIXES = (".csv", ".json", ".txt", ".md", ".parquet", ".mat", ".html", ".png", ".svg", ".pdf")
_RESULT_DIRS = ("figures",)
_AT_FDCWD = -100
_RENAME_EXCHANGE = 2


class ResultsFolderError(CosimError, OSError):
    """A results folder that cannot be written or replaced safely."""


class WriteInterrupted(KeyboardInterrupt):
    """A signal arrived during a write that :func:`deferred_interrupts` let finish."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum
        self.exit_status = 128 + signum  # 130 for SIGINT, 143 for SIGTERM


_DEFERRING = threading.local()  # the signals caught by the outermost active guard


@contextlib.contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Hold SIGINT and SIGTERM until the block ends, then raise :class:`WriteInterrupted`
    if one came (the block's own exception, if any, wins). Nested guards defer to the
    outermost; outside the main thread (no signal handlers there) it does nothing."""
    if getattr(_DEFERRING, "caught", None) is not None or threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    handlers = (signal.SIGINT, signal.SIGTERM)
    previous = {s: signal.signal(s, lambda signum, frame: caught.append(signum)) for s in handlers}
    _DEFERRING.caught = caught
    try:
        yield
    finally:
        _DEFERRING.caught = None
        for s, h in previous.items():
            signal.signal(s, h)
    if caught:
        raise WriteInterrupted(caught[0])


def write_text(path: Path, text: str) -> None:
    """Replace the file ``path`` with ``text`` whole (UTF-8; see :func:`write_bytes`)."""
    write_bytes(path, text.encode("utf-8"))


def write_bytes(path: Path, data: bytes) -> Path:
    """Replace the file ``path`` with ``data`` whole: a kill at any moment leaves the old
    file or the new one (a temporary name beside it, fsync, ``os.replace``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with deferred_interrupts():
            with open(tmp, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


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
    recover(out)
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


def recover(out: Path) -> bool:
    """Put back the previous folder that a run killed between the two renames of the
    fallback left aside (``out`` missing, ``.NAME.old-PID`` of a dead process); True if so."""
    out = Path(out)
    if out.exists():
        return False
    prefix = f".{out.name}.old-"
    for aside in sorted(out.parent.glob(prefix + "*")):
        pid = aside.name[len(prefix):]
        if pid.isdigit() and not _alive(int(pid)):
            os.rename(aside, out)
            return True
    return False


def _exchange(a: Path, b: Path) -> bool:
    """Exchange two directory entries atomically; False where the system cannot."""
    if os.environ.get("COSIM_TEST_NO_EXCHANGE") == "1":
        return False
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


_AUDITED = {"open", "os.rename", "os.replace", "os.remove", "os.rmdir", "os.mkdir", "shutil.rmtree"}


def arm_test_signal(n: int, signame: str, path: Path) -> None:
    """The test hook (see the module docstring): SIGNAME to this process just before its
    ``n``-th file-system operation on ``path`` or its ``.NAME.*`` siblings."""
    path = Path(path).absolute()
    roots = (str(path) + os.sep, str(path.parent / f".{path.name}."))
    sig, count = signal.Signals[signame], [0]

    def hook(event: str, args: tuple) -> None:
        if event not in _AUDITED or count[0] >= n:
            return
        names = [os.fsdecode(a) for a in args[:2] if isinstance(a, (str, bytes, os.PathLike))]
        if any(a == str(path) or a.startswith(roots) for a in map(os.path.abspath, names)):
            count[0] += 1
            if count[0] == n:
                os.kill(os.getpid(), sig)

    sys.addaudithook(hook)


if os.environ.get("COSIM_TEST_WRITE_SIGNAL"):
    _n, _name, _path = os.environ["COSIM_TEST_WRITE_SIGNAL"].split(" ", 2)
    arm_test_signal(int(_n), _name, Path(_path))
