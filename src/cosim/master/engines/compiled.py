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

Large systems are composed rather than compiled whole (:func:`composed_functions`): each
part's functions (a component's step, output, ...) are compiled once into an object file
of their own, cached by their content and shared by every system that uses them, and a
system's own C is only the small code that calls them (``casadi.external`` functions,
linked with the parts' objects). Compiling the parts concurrently
(:func:`compile_parts`, one compiler per core) and at :data:`OPTIMISE` keeps a fresh
cache's first run short. Optimisation levels never change a result: no contraction, no
fast-math, so every level rounds alike (the engines' bit-identity tests run on them).
"""

from __future__ import annotations

import hashlib
import os
import re
import subprocess
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

import casadi as ca

from cosim.errors import CosimError

__all__ = ["Compiled", "compiled_functions", "cached_library", "compile_library", "compiled_cache_dir",
           "CompileError", "COMPILE_FLAGS", "OPTIMISE", "COMPOSED_OPTIMISE", "Part", "compile_parts", "composed_functions",
           "compile_workers", "in_parallel",
           "composed_library", "composed_key"]

COMPILE_FLAGS = ("-O2", "-fPIC", "-shared", "-ffp-contract=off", "-std=c99")

#: the level of parts: -O1 compiles about 30 % faster than -O2 and steps as fast here;
#: -O0 steps twice as slowly (bench/bench_first_run.py)
OPTIMISE = "-O1"
#: the level of a composed system's own code (copies and calls, no arithmetic to speak of)
COMPOSED_OPTIMISE = "-O0"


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


def compile_library(name: str, source: str, cc: str, target: Path, optimise: str = "-O2",
                    objects: Sequence[Path] = ()) -> Path:
    """Compile the C text ``source`` into the shared library ``target`` (atomically: a
    concurrent run sees the old file or the new one, never half of it); ``optimise``
    replaces ``-O2``; ``objects`` are linked in. A ``target`` ending in ``.o`` is an
    object file (compiled, not linked)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"cosim-{name}-", dir=target.parent) as tmp:
        src = Path(tmp) / f"{name}.c"
        src.write_text(source)
        out = Path(tmp) / target.name
        flags = _flags(optimise)
        if target.suffix == ".o":
            cmd = [cc, *(f for f in flags if f != "-shared"), "-c", src.name, "-o", out.name]
        else:
            cmd = [cc, *flags, src.name, *map(str, objects), "-o", out.name, "-lm"]
        proc = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True)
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


# -- parts compiled once, composed by many systems ------------------------------------------

@dataclass(frozen=True)
class Part:
    """Functions compiled once into an object file of their own (``object``), to be
    called from composed systems: ``functions`` maps each one's name to the
    ``casadi.external`` of its compiled form, named ``<tag>_<name>`` (``tag`` is the
    content key, so parts of the same names but other content never collide)."""

    tag: str
    functions: Mapping[str, ca.Function]
    object: Path


_PARTS: dict[tuple[int, ...], tuple[tuple[ca.Function, ...], Part]] = {}  # by the functions' ids
_LOCK = threading.Lock()


def compile_workers() -> int:
    """Compilers run at once: one per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def in_parallel(jobs: Sequence[Callable[[], object]]) -> list:
    """Each job's result, the jobs run on :func:`compile_workers` threads (compilers are
    child processes, so threads suffice); the first exception is raised."""
    if len(jobs) <= 1 or compile_workers() == 1:
        return [job() for job in jobs]
    with ThreadPoolExecutor(min(len(jobs), compile_workers())) as pool:
        return [f.result() for f in [pool.submit(job) for job in jobs]]


def _part_source(tag: str, fns: Sequence[ca.Function]) -> str:
    # each function wrapped under its new name: the wrapper only calls it, so the
    # compiled operations are the function's own; the original is a static helper
    wrapped = []
    for f in fns:
        args = f.mx_in()
        wrapped.append(ca.Function(f"{tag}_{f.name()}", args, f.call(args), f.name_in(), f.name_out()))
    return _generate(tag, wrapped)


_BUILDING: dict[str, threading.Lock] = {}  # tag -> held while this process compiles it


def _build_part(tag: str, fns: Sequence[ca.Function], cc: str, optimise: str) -> Part:
    folder = compiled_cache_dir()
    obj, lib = folder / f"{tag}.o", folder / f"{tag}.so"
    with _LOCK:
        building = _BUILDING.setdefault(tag, threading.Lock())
    with building:  # the same content asked for by two threads at once: compiled once
        if not obj.is_file():
            compile_library(tag, _part_source(tag, fns), cc, obj, optimise)
        if not lib.is_file():  # the part alone, loaded to give the composed C its calls
            compile_library(f"{tag}-lib", "", cc, lib, optimise, objects=(obj,))
    return Part(tag, {f.name(): ca.external(f"{tag}_{f.name()}", str(lib)) for f in fns}, obj)


def compile_parts(groups: Iterable[Sequence[ca.Function]], optimise: str = OPTIMISE) -> list[Part] | None:
    """One :class:`Part` per group of functions (compiled concurrently where missing from
    the cache; the same group twice is one part); None without a C compiler."""
    from cosim.toolchain import compiler_identity, find_c_compiler

    cc = find_c_compiler()
    if cc is None:
        return None
    groups = [tuple(g) for g in groups]
    ident = compiler_identity()
    todo: dict[str, tuple] = {}
    tags = []
    for g in groups:
        ids = tuple(map(id, g)) + (hash(optimise),)
        with _LOCK:
            hit = _PARTS.get(ids)
        tag = hit[1].tag if hit else "p" + _key("part", g, ident, optimise)
        tags.append((ids, tag, hit[1] if hit else None))
        if hit is None:
            todo.setdefault(tag, g)
    built = dict(zip(todo, in_parallel([lambda t=t, g=g: _build_part(t, g, cc, optimise)
                                        for t, g in todo.items()])))
    parts = []
    for (ids, tag, hit), g in zip(tags, groups):
        part = hit or built[tag]
        with _LOCK:
            _PARTS[ids] = (g, part)  # the functions kept alive: their ids stay theirs
        parts.append(part)
    return parts


def composed_key(prefix: str, key_fns: Sequence[ca.Function], optimise: str = COMPOSED_OPTIMISE) -> str:
    """The content key of :func:`composed_library` (it serialises every function: worth
    keeping where the same system is asked for again)."""
    from cosim.toolchain import compiler_identity

    return _key(f"{prefix}/composed/{OPTIMISE}", key_fns, compiler_identity(), optimise)


def composed_library(prefix: str, key_fns: Sequence[ca.Function], optimise: str = COMPOSED_OPTIMISE,
                     key: str | None = None) -> Path:
    """Where :func:`composed_functions` keeps the library of ``key_fns`` (it may not
    exist yet); ``key``: their :func:`composed_key`, where the caller has it."""
    return compiled_cache_dir() / f"{prefix}-{key or composed_key(prefix, key_fns, optimise)}.so"


def composed_functions(prefix: str, key_fns: Sequence[ca.Function],
                       build: Callable[[], tuple[Sequence[ca.Function], Sequence[Part]]],
                       optimise: str = COMPOSED_OPTIMISE, target: Path | None = None) -> Compiled | None:
    """A system composed of parts, compiled into one cached library; None without a C
    compiler. ``key_fns`` are the system's functions with the parts' own functions
    inside (they key the cache, so nothing is built on a hit); ``build()`` returns the
    same functions calling the parts' compiled forms, and the parts to link. ``target``:
    :func:`composed_library` of the same arguments, where the caller has it already
    (the key serialises every function: a tenth of a second for the plant's)."""
    from cosim.toolchain import find_c_compiler

    cc = find_c_compiler()
    if cc is None:
        return None
    target = target or composed_library(prefix, key_fns, optimise)
    if not target.is_file():
        fns, parts = build()
        compile_library(prefix, _generate(prefix, fns), cc, target, optimise,
                        objects=list(dict.fromkeys(p.object for p in parts)))  # a component used twice: linked once
    return Compiled({f.name(): ca.external(f.name(), str(target)) for f in key_fns}, True)
