"""The five-bar plant sampled on a grid of motor angles, shared by the plant studies.

A :class:`JointGrid` is an n x n grid of (q1, q2) over a box (default the full circle
[-pi, pi) on both axes); :func:`grid_validity` evaluates the plant's status at rest on
every grid point (0 valid; the codes of ``cosim.components.fivebar.validity``), vectorised
with CasADi ``map``; :func:`rest_point` is the gravity-holding equilibrium at a pose.
Also the command-line frame every study shares (``--out``, ``--n``, ``--param``, and
:func:`run_study`: one-line errors, one "wrote FILE" line per file) and the table writers
(CSV with a header line, markdown).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from cosim.errors import CosimError

__all__ = [
    "StudyError",
    "JointGrid",
    "plant_and_parameters",
    "default_pose",
    "rest_point",
    "grid_validity",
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


@dataclass(frozen=True)
class JointGrid:
    """n x n motor angles: q1 along columns, q2 along rows (rad)."""

    n: int
    q1_range: tuple[float, float] = (-math.pi, math.pi)
    q2_range: tuple[float, float] = (-math.pi, math.pi)

    def __post_init__(self) -> None:
        if self.n < 2:
            raise StudyError(f"grid size n must be at least 2, got {self.n}")

    @property
    def q1(self) -> np.ndarray:
        return np.linspace(*self.q1_range, self.n)

    @property
    def q2(self) -> np.ndarray:
        return np.linspace(*self.q2_range, self.n)

    def points(self) -> np.ndarray:
        """2 x n^2 array of (q1, q2), q1 fastest (row-major over the (q2, q1) image)."""
        g1, g2 = np.meshgrid(self.q1, self.q2)
        return np.vstack([g1.ravel(), g2.ravel()])

    def image(self, values: np.ndarray) -> np.ndarray:
        """A per-point vector as an n x n image (rows q2, columns q1)."""
        return np.asarray(values).reshape(self.n, self.n)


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


def plant_and_parameters(params: Mapping[str, float] | None = None):
    """(plant Component, model Functions, parameter vector) with ``params`` applied."""
    from cosim.components import fivebar
    from cosim.linear import parameter_vector

    plant = fivebar.component()
    return plant, fivebar.model(), parameter_vector(plant, params)


def default_pose(plant, p: Sequence[float]) -> tuple[float, float]:
    """The plant's initial motor angles (q1_0, q2_0) in ``p`` (rad)."""
    names = plant.names("parameters")
    return p[names.index("q1_0")], p[names.index("q2_0")]


def rest_point(solver, pose, p: Sequence[float]):
    """The gravity-holding equilibrium at ``pose`` = (q1, q2) (rad), velocities zero, from a
    :class:`cosim.linear.OperatingPointSolver` of the plant."""
    return solver(x={"q1": pose[0], "q2": pose[1], "dq1": 0.0, "dq2": 0.0}, params=p)


def grid_validity(plant, p: Sequence[float], q: np.ndarray) -> np.ndarray:
    """Status code of the plant at rest at each column of q (2 x N): 0 valid."""
    x = ca.MX.sym("x", plant.nx)
    zero_t, zero_u = ca.DM(0), ca.DM.zeros(plant.nu)
    f = ca.Function("status_at", [x], [plant.status(zero_t, x, zero_u, ca.DM(p))])
    n = q.shape[1]
    xs = np.vstack([q, np.zeros((plant.nx - 2, n))])
    return np.asarray(f.map(n)(xs)).ravel().astype(int)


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
    # fixed metadata so reruns give identical files
    fig.savefig(path, dpi=110, metadata={"Software": None})
