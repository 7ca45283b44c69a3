"""What ran: the facts a report states about its inputs and the software.

* :func:`file_facts`: a file's path, sha256, and the git commit of the repository it lives
  in with a dirty flag (one cheap ``git`` call each; nothing when git or the repository is
  absent, never a failure);
* :func:`versions`: the versions of cosim, casadi, fmpy, numpy and Python.
"""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path

__all__ = ["file_facts", "git_state", "versions", "PACKAGES"]

PACKAGES = ("cosim", "casadi", "fmpy", "numpy")


def versions() -> dict[str, str]:
    """``{package: version}`` of :data:`PACKAGES` (``"not installed"`` where missing) and Python."""
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    out["python"] = platform.python_version()
    return out


def _git(folder: Path, *args: str) -> str | None:
    try:
        done = subprocess.run(["git", "-C", str(folder), *args], capture_output=True, text=True,
                              timeout=10, stdin=subprocess.DEVNULL)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


def git_state(path: str | os.PathLike) -> dict | None:
    """``{"commit", "dirty"}`` of the git work tree holding ``path`` (dirty: tracked files
    changed), or None (no git, not in a repository)."""
    folder = Path(path).resolve()
    folder = folder if folder.is_dir() else folder.parent
    if not folder.exists():
        return None
    commit = _git(folder, "rev-parse", "HEAD")
    if not commit:
        return None
    status = _git(folder, "status", "--porcelain", "--untracked-files=no")
    return {"commit": commit, "dirty": None if status is None else bool(status)}


def file_facts(path: str | os.PathLike) -> dict:
    """``{"path", "sha256", "git"}`` of one input file (sha256 None where it cannot be read)."""
    p = Path(path)
    try:
        digest = hashlib.sha256(p.read_bytes()).hexdigest()
    except OSError:
        digest = None
    return {"path": str(p), "sha256": digest, "git": git_state(p)}
