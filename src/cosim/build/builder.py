"""Build a standalone FMI 2.0 or FMI 3.0 FMU (C only at run time) from a :class:`Component`.

Both versions come from the same variable table (3.0: :func:`fmi3_table`, arrays) and
the same generated CasADi C; the wrapper is the one core (``cosim_core.c``...) with the
version's entry points (``fmi2_functions.c`` or ``fmi3_functions.c``). An FMI 3.0 FMU is
``out_dir/fmi3/NAME.fmu`` (the 2.0 one ``out_dir/NAME.fmu``), with binaries under the
FMI 3.0 platform names and ``sources/buildDescription.xml``.

A component with a data block (the table's samples) gets it as ``resources/NAME``, read
by the wrapper at instantiation (see :mod:`cosim.build.codegen`).

``build_fmu(component, out_dir)`` generates the sources (variable table ->
modelDescription.xml and ``NAME_config.c``; CasADi -> ``NAME_casadi.c``), derives the
instantiation token from a hash of all of them, of the compiler flags and of the
compiler's identity (:func:`compiler_identity`), compiles with the system C compiler and
zips ``out_dir/NAME.fmu``. An existing FMU with the same token and a binary for every
requested platform is left untouched (nothing changed), so rebuilding is cheap and the
same input always gives a byte-identical FMU.

``platforms`` adds binaries for other platforms built here: ``win64`` with MinGW-w64
(:data:`~cosim.build.binaries.CROSS_COMPILERS`), the same C and the same flags, so one FMU
carries both. The token (and so modelDescription.xml) does not depend on which binaries
the FMU carries; after changing the cross compiler, rebuild with ``force``.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

from cosim.component import Component
from cosim.errors import CosimError
from cosim.build.zipped import read_guid, write_fmu
from cosim.build.binaries import CROSS_COMPILERS, HOST_PLATFORM, PLATFORM_SUFFIX, binary_path
from cosim.toolchain import ToolchainError, compiler_identity, require_compiler
from cosim.build.codegen import casadi_source, config_source, data_file
from cosim.build.model_description import GUID_PLACEHOLDER, model_description
from cosim.build.model_description3 import build_description3, model_description3
from cosim.build.variables import VariableTable, fmi3_table, variable_table

__all__ = ["FmuBuildError", "FmuSources", "generate_sources", "build_fmu",
           "compile_binary", "resolve_platforms", "project_root", "default_fmu_dir", "user_cache_fmu_dir",
           "wrapper_dir", "COMMON_FLAGS", "WRAPPER_FILES", "WRAPPER_PACKAGE", "FMI_VERSIONS",
           "fmu_path"]

# -ffp-contract=off: no fused multiply-add, so the C code rounds like CasADi's VM.
COMMON_FLAGS = ("-O2", "-fPIC", "-fvisibility=hidden", "-ffp-contract=off", "-std=c99")
STRICT_FLAGS = ("-Wall", "-Wextra", "-Werror")  # the wrapper and the generated config
# Linker flags by platform: PE files carry a link time stamp unless told not to (a
# byte-identical FMU for the same sources).
LINK_FLAGS = {"win64": ("-Wl,--no-insert-timestamp",)}
FMI_VERSIONS = ("2.0", "3.0")
FMI_HEADERS = {"2.0": ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
               "3.0": ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}
# The generic wrapper, kept in fmus/ of the checkout and shipped as the package data of
# cosim.build.wrapper_sources (setup.py): compiled unchanged into every FMU, the core and
# the entry points of the FMU's FMI version.
WRAPPER_CORE = ("cosim_core.c", "cosim_data.c", "cosim_fmu_state.c", "cosim_model_exchange.c")
WRAPPER_ENTRY_POINTS = {"2.0": "fmi2_functions.c", "3.0": "fmi3_functions.c"}
WRAPPER_SOURCES = WRAPPER_CORE + tuple(WRAPPER_ENTRY_POINTS.values())
WRAPPER_HEADERS = ("cosim_component.h", "cosim_instance.h")
WRAPPER_FILES = WRAPPER_SOURCES + WRAPPER_HEADERS
WRAPPER_PACKAGE = "cosim.build.wrapper_sources"


class FmuBuildError(CosimError, RuntimeError):
    """Generating, compiling or packaging an FMU failed."""


def project_root(start: Path | None = None) -> Path:
    """The cosim checkout: the directory holding cosim's pyproject.toml, searched from
    ``start`` (default: the working directory) upwards, else from this package (an
    editable install)."""
    here = Path(__file__).resolve()
    for origin in (Path(start or os.getcwd()).resolve(), here):
        for d in (origin, *origin.parents):
            toml = d / "pyproject.toml"
            if toml.is_file() and 'name = "cosim"' in toml.read_text(errors="replace"):
                return d
    raise FmuBuildError(f"no cosim pyproject.toml above {Path(start or os.getcwd())} or {here}")


def user_cache_fmu_dir() -> Path:
    """``$XDG_CACHE_HOME/cosim/fmus`` (an absolute XDG_CACHE_HOME only, as the XDG spec
    says), else ``~/.cache/cosim/fmus``."""
    from cosim.cache import cache_dir

    return cache_dir("fmus")


def default_fmu_dir(start: Path | None = None) -> Path:
    """Where ``cosim build`` writes ``NAME.fmu``: ``$COSIM_FMU_DIR`` when set (an absolute
    path; the test suite points it at a temporary folder), else ``fmus/`` of the project
    root (see :func:`project_root`), or, where there is none (a regular install used
    outside a checkout), :func:`user_cache_fmu_dir`."""
    env = os.environ.get("COSIM_FMU_DIR", "")
    if env and Path(env).is_absolute():
        return Path(env)
    try:
        return project_root(start) / "fmus"
    except FmuBuildError:
        return user_cache_fmu_dir()


def wrapper_dir() -> Path:
    """The folder with the generic wrapper (``WRAPPER_FILES``): ``wrapper_sources/`` next
    to this module in a regular install (the package data of cosim.build.wrapper_sources,
    which setup.py maps to ``fmus/``), else ``fmus/`` of the checkout this module lies in
    (an editable install, or a source tree used without installing)."""
    here = Path(__file__).resolve().parent
    candidates = [here / WRAPPER_PACKAGE.rsplit(".", 1)[1]]
    try:
        candidates.append(project_root(here) / "fmus")
    except FmuBuildError:
        pass
    for d in candidates:
        if all((d / f).is_file() for f in WRAPPER_FILES):
            return d
    raise FmuBuildError(f"generic FMI wrapper ({', '.join(WRAPPER_FILES)}) not found in "
                        + " or ".join(str(d) for d in candidates))


@dataclass(frozen=True)
class FmuSources:
    """Everything that goes into ``sources/`` plus the modelDescription.xml text."""

    table: VariableTable
    guid: str
    model_description: str
    files: tuple[tuple[str, str], ...]  # (file name, text) in sources/
    resources: tuple[tuple[str, bytes], ...] = ()  # (file name, content) in resources/

    @property
    def name(self) -> str:
        return self.table.component.name

    @property
    def fmi_version(self) -> str:
        return self.table.fmi_version

    def compiled(self) -> tuple[str, ...]:
        """The C files compiled (and listed in ``<SourceFiles>``)."""
        return tuple(n for n, _ in self.files if n.endswith(".c"))


def _compile_commands(cc: str, name: str, sources: tuple[str, ...],
                      platform: str = HOST_PLATFORM) -> list[list[str]]:
    """The same commands for every platform; only the compiler and the suffix differ."""
    cmds = []
    for src in sources:
        strict = () if src.endswith("_casadi.c") else STRICT_FLAGS
        cmds.append([cc, "-c", *COMMON_FLAGS, *strict, "-I.", src, "-o", src[:-2] + ".o"])
    lib = f"{name}{PLATFORM_SUFFIX[platform]}"
    cmds.append([cc, "-shared", *LINK_FLAGS.get(platform, ()), "-o", lib,
                 *(s[:-2] + ".o" for s in sources), "-lm"])
    return cmds


def _check_version(fmi_version: str) -> str:
    if fmi_version not in FMI_VERSIONS:
        raise FmuBuildError(f"unknown FMI version {fmi_version!r} (cosim builds "
                            f"{', '.join(FMI_VERSIONS)})")
    return fmi_version


def generate_sources(component: Component, fmi_version: str = "2.0") -> FmuSources:
    """Generate every source file and the modelDescription; the guid hashes them all."""
    name = component.name
    fmi3 = _check_version(fmi_version) == "3.0"
    table = variable_table(component)
    if fmi3:
        table = fmi3_table(table)
    import fmpy  # its FMI headers; not imported with the module (0.3 s)

    fmpy_c = Path(fmpy.__file__).parent / "c-code"
    wdir = wrapper_dir()
    wrapper = (*WRAPPER_CORE, WRAPPER_ENTRY_POINTS[fmi_version])
    files: dict[str, str] = {f: (wdir / f).read_text() for f in (*wrapper, *WRAPPER_HEADERS)}
    files.update({h: (fmpy_c / h).read_text() for h in FMI_HEADERS[fmi_version]})
    files[f"{name}_casadi.c"] = casadi_source(table)
    files[f"{name}_config.c"] = config_source(table, GUID_PLACEHOLDER)
    compiled = (*wrapper, f"{name}_config.c", f"{name}_casadi.c")
    if fmi3:
        md = model_description3(table, GUID_PLACEHOLDER)
        files["buildDescription.xml"] = build_description3(name, compiled)
    else:
        md = model_description(table, compiled, GUID_PLACEHOLDER)
    digest = hashlib.sha256()
    digest.update(b"cosim-fmu/1\0")
    digest.update(compiler_identity().encode() + b"\0")  # another CC or version rebuilds
    for cmd in _compile_commands("cc", name, compiled):
        digest.update(" ".join(cmd[1:]).encode() + b"\0")
    digest.update(md.encode() + b"\0")
    for fname in sorted(files):
        digest.update(fname.encode() + b"\0" + files[fname].encode() + b"\0")
    resources = ((component.data.resource, data_file(component)),) if component.data is not None else ()
    for fname, content in resources:  # the config names their checksum too: belt and braces
        digest.update(b"resources/" + fname.encode() + b"\0" + content + b"\0")
    h = digest.hexdigest()
    guid = f"{{{h[:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}}}"
    files[f"{name}_config.c"] = config_source(table, guid)
    md = md.replace(GUID_PLACEHOLDER, guid, 1)
    return FmuSources(table, guid, md, tuple(sorted(files.items())), resources)


def fmu_path(out_dir: Path, name: str, fmi_version: str = "2.0") -> Path:
    """Where the FMU of component ``name`` and ``fmi_version`` goes in ``out_dir``."""
    return (out_dir / "fmi3" if fmi_version == "3.0" else out_dir) / f"{name}.fmu"


def resolve_platforms(platforms) -> tuple[str, ...]:
    """``platforms`` (names, or None for this platform) checked: each buildable here."""
    names = tuple(dict.fromkeys(platforms or (HOST_PLATFORM,)))
    for p in names:
        if p not in PLATFORM_SUFFIX:
            raise FmuBuildError(f"unknown platform {p!r} (FMI 2.0 platforms: "
                                f"{', '.join(PLATFORM_SUFFIX)})")
        if p != HOST_PLATFORM and p not in CROSS_COMPILERS:
            raise FmuBuildError(f"platform {p!r} cannot be built here (this is {HOST_PLATFORM}; "
                                f"cross-compiling supports {', '.join(CROSS_COMPILERS)})")
    if not names:
        raise FmuBuildError("no platform given")
    return names


def _compiler(platform: str = HOST_PLATFORM) -> str:
    try:
        return require_compiler(platform)
    except ToolchainError as exc:
        raise FmuBuildError(str(exc)) from None


def compile_binary(sources: FmuSources, workdir: Path, platform: str = HOST_PLATFORM) -> bytes:
    """Compile the shared library for ``platform`` in ``workdir`` (relative paths:
    reproducible objects)."""
    for fname, text in sources.files:
        (workdir / fname).write_text(text)
    for cmd in _compile_commands(_compiler(platform), sources.name, sources.compiled(), platform):
        proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)
        if proc.returncode != 0:
            raise FmuBuildError(
                f"FMU {sources.name}: `{' '.join(cmd)}` failed:\n{proc.stderr.strip()}")
    return (workdir / f"{sources.name}{PLATFORM_SUFFIX[platform]}").read_bytes()


def _has_binaries(path: Path, name: str, platforms: tuple[str, ...], fmi_version: str) -> bool:
    try:
        with zipfile.ZipFile(path) as zf:
            names = set(zf.namelist())
    except (OSError, zipfile.BadZipFile):
        return False
    return all(binary_path(name, p, fmi_version) in names for p in platforms)


def build_fmu(component: Component, out_dir: Path | str | None = None, *,
              force: bool = False, platforms=None, fmi_version: str = "2.0") -> Path:
    """Build the ``fmi_version`` FMU of ``component`` in ``out_dir`` (default
    :func:`default_fmu_dir`; the file is :func:`fmu_path`) with a binary for each of
    ``platforms`` (default: this one) and return its path.

    Skips compiling when the FMU there already has the guid of the current sources and
    a binary for each requested platform.
    """
    platforms = resolve_platforms(platforms)
    out_dir = Path(out_dir) if out_dir is not None else default_fmu_dir()
    sources = generate_sources(component, fmi_version)
    path = fmu_path(out_dir, sources.name, fmi_version)
    if (not force and read_guid(path) == sources.guid
            and _has_binaries(path, sources.name, platforms, fmi_version)):
        return path
    entries = {"modelDescription.xml": sources.model_description.encode()}
    for platform in platforms:
        with tempfile.TemporaryDirectory(prefix=f"cosim-fmu-{sources.name}-") as tmp:
            entries[binary_path(sources.name, platform, fmi_version)] = compile_binary(
                sources, Path(tmp), platform)
    for fname, text in sources.files:
        entries[f"sources/{fname}"] = text.encode()
    for fname, content in sources.resources:
        entries[f"resources/{fname}"] = content
    return write_fmu(path, entries)
