"""What every plant study shares around its computation: the command line and the output.

The command-line frame (``--out``, ``--n``, ``--param``, and :func:`run_study`: one-line
errors, one "wrote FILE" line per file), the table writers (CSV with a header line,
markdown) and figure saving with fixed metadata.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from cosim.errors import CosimError

__all__ = [
    "StudyError",
    "study_parser",
    "parse_assignments",
    "run_study",
    "grid_study_main",
    "output_folder",
    "write_csv",
    "write_markdown_table",
    "write_markdown_report",
    "save_figure",
]


class StudyError(CosimError, ValueError):
    """A study argument that cannot be used."""


def parse_assignments(items: Sequence[str] | None, what: str = "--param") -> dict[str, float]:
    out: dict[str, float] = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        try:
            if not sep or not name:
                raise ValueError
            out[name.strip()] = float(value)
        except ValueError:
            raise StudyError(f"{what} must be NAME=NUMBER, got {item!r}") from None
    return out


def study_parser(prog: str, description: str, n_default: int) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument("--out", required=True, help="directory for the figures and tables")
    parser.add_argument("--n", type=int, default=n_default,
                        help=f"grid points per axis (default {n_default})")
    parser.add_argument("--param", nargs="+", metavar="NAME=VALUE",
                        help="plant parameter overrides (e.g. mode=-1, Lm1=0.5)")
    return parser


def run_study(name: str, write: Callable[[], Sequence[Path]]) -> int:
    """Exit code of a study's command line: ``write()`` returns the files it wrote, each
    printed as "wrote FILE"; a :class:`CosimError` is one line "NAME: error: ..." on stderr
    and exit code 1."""
    try:
        files = write()
    except CosimError as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 1
    for f in files:
        print(f"wrote {f}")
    return 0


def grid_study_main(name: str, description: str, n_default: int, write, argv=None) -> int:
    """The command line of a grid study ``python -m cosim.analysis.NAME --out DIR [--n N]
    [--param NAME=VALUE ...]``: ``write(out, n, params)`` returns the files it wrote."""
    args = study_parser(f"python -m cosim.analysis.{name}", description, n_default).parse_args(argv)
    return run_study(name, lambda: write(Path(args.out), args.n,
                                         parse_assignments(args.param) or None))


def output_folder(out) -> Path:
    """``out`` as a Path, created with its parents if missing."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return out


def write_csv(path: Path, header: Sequence[str], rows) -> None:
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(header)
        for row in rows:
            writer.writerow([_cell(v) for v in row])


def _cell(v) -> str:
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else str(v))
    return str(v)


def write_markdown_table(header: Sequence[str], rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        lines.append("| " + " | ".join(_md(v) for v in row) + " |")
    return "\n".join(lines)


def write_markdown_report(path: Path, title: str, header: Sequence[str], rows,
                          preamble: str | None = None) -> None:
    """A markdown file: "# title", an optional preamble paragraph, then the table."""
    intro = f"{preamble}\n\n" if preamble is not None else ""
    path.write_text(f"# {title}\n\n" + intro + write_markdown_table(header, rows) + "\n")


def _md(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v).replace("|", "\\|")


def save_figure(fig, path: Path) -> None:
    """PNG at 110 dpi; "Software" is "cosim" as in cosim.report.figures (no matplotlib
    version: the same bytes across installs and reruns)."""
    fig.savefig(path, dpi=110, metadata={"Software": "cosim"})
