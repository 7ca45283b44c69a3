"""``--figure-format`` and ``--dpi``: the figure options of every command that draws
(``cosim run``, ``cosim sweep``), one parser and one message for each."""

from __future__ import annotations

import argparse

from cosim.report.figure_render import FigureFormatError, parse_formats

__all__ = ["add_figure_options"]


def _formats(text: str) -> tuple[str, ...]:
    try:
        return parse_formats(text)
    except FigureFormatError as exc:
        raise argparse.ArgumentTypeError(str(exc).partition(": ")[2]) from None


def _dpi(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0 < value < 10000:
        raise argparse.ArgumentTypeError(f"expected a positive number of dots per inch (< 10000), got {text!r}")
    return value


def add_figure_options(parser: argparse.ArgumentParser, dpi: float | None) -> None:
    """``--figure-format png,svg,pdf`` (default png) and ``--dpi N`` (default ``dpi``;
    None: the command's own figures choose)."""
    parser.add_argument("--figure-format", type=_formats, default=("png",), metavar="png,svg,pdf",
                        help="figure file formats, comma-separated (default png)")
    default = f"{dpi:g}" if dpi else "each figure's own"
    parser.add_argument("--dpi", type=_dpi, default=dpi, metavar="N",
                        help=f"figure resolution in dots per inch (default {default})")
