"""The C toolchain of this machine: which compiler builds FMUs, the c engine's loop and
the fused engine's rollouts, and what identifies it in content-addressed caches.

One rule for every caller (building FMUs, the ``auto`` backend of scenarios, the
engines' compile caches, the ``needs_cc`` marker of the tests): ``$CC`` when set (a
program name or path; none when it does not exist), else the first of
:data:`C_COMPILERS` on PATH. Cross compilers for other platforms are named by
:data:`CROSS_COMPILERS` (win64: MinGW-w64, Debian package ``gcc-mingw-w64-x86-64``).
"""

from __future__ import annotations

import functools
import os
import shutil
import subprocess
import sys

from cosim.errors import CosimError

__all__ = ["C_COMPILERS", "CROSS_COMPILERS", "HOST_PLATFORM", "ToolchainError", "find_c_compiler",
           "find_compiler", "have_c_compiler", "compiler_identity", "require_compiler"]

C_COMPILERS = ("cc", "gcc", "clang")



def _host_platform() -> str:
    # fmpy's rule (tests/test_toolchain.py compares): importing fmpy for it costs 0.3 s
    for prefix, name in (("win", "win"), ("linux", "linux"), ("darwin", "darwin")):
        if sys.platform.startswith(prefix):
            return name + ("64" if sys.maxsize > 2 ** 32 else "32")
    return sys.platform


#: the FMI 2.0 platform name of this process (``linux64``, ``win64``...)
HOST_PLATFORM: str = _host_platform()

# platform -> (environment variable naming the compiler, default program on PATH)
CROSS_COMPILERS: dict[str, tuple[str, str]] = {
    "win64": ("CC_WIN64", "x86_64-w64-mingw32-gcc"),
}


class ToolchainError(CosimError, RuntimeError):
    """No C compiler for what was asked (names the variable to set or the program to install)."""


def find_c_compiler() -> str | None:
    """The C compiler of this platform: ``$CC`` when set (None when it does not exist),
    else the first of :data:`C_COMPILERS` on PATH, else None."""
    cc = os.environ.get("CC", "").strip()
    if cc:
        return shutil.which(cc)
    for name in C_COMPILERS:
        found = shutil.which(name)
        if found:
            return found
    return None


def have_c_compiler() -> bool:
    """Whether :func:`find_c_compiler` finds one."""
    return find_c_compiler() is not None


@functools.lru_cache(maxsize=None)
def _version_line(path: str) -> str:
    """The first line ``path --version`` prints ("" when it prints nothing or does not
    run); asked once per compiler and process."""
    try:
        proc = subprocess.run([path, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return ""
    lines = (proc.stdout.strip() or proc.stderr.strip()).splitlines()
    return lines[0].strip() if lines else ""


def compiler_identity() -> str:
    """What identifies the compiler :func:`find_c_compiler` finds, for cache keys: its
    path and the first line of its ``--version`` ("" when there is none)."""
    cc = find_c_compiler()
    return "" if cc is None else f"{cc}\0{_version_line(cc)}"


def find_compiler(platform: str) -> str | None:
    """The C compiler that builds ``platform`` binaries here: :func:`find_c_compiler` for
    this platform; for a cross target of :data:`CROSS_COMPILERS` its environment
    variable (e.g. ``CC_WIN64``) when set, else its default program on PATH."""
    if platform == HOST_PLATFORM:
        return find_c_compiler()
    env, default = CROSS_COMPILERS[platform]
    return shutil.which(os.environ.get(env, "").strip() or default)


def require_compiler(platform: str = HOST_PLATFORM) -> str:
    """:func:`find_compiler` of ``platform``, or :class:`ToolchainError` saying what to
    set or install."""
    if platform != HOST_PLATFORM:
        cc = find_compiler(platform)
        if cc is None:
            env, default = CROSS_COMPILERS[platform]
            raise ToolchainError(f"no {platform} C compiler found (set {env} or install "
                                 f"{default}; Debian: gcc-mingw-w64-x86-64)")
        return cc
    cc = find_c_compiler()
    if cc is None:
        cc_env = os.environ.get("CC", "").strip()
        if cc_env:
            raise ToolchainError(f"C compiler CC={cc_env!r} not found")
        raise ToolchainError(f"no C compiler found (set CC or install one of {', '.join(C_COMPILERS)})")
    return cc
