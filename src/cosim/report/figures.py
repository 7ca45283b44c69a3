"""PNG figures of a scenario run like Figs. 7-14 of the paper, every variant on shared axes.

* ``joints.png``: each joint's position against its reference (Figs. 7, 11);
* ``errors.png``: tracking error e = q_ref - q per joint (Figs. 8, 12);
* ``torques.png``: control torque per joint (Figs. 9, 13; the paper plots voltage);
* ``path.png``: end-effector path against the reference path (Figs. 10, 14).

Drawn with matplotlib's object API on the Agg canvas (no pyplot state, no display).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from cosim.scenario.schema import MetricsSpec

__all__ = ["write_figures"]


def _figure(rows: int, height: float = 2.6):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, height * rows), dpi=110)
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, axes


def write_figures(runs: Sequence, spec: MetricsSpec, out_dir: str | Path, title: str = "") -> list[Path]:
    """Write the figures of ``runs`` (VariantRun) into ``out_dir``; returns the paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    if not runs or not spec.joints:
        return paths
    meta = {"Software": "cosim"}  # no matplotlib version: same bytes across installs

    def save(fig, name):
        fig.tight_layout()
        p = out_dir / name
        fig.savefig(p, metadata=meta)
        paths.append(p)

    n = len(spec.joints)
    ref_run = runs[0].recording
    fig, axes = _figure(n)
    for ax, j in zip(axes, spec.joints):
        ax.plot(ref_run.time, ref_run.column(str(j.reference)), "k--", lw=1.2, label="reference")
        for r in runs:
            ax.plot(r.recording.time, r.recording.column(str(j.position)), lw=1.0, label=r.label)
        ax.set_ylabel(f"{j.name}: {j.position.variable} (rad)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    axes[0].set_title(f"{title}: joint positions against reference" if title else "joint positions")
    axes[-1].set_xlabel("t (s)")
    save(fig, "joints.png")

    for fname, what, ylabel in (("errors.png", "error", "e (rad)"), ("torques.png", "torque", "tau (N.m)")):
        fig, axes = _figure(n)
        for ax, j in zip(axes, spec.joints):
            for r in runs:
                rec = r.recording
                if what == "error":
                    y = rec.column(str(j.reference)) - rec.column(str(j.position))
                else:
                    y = rec.column(str(j.torque))
                ax.plot(rec.time, y, lw=0.8, label=r.label)
            ax.set_ylabel(f"{j.name}: {ylabel}")
            ax.grid(True, alpha=0.3)
        axes[0].legend(fontsize=7, loc="best")
        axes[0].set_title(f"{title}: tracking {what}" if title else f"tracking {what}")
        axes[-1].set_xlabel("t (s)")
        save(fig, fname)

    if spec.path is not None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        p = spec.path
        fig = Figure(figsize=(6.0, 6.0), dpi=110)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
        ax.plot(1e3 * ref_run.column(str(p.x_ref)), 1e3 * ref_run.column(str(p.y_ref)), "k--", lw=1.2, label="reference")
        for r in runs:
            rec = r.recording
            ax.plot(1e3 * rec.column(str(p.x)), 1e3 * rec.column(str(p.y)), lw=0.9, label=r.label)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
        ax.set_title(f"{title}: end-effector path" if title else "end-effector path")
        save(fig, "path.png")
    return paths
