"""Command line: ``main(argv) -> int`` with one module per subcommand group.

Each module in ``SUBCOMMANDS`` defines ``register(subparsers)``, which adds its parser
and sets ``func(args) -> int`` as the default. A :class:`~cosim.errors.CosimError`
raised by a subcommand is printed as one line on stderr with exit status 1; so is an
``OSError`` (an output folder that cannot be created, a file that cannot be read).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from cosim import __version__
from cosim.errors import CosimError

__all__ = ["main", "build_parser", "SUBCOMMANDS", "one_line"]

SUBCOMMANDS = (
    "cosim.cli.plant",
    "cosim.cli.build",
    "cosim.cli.run",
    "cosim.cli.regress",
    "cosim.cli.compare",
    "cosim.cli.linearize",
    "cosim.cli.ssp",
    "cosim.cli.tune",
    "cosim.cli.fit",
    "cosim.cli.sweep",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cosim",
        description="FMI co-simulation toolkit: five-bar robot, CMAC adaptive control.",
    )
    parser.add_argument("--version", action="version", version=f"cosim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(name).register(sub)
    return parser


def one_line(message: str) -> str:
    """``message`` with control characters escaped (one line on the terminal)."""
    from cosim.scenario.located import printable

    return printable(message)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)[1:]  # the subcommand's own (cosim run --resume)
    if not hasattr(args, "func"):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except CosimError as exc:  # one line per problem (a scenario may have several)
        for line in str(exc).splitlines() or [type(exc).__name__]:
            print(f"cosim: error: {one_line(line)}", file=sys.stderr)
        return 1
    except OSError as exc:  # a folder or file the user named cannot be read or written
        where = f": {exc.filename}" if exc.filename else ""
        print(one_line(f"cosim: error: {exc.strerror or exc}{where}"), file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("cosim: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
