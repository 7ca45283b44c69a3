"""`cosim compare`: two results, signal by signal, within a tolerance tube.

    cosim compare A B [--signals S ...] [--map A_NAME=B_NAME ...] [--abs X] [--rel Y] [--time T]
                  [--figures DIR]

A and B: our results (DIR/VARIANT.csv, .parquet, .mat, or DIR::VARIANT), a CSV of fmpy or
OMSimulator, a MAT file of Simulink (a time vector and signals). A is the reference: B
passes where each of its points lies within abs + rel |a| of A somewhere within +-T s.

Signals are matched by name (--map renames A's to B's); where the time grids differ, A
is interpolated linearly at B's times (said in the output). The table gives the largest
difference of each signal and where, the largest excursion outside the tube and the
first time out of it. Exit status 0 when every signal passes, 1 when one fails, 2 for
bad input (one line naming the file or signal). Without --abs/--rel/--time each signal
takes its unit's default (cosim.signals.tube.UNIT_TOLERANCES). The comparison is
:mod:`cosim.signals.compare`; this module parses the arguments and prints.
"""

from __future__ import annotations

import sys

from cosim.cli import one_line

__all__ = ["register"]


def _mapping(items) -> dict[str, str]:
    from cosim.signals.compare import CompareError

    out = {}
    for item in items or ():
        a, sep, b = item.partition("=")
        if not sep or not a.strip() or not b.strip():
            raise CompareError(f"--map {item!r}: expected A_NAME=B_NAME")
        out[a.strip()] = b.strip()
    return out


def _table(comparison) -> list[str]:
    rows = [("signal", "unit", "max |B-A|", "at (s)", "excursion", "at (s)", "first out (s)", "verdict")]
    for r in comparison.results:
        rows.append((r.name, comparison.units.get(r.name, "") or "-", f"{r.max_error:.3g}",
                     "-" if r.max_error_at is None else f"{r.max_error_at:.6g}",
                     f"{r.max_excursion:.3g}", "-" if r.at is None else f"{r.at:.6g}",
                     "-" if r.first_failure is None else f"{r.first_failure:.6g}", "ok" if r.passed else "FAIL"))
    widths = [max(len(row[k]) for row in rows) for k in range(len(rows[0]))]
    return ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in rows]


def _compare(args) -> int:
    from pathlib import Path

    from cosim.errors import CosimError
    from cosim.signals.compare import compare_results, load_result

    tolerance = {k: getattr(args, k) for k in ("abs", "rel", "time") if getattr(args, k) is not None}
    if tolerance.get("rel", 0.0) >= 1:
        print(f"cosim: compare: --rel {tolerance['rel']:g}: expected a fraction below 1", file=sys.stderr)
        return 2
    try:
        a, b = load_result(args.a), load_result(args.b)
        comparison = compare_results(a, b, args.signals or (), _mapping(args.map), tolerance)
    except (CosimError, OSError) as exc:  # bad input: one line, exit 2
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        if isinstance(exc, OSError) and exc.filename:
            text = f"{exc.strerror or exc}: {exc.filename}"
        print(one_line(f"cosim: compare: {text}"), file=sys.stderr)
        return 2
    t0, t1 = comparison.time_range
    print(f"A: {a.source}\nB: {b.source}")
    if comparison.resampled:
        print(f"time grids differ: A interpolated linearly at B's {comparison.points} times in [{t0:g}, {t1:g}] s")
    else:
        print(f"same time grid: {comparison.points} points in [{t0:g}, {t1:g}] s")
    for line in _table(comparison):
        print(line)
    if comparison.only_a:
        print(f"only in A (not compared): {', '.join(comparison.only_a)}")
    if comparison.only_b:
        print(f"only in B (not compared): {', '.join(comparison.only_b)}")
    if args.figures:
        from cosim.regression_figures import figure_name, tube_figure

        for r in comparison.results:
            tube_figure(Path(args.figures) / f"{figure_name(r.name)}.png", r,
                        f"{r.name}: {'within tolerance' if r.passed else f'out of tolerance from t = {r.first_failure:.6g} s'}",
                        comparison.units.get(r.name, ""), labels=("A", "B"))
        print(f"figures: {args.figures}")
    failed = [r for r in comparison.results if not r.passed]
    print(f"{'FAIL' if failed else 'ok'}: {len(comparison.results) - len(failed)} of {len(comparison.results)} "
          f"signals within tolerance")
    for r in failed:
        print(one_line(f"cosim: compare: {r.message()}"), file=sys.stderr)
    return 1 if failed else 0


def _nonnegative(text: str) -> float:
    import argparse
    import math

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v) or v < 0:
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return v


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "compare", help="compare two results signal by signal within a tolerance tube",
        description=" ".join(__doc__.split("\n\n")[2].split()),
    )
    p.add_argument("a", metavar="A", help="the reference: a results file, DIR::VARIANT, a CSV of fmpy/OMSimulator, a MAT file")
    p.add_argument("b", metavar="B", help="the result checked against A (same forms)")
    p.add_argument("--signals", nargs="+", metavar="S", help="A's signals to compare (default: every one both have)")
    p.add_argument("--map", nargs="+", metavar="A_NAME=B_NAME", help="A's signal A_NAME is B's B_NAME")
    p.add_argument("--abs", type=_nonnegative, metavar="X", help="absolute tolerance (the signal's unit)")
    p.add_argument("--rel", type=_nonnegative, metavar="Y", help="relative tolerance (fraction of |A|, below 1)")
    p.add_argument("--time", type=_nonnegative, metavar="T", help="time tolerance (s): lead or lag allowed")
    p.add_argument("--figures", metavar="DIR", help="write a PNG per signal (A, B, the tube, the largest excursion)")
    p.set_defaults(func=_compare)
