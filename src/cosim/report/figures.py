"""PNG figures of a scenario run like Figs. 7-14 of the paper, every variant on shared axes.

* ``joints.png``: each joint's position against its reference (Figs. 7, 11);
* ``errors.png``: tracking error e = q_ref - q per joint (Figs. 8, 12);
* ``torques.png``: control torque per joint (Figs. 9, 13; the paper plots voltage);
* ``path.png``: end-effector path against the reference path (Figs. 10, 14).

Drawn with matplotlib's object API on the Agg canvas (no pyplot state, no display). Time
series longer than :data:`DISPLAY_BINS` x 2 points are drawn through
:func:`display_points` (the minimum and maximum of each of ``DISPLAY_BINS`` bins, in time
order): at 880 pixels across this looks the same, a switching torque's band included, and
draws several times faster than all 10,001 points.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from cosim.scenario.schema import MetricsSpec

__all__ = ["write_figures", "display_points", "DISPLAY_BINS"]

DISPLAY_BINS = 1000


def display_points(t: np.ndarray, y: np.ndarray, bins: int = DISPLAY_BINS) -> tuple[np.ndarray, np.ndarray]:
    """``(t, y)`` reduced to the first and last point and, in each of ``bins`` equal
    runs of samples, its minimum and maximum in the order they occur."""
    n = len(y)
    if n <= 2 * bins + 2:
        return t, y
    edges = np.linspace(0, n, bins + 1).astype(int)
    keep = [0, n - 1]
    for a, b in zip(edges[:-1], edges[1:]):
        seg = y[a:b]
        keep += [a + int(np.argmin(seg)), a + int(np.argmax(seg))]
    idx = np.unique(keep)
    return t[idx], y[idx]


def _figure(rows: int, height: float = 2.6):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, height * rows), dpi=110)
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, axes


def write_figures(runs: Sequence, spec: MetricsSpec, out_dir: str | Path, title: str = "") -> list[Path]:
    """Write the figures of ``runs`` (VariantRun) into ``out_dir``; returns the paths.

    The figures are independent: where ``fork`` exists and there is more than one core,
    half of them are drawn in a forked child while this process draws the rest (the
    same bytes either way; drawing dominates a run's wall time)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if not runs or not spec.joints:
        return []
    jobs = [("joints.png", _joints), ("errors.png", _errors), ("torques.png", _torques)]
    if spec.path is not None:
        jobs.append(("path.png", _path))
    mine, theirs = jobs[::2], jobs[1::2]
    child = _fork(lambda: [draw(runs, spec, title, out_dir / name) for name, draw in theirs])
    if child is None:
        mine = jobs
    for name, draw in mine:
        draw(runs, spec, title, out_dir / name)
    if child is not None:
        child.join()
        if child.exitcode != 0:  # the child's error was printed; draw its figures here
            for name, draw in theirs:
                draw(runs, spec, title, out_dir / name)
    return [out_dir / name for name, _ in jobs]


def _fork(work):
    """``work()`` started in a forked child process, or None where that is not possible."""
    import multiprocessing
    import os

    if (os.cpu_count() or 1) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return None
    proc = multiprocessing.get_context("fork").Process(target=work, daemon=True)
    proc.start()
    return proc


_META = {"Software": "cosim"}  # no matplotlib version: same bytes across installs


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, metadata=_META)


def _joints(runs, spec, title, path) -> None:
    n = len(spec.joints)
    ref_run = runs[0].recording
    fig, axes = _figure(n)
    for ax, j in zip(axes, spec.joints):
        ax.plot(*display_points(ref_run.time, ref_run.column(str(j.reference))), "k--", lw=1.2,
                label="reference")
        for r in runs:
            ax.plot(*display_points(r.recording.time, r.recording.column(str(j.position))), lw=1.0,
                    label=r.label)
        ax.set_ylabel(f"{j.name}: {j.position.variable} (rad)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    axes[0].set_title(f"{title}: joint positions against reference" if title else "joint positions")
    axes[-1].set_xlabel("t (s)")
    _save(fig, path)


def _series(runs, spec, title, path, what: str, ylabel: str) -> None:
    fig, axes = _figure(len(spec.joints))
    for ax, j in zip(axes, spec.joints):
        for r in runs:
            rec = r.recording
            if what == "error":
                y = rec.column(str(j.reference)) - rec.column(str(j.position))
            else:
                y = rec.column(str(j.torque))
            ax.plot(*display_points(rec.time, y), lw=0.8, label=r.label)
        ax.set_ylabel(f"{j.name}: {ylabel}")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    axes[0].set_title(f"{title}: tracking {what}" if title else f"tracking {what}")
    axes[-1].set_xlabel("t (s)")
    _save(fig, path)


def _errors(runs, spec, title, path) -> None:
    _series(runs, spec, title, path, "error", "e (rad)")


def _torques(runs, spec, title, path) -> None:
    _series(runs, spec, title, path, "torque", "tau (N.m)")


def _path(runs, spec, title, path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    p = spec.path
    ref_run = runs[0].recording
    fig = Figure(figsize=(6.0, 6.0), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(1e3 * ref_run.column(str(p.x_ref)), 1e3 * ref_run.column(str(p.y_ref)), "k--", lw=1.2,
            label="reference")
    for r in runs:
        rec = r.recording
        ax.plot(1e3 * rec.column(str(p.x)), 1e3 * rec.column(str(p.y)), lw=0.9, label=r.label)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"{title}: end-effector path" if title else "end-effector path")
    _save(fig, path)
