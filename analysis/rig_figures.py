"""The rig's figures and voltage table from a results folder of a rig scenario run.

    python -m cosim.analysis.rig_figures RESULTS [--out DIR]

reads ``RESULTS/<variant>.csv`` (as written by ``cosim run scenarios/rig_*.yaml``; the
variant order from ``RESULTS/metrics.json``) and writes into DIR (default
``RESULTS/rig``):

* ``rig_joints.png``: each joint's measured angle against its reference (Figs. 7, 11);
* ``rig_errors.png``: e = q_ref - q_m per joint, q_m the encoder's angle (Figs. 8, 12);
* ``rig_voltage.png``: the control voltage v1, v2 per variant (Figs. 9, 13);
* ``rig_path.png``: end-effector path against the reference (Figs. 10, 14);
* ``rig_table.csv`` / ``rig_table.md``: per variant and joint, the error from the
  measured angle and from the true angle (mean e and mse, 1e-3 rad and 1e-3 rad^2), the
  peak and RMS voltage (V), the voltage's total variation per second (V/s) and the
  fraction of samples at the board limit.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Sequence

import numpy as np

from cosim.analysis.study_output import (
    StudyError,
    output_folder,
    run_study,
    save_figure,
    write_csv,
    write_markdown_report,
)
from cosim.report.csv import read_csv

__all__ = ["RIG_COLUMNS", "TABLE_HEADER", "read_results", "voltage_table", "write_rig_figures", "main"]

JOINTS = (1, 2)
JOINT_LABEL = {1: "A", 2: "B"}
V_LIMIT = 10.0  # V, the srv02 default v_max, for the at-limit fraction
RIG_COLUMNS = tuple(
    c for j in JOINTS for c in (f"reference.q{j}_ref", f"plant.q{j}", f"encoder.q{j}_m", f"voltage.v{j}")
) + ("plant.x", "plant.y", "reference.x_ref", "reference.y_ref")


def read_results(folder: Path) -> dict[str, dict[str, np.ndarray]]:
    """variant -> column name -> values, for every variant CSV of ``folder``."""
    folder = Path(folder)
    if not folder.is_dir():
        raise StudyError(f"results folder {str(folder)!r} does not exist")
    metrics = folder / "metrics.json"
    if metrics.is_file():
        names = json.loads(metrics.read_text())["variants"]
    else:
        names = sorted(p.stem for p in folder.glob("*.csv"))
    out = {}
    for name in names:
        path = folder / f"{name}.csv"
        if not path.is_file():
            raise StudyError(f"{path}: missing (listed in metrics.json)")
        header, data = read_csv(path)
        missing = [c for c in RIG_COLUMNS if c not in header]
        if missing:
            raise StudyError(f"{path}: not a rig run, missing column(s) {', '.join(missing)}")
        out[name] = {c: data[:, i] for i, c in enumerate(header)}
    if not out:
        raise StudyError(f"results folder {str(folder)!r} has no variant CSV files")
    return out


TABLE_HEADER = ("variant", "joint", "e_meas (1e-3 rad)", "mse_meas (1e-3 rad^2)",
                "e_true (1e-3 rad)", "mse_true (1e-3 rad^2)", "peak |v| (V)", "rms v (V)",
                "TV v (V/s)", "at limit")


def voltage_table(results: dict[str, dict[str, np.ndarray]]) -> list[tuple]:
    """Rows of :data:`TABLE_HEADER`, per variant and joint."""
    rows = []
    for name, c in results.items():
        t = c["time"]
        duration = float(t[-1] - t[0]) if t.size > 1 else math.nan
        for j in JOINTS:
            e_m = c[f"reference.q{j}_ref"] - c[f"encoder.q{j}_m"]
            e_t = c[f"reference.q{j}_ref"] - c[f"plant.q{j}"]
            v = c[f"voltage.v{j}"]
            rows.append((
                name, JOINT_LABEL[j],
                1e3 * float(np.mean(e_m)), 1e3 * float(np.mean(e_m**2)),
                1e3 * float(np.mean(e_t)), 1e3 * float(np.mean(e_t**2)),
                float(np.max(np.abs(v))), float(math.sqrt(np.mean(v**2))),
                float(np.sum(np.abs(np.diff(v)))) / duration,
                float(np.mean(np.abs(v) >= V_LIMIT * (1 - 1e-12))),
            ))
    return rows


def _axes(rows: int, height: float = 2.6, sharex: bool = True):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, height * rows), dpi=110)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, 1, sharex=sharex, squeeze=False)[:, 0]


def _per_joint(results, out: Path, file: str, title: str, ylabel: str, series) -> Path:
    fig, axes = _axes(len(JOINTS))
    for ax, j in zip(axes, JOINTS):
        first = next(iter(results.values()))
        if series == "position":
            ax.plot(first["time"], first[f"reference.q{j}_ref"], "k--", lw=1.0, label="reference")
        for name, c in results.items():
            y = {"position": c[f"encoder.q{j}_m"],
                 "error": 1e3 * (c[f"reference.q{j}_ref"] - c[f"encoder.q{j}_m"]),
                 "voltage": c[f"voltage.v{j}"]}[series]
            ax.plot(c["time"], y, lw=0.8, label=name)
        ax.set_ylabel(f"{ylabel}, joint {JOINT_LABEL[j]}")
        ax.grid(True, lw=0.3)
    axes[0].set_title(title)
    axes[0].legend(fontsize=7, loc="best")
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    path = out / file
    save_figure(fig, path)
    return path


def _path_figure(results, out: Path) -> Path:
    fig, (ax,) = _axes(1, height=6.0)
    first = next(iter(results.values()))
    ax.plot(1e3 * first["reference.x_ref"], 1e3 * first["reference.y_ref"], "k--", lw=1.0, label="reference")
    for name, c in results.items():
        ax.plot(1e3 * c["plant.x"], 1e3 * c["plant.y"], lw=0.8, label=name)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("end-effector path on the rig")
    ax.legend(fontsize=7)
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    path = out / "rig_path.png"
    save_figure(fig, path)
    return path


def write_rig_figures(results_folder: Path, out: Path | None = None) -> list[Path]:
    """Write the figures and table of the module docstring; returns the paths."""
    results = read_results(Path(results_folder))
    out = output_folder(out if out is not None else Path(results_folder) / "rig")
    files = [
        _per_joint(results, out, "rig_joints.png", "measured joint angles (encoder)", "q (rad)", "position"),
        _per_joint(results, out, "rig_errors.png", "error q_ref - q_m", "e (1e-3 rad)", "error"),
        _per_joint(results, out, "rig_voltage.png", "control voltage (as Figs. 9, 13)", "v (V)", "voltage"),
        _path_figure(results, out),
    ]
    rows = voltage_table(results)
    write_csv(out / "rig_table.csv", TABLE_HEADER, rows)
    write_markdown_report(
        out / "rig_table.md", f"Rig errors and control voltage: {Path(results_folder).name}",
        TABLE_HEADER, rows,
        preamble="e and mse from the encoder's angle (meas) and from the plant's (true).",
    )
    return files + [out / "rig_table.csv", out / "rig_table.md"]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m cosim.analysis.rig_figures",
                                     description="figures and voltage table of a rig run")
    parser.add_argument("results", help="results folder of cosim run scenarios/rig_*.yaml")
    parser.add_argument("--out", help="output folder (default RESULTS/rig)")
    args = parser.parse_args(argv)
    return run_study("rig_figures", lambda: write_rig_figures(
        Path(args.results), Path(args.out) if args.out else None))


if __name__ == "__main__":
    raise SystemExit(main())
