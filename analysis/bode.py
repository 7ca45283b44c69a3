"""Bode magnitude of the linearised five-bar plant, motor torques to joint angles, at a few poses.

    python -m cosim.analysis.bode --out DIR [--pose Q1,Q2 ...] [--param NAME=VALUE ...]

At each pose (default: the initial pose and three others) the plant is linearised at its
gravity-holding equilibrium; the 2 x 2 transfer matrix G(s) = (M s^2 + Lm s + K)^-1 from
(tau1, tau2) to (q1, q2) is evaluated on a frequency grid. Three regimes are expected: the
stiffness K (gravity) below about |K|/Lm ~ 0.1 rad/s, the motor damping Lm (|G| ~ 1/(Lm w))
in the middle, the inertia M (|G| ~ 1/(M w^2)) above Lm/M ~ 1000 rad/s.

Writes bode.png (four panels, one curve per pose) and bode.csv / bode.md (|G| at a few
frequencies per pose and channel).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from cosim.analysis.plant_grid import (
    plant_and_parameters,
    rest_point,
)
from cosim.analysis.study_output import (
    StudyError,
    output_folder,
    parse_assignments,
    run_study,
    save_figure,
    write_csv,
    write_markdown_report,
)
from cosim.linear import Linearizer, OperatingPointSolver

__all__ = ["DEFAULT_POSES", "TABLE_FREQUENCIES", "frequency_responses", "write_bode", "main"]

DEFAULT_POSES: tuple[tuple[float, float], ...] = ((1.8, 1.35), (1.9, 1.2), (1.6, 0.9), (1.5, 1.6))
TABLE_FREQUENCIES: tuple[float, ...] = (0.01, 1.0, 10.0, 100.0, 1000.0, 10000.0)  # rad/s
CHANNELS = (("tau1", "q1"), ("tau2", "q1"), ("tau1", "q2"), ("tau2", "q2"))


def frequency_responses(poses=DEFAULT_POSES, omega=None, params=None):
    """{pose: (omega, G)} with G of shape (2, 2, len(omega)) (rad/(N m)), outputs x inputs."""
    plant, _, p = plant_and_parameters(params)
    omega = np.logspace(-3, 5, 400) if omega is None else np.asarray(omega, float)
    solver, lin = OperatingPointSolver(plant), Linearizer(plant)
    out = {}
    for pose in poses:
        sys_ = lin.statespace(rest_point(solver, pose, p))
        sub = sys_[["q1", "q2"], ["tau1", "tau2"]]
        out[tuple(pose)] = (omega, np.asarray(sub(1j * omega)))
    return out


def _parse_pose(text: str) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in text.split(","))
    except ValueError:
        raise StudyError(f"--pose must be Q1,Q2 in rad, got {text!r}") from None
    return a, b


def write_bode(out: Path, poses=DEFAULT_POSES, params=None) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = output_folder(out)
    responses = frequency_responses(poses, params=params)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True, constrained_layout=True)
    for (tau, q), ax in zip(CHANNELS, axes.ravel()):
        i, j = int(q[1]) - 1, int(tau[3]) - 1
        for pose, (omega, G) in responses.items():
            ax.loglog(omega, np.abs(G[i, j]), label=f"q = ({pose[0]:g}, {pose[1]:g})")
        ax.set(title=f"{tau} -> {q}", ylabel="|G| (rad/(N m))")
        ax.grid(True, which="major", lw=0.4)
    for ax in axes[1]:
        ax.set_xlabel("frequency (rad/s)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("linearised five-bar plant at gravity-holding equilibria")
    png = out / "bode.png"
    save_figure(fig, png)
    plt.close(fig)

    table = frequency_responses(poses, omega=TABLE_FREQUENCIES, params=params)
    header = ["q1", "q2", "input", "output"] + [f"mag_at_{w:g}" for w in TABLE_FREQUENCIES]
    rows = []
    for pose, (_, G) in table.items():
        for tau, q in CHANNELS:
            i, j = int(q[1]) - 1, int(tau[3]) - 1
            rows.append([pose[0], pose[1], tau, q] + [float(v) for v in np.abs(G[i, j])])
    csv_path = out / "bode.csv"
    write_csv(csv_path, header, rows)
    md = out / "bode.md"
    write_markdown_report(md, "Bode magnitude |G(jw)| (rad/(N m)), w in rad/s", header, rows)
    return [png, csv_path, md]


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m cosim.analysis.bode",
                                     description="Bode magnitude of the linearised plant")
    parser.add_argument("--out", required=True)
    parser.add_argument("--pose", nargs="+", metavar="Q1,Q2", help="poses (rad)")
    parser.add_argument("--param", nargs="+", metavar="NAME=VALUE")
    args = parser.parse_args(argv)

    def write():  # errors: e.g. a pose that cannot close, an unknown parameter
        poses = tuple(_parse_pose(s) for s in args.pose) if args.pose else DEFAULT_POSES
        return write_bode(Path(args.out), poses, parse_assignments(args.param) or None)

    return run_study("bode", write)


if __name__ == "__main__":
    sys.exit(main())
