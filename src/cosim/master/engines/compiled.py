"""CasADi functions compiled to a shared library once, cached by content.

:func:`compiled_functions` generates C for a list of CasADi functions (CasADi's
CodeGenerator), compiles it with the C compiler FMUs are built with
(:func:`cosim.toolchain.find_c_compiler`) and the same floating-point flags (no
contraction, so the compiled code rounds like CasADi's virtual machine) and loads each
function back with ``casadi.external``. The library is cached under
:func:`compiled_cache_dir` by a hash of the serialised functions, the CasADi version, the
compiler's identity and the flags: a second run with the same definitions loads it
without generating or compiling anything. Without a C compiler the functions are
returned as they are, to run in CasADi's virtual machine.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import casadi as ca

from cosim.errors import CosimError

__all__ = ["Compiled", "compiled_functions", "cached_library", "compile_library", "compiled_cache_dir",
           "CompileError", "COMPILE_FLAGS"]

COMPILE_FLAGS = ("-O2", "-fPIC", "-shared", "-ffp-contract=off", "-std=c99")


class CompileError(CosimError, RuntimeError):
    """Generated C that did not compile (the compiler's first lines are in the message)."""


@dataclass(frozen=True)
class Compiled:
    """``functions`` by name; ``compiled`` False where they run in CasADi's VM."""

    functions: Mapping[str, ca.Function]
    compiled: bool

    def __getitem__(self, name: str) -> ca.Function:
        return self.functions[name]

    @property
    def mode(self) -> str:
        return "compiled C" if self.compiled else "CasADi VM"


def compiled_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/cosim/compiled`` (absolute XDG_CACHE_HOME only), else
    ``~/.cache/cosim/compiled``."""
    from cosim.cache import cache_dir

    return cache_dir("compiled")


def _flags(optimise: str) -> tuple[str, ...]:
    return (optimise,) + COMPILE_FLAGS[1:]


def _key(prefix: str, fns: Sequence[ca.Function], cc_identity: str, optimise: str = "-O2") -> str:
    digest = hashlib.sha256()
    digest.update(f"cosim-compiled/1\0{prefix}\0{ca.__version__}\0{cc_identity}\0".encode())
    digest.update(" ".join(_flags(optimise)).encode() + b"\0")
    for f in fns:
        digest.update(f.name().encode() + b"\0" + f.serialize().encode() + b"\0")
    return digest.hexdigest()[:24]


_PREAMBLE = """\
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("fp-contract=off")
#endif
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif
"""


def compile_library(name: str, source: str, cc: str, target: Path, optimise: str = "-O2") -> Path:
    """Compile the C text ``source`` into the shared library ``target`` (atomically: a
    concurrent run sees the old file or the new one, never half of it); ``optimise``
    replaces ``-O2``."""
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"cosim-{name}-", dir=target.parent) as tmp:
        src = Path(tmp) / f"{name}.c"
        src.write_text(source)
        out = Path(tmp) / target.name
        proc = subprocess.run([cc, *_flags(optimise), src.name, "-o", out.name, "-lm"], cwd=tmp,
                              capture_output=True, text=True)
        if proc.returncode != 0:
            head = "\n".join(proc.stderr.strip().splitlines()[:5])
            raise CompileError(f"compiling {name}.c failed: {head}")
        os.replace(out, target)
    return target


def cached_library(name: str, source: str) -> Path | None:
    """The shared library of the C text ``source``, compiled once and cached by a hash of
    the text, the compiler and the flags; None without a C compiler."""
    from cosim.toolchain import compiler_identity, find_c_compiler

    cc = find_c_compiler()
    if cc is None:
        return None
    digest = hashlib.sha256(f"cosim-c/1\0{compiler_identity()}\0{' '.join(COMPILE_FLAGS)}\0".encode()
                            + source.encode()).hexdigest()[:24]
    target = compiled_cache_dir() / f"{name}-{digest}.so"
    return target if target.is_file() else compile_library(name, source, cc, target)


def _generate(prefix: str, fns: Sequence[ca.Function]) -> str:
    with tempfile.TemporaryDirectory(prefix=f"cosim-{prefix}-") as tmp:
        gen = ca.CodeGenerator(f"{prefix}.c", {"with_header": False, "casadi_int": "long long int"})
        for f in fns:
            gen.add(f)
        gen.generate(tmp + "/")
        return _PREAMBLE + (Path(tmp) / f"{prefix}.c").read_text()


def compiled_functions(prefix: str, fns: Sequence[ca.Function], *, compile: bool = True,
                       optimise: str = "-O2") -> Compiled:
    """``fns`` compiled into one cached library (see the module docstring); ``prefix``
    names the library. ``compile=False``, or no C compiler, returns them for the VM.
    ``optimise`` replaces ``-O2`` (``-O0`` for very long straight-line functions, whose
    register allocation at ``-O2`` takes minutes); it is part of the cache key."""
    from cosim.toolchain import compiler_identity, find_c_compiler

    cc = find_c_compiler() if compile else None
    if cc is None:
        return Compiled({f.name(): f for f in fns}, False)
    target = compiled_cache_dir() / f"{prefix}-{_key(prefix, fns, compiler_identity(), optimise)}.so"
    if not target.is_file():  # keyed by the functions: no C generated on a cache hit
        compile_library(prefix, _generate(prefix, fns), cc, target, optimise)
    return Compiled({f.name(): ca.external(f.name(), str(target)) for f in fns}, True)
