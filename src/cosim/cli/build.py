"""`cosim build [NAME...] [--out DIR] [--force] [--platform P,...] [--fmi 2|3|2,3]`: write
``fmus/NAME.fmu`` (FMI 2.0) and/or ``fmus/fmi3/NAME.fmu`` (FMI 3.0).

``--platform linux64,win64`` puts a binary for each platform in every FMU (win64
cross-compiled with MinGW-w64; see :mod:`cosim.build.builder`); the default is this one.

A NAME that is ``module:function`` (``motor:component``, ``./models/motor.py:component``)
is the user's own component, found relative to the working directory; its FMU goes to
``./fmus/`` (or ``--out``), never into the project's ``fmus/``, and the path is printed.

Without names, every component of ``cosim.components.CATALOG`` whose package exists is
built (the others are reported as skipped), but those that need a data file
(``FILE_OPTIONS``: ``table``), which are built by name with ``--option file=PATH``; a
component that exists and fails to build is an error. Unchanged FMUs (same guid) are not
rebuilt.
"""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

from cosim.errors import CosimError

__all__ = ["register", "run"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "build", help="generate, compile and zip the components' FMI 2.0 / 3.0 FMUs",
        description="Build fmus/NAME.fmu (FMI 2.0) and/or fmus/fmi3/NAME.fmu (FMI 3.0): "
                    "Co-Simulation, and Model Exchange too for continuous components, for "
                    "the named components, or for all.")
    parser.add_argument("names", nargs="*", metavar="NAME",
                        help="catalog components to build (default: the whole catalog), or "
                             "module:function of your own (found in the working directory; "
                             "written to ./fmus/ unless --out)")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="output folder (default: fmus/ of the cosim checkout around "
                             "the working directory, or of an editable install; without "
                             "a checkout, the user cache $XDG_CACHE_HOME/cosim/fmus, "
                             "i.e. ~/.cache/cosim/fmus)")
    parser.add_argument("--force", action="store_true",
                        help="rebuild even when the FMU is up to date")
    parser.add_argument("--platform", default=None, metavar="P[,P...]",
                        help="FMI platforms to put binaries in each FMU for, comma-separated "
                             "(default: this one; win64 is cross-compiled with "
                             "x86_64-w64-mingw32-gcc or $CC_WIN64)")
    parser.add_argument("--fmi", default="2", metavar="2|3|2,3",
                        help="FMI versions to build, comma-separated (default: 2)")
    parser.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                        help="an option of the named components (repeatable), e.g. "
                             "`cosim build table --option file=log.csv --option outside=error`")
    parser.set_defaults(func=run)


def fmi_versions(text: str) -> tuple[str, ...]:
    """``"2"``, ``"3"``, ``"2,3"`` (also ``"2.0"``, ``"3.0"``) as FMI version strings."""
    from cosim.build.builder import FmuBuildError

    out = []
    for part in text.split(","):
        v = {"2": "2.0", "2.0": "2.0", "3": "3.0", "3.0": "3.0"}.get(part.strip())
        if v is None:
            raise FmuBuildError(f"--fmi {text!r}: unknown FMI version {part.strip()!r} "
                                "(give 2, 3 or 2,3)")
        out.append(v)
    return tuple(dict.fromkeys(out))


def _exists(name: str) -> bool:
    from cosim.components import LOCATIONS

    # a block of a family (sources:step, ...) lives in its family's package
    module = LOCATIONS.get(name, f"{name}:component").partition(":")[0]
    try:
        return importlib.util.find_spec(f"cosim.components.{module}") is not None
    except ModuleNotFoundError:
        return False


def _named(name: str, exc: BaseException) -> str:
    """The one-line message of ``exc`` naming component ``name`` once."""
    msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    prefix = f"component {name!r}: "
    return msg if msg.startswith(prefix) else prefix + msg


def _build_one(name: str, component_of, out_dir: Path, args, versions, platforms) -> None:
    """Build ``component_of()`` for every version into ``out_dir``, printing each path."""
    from cosim.build import build_fmu
    from cosim.build.builder import FmuBuildError, fmu_path
    from cosim.build.zipped import read_guid

    for version in versions:
        start = time.perf_counter()
        try:
            component = component_of()
            before = read_guid(fmu_path(out_dir, component.name, version))
            built = build_fmu(component, out_dir, force=args.force, platforms=platforms,
                              fmi_version=version)
        except CosimError as exc:
            raise FmuBuildError(_named(name, exc)) from exc
        except Exception as exc:  # a broken component definition: name it, one line
            raise FmuBuildError(f"component {name!r}: {type(exc).__name__}: {exc}") from exc
        guid = read_guid(built)
        state = "up to date" if (before == guid and not args.force) else "built"
        print(f"{state} {built} (FMI {version}) [{', '.join(platforms)}] "
              f"({time.perf_counter() - start:.2f} s)")


def run(args) -> int:
    from cosim.components import CATALOG, FILE_OPTIONS, load
    from cosim.assignments import option_assignments
    from cosim.build import default_fmu_dir
    from cosim.build.builder import FmuBuildError, resolve_platforms
    from cosim.user_components import is_function_reference, load_function_component

    versions = fmi_versions(args.fmi)
    platforms = resolve_platforms(
        [p.strip() for p in args.platform.split(",")] if args.platform else None)
    names = list(args.names) or list(CATALOG)
    options = option_assignments(args.option)
    if options and not args.names:
        raise FmuBuildError("--option applies to the components named; name them")
    for name in names:
        if name not in CATALOG and not is_function_reference(name):
            load(name)  # raises UnknownComponentError naming the catalog
    for name in names:
        if is_function_reference(name):  # the user's own: beside the user, never fmus/ of cosim
            out = args.out if args.out is not None else Path.cwd() / "fmus"
            _build_one(name, lambda n=name: load_function_component(n, Path.cwd(), **options),
                       out, args, versions, platforms)
            continue
        out_dir = args.out if args.out is not None else default_fmu_dir()
        if not args.names and name in FILE_OPTIONS:
            print(f"skip {name}: needs option {', '.join(FILE_OPTIONS[name])} "
                  f"(cosim build {name} --option {FILE_OPTIONS[name][0]}=PATH)")
            continue
        if not _exists(name):
            if args.names:
                raise FmuBuildError(f"component {name!r}: package cosim.components.{name} "
                                    "does not exist yet")
            print(f"skip {name}: package cosim.components.{name} does not exist yet")
            continue
        _build_one(name, lambda n=name: load(n, **options), out_dir, args, versions, platforms)
    return 0
