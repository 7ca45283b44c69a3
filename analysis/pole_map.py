"""Poles of the linearised five-bar plant across the reachable motor-angle square.

    python -m cosim.analysis.pole_map --out DIR [--n 61] [--param Lm1=0.1 ...]

At every grid point where the plant is valid at rest (status 0) the plant is linearised
at its gravity-holding equilibrium (dq = 0, tau1, tau2 the gravity torques, disturbances
zero) with :mod:`cosim.linear`. At rest the linearisation is M ddq + Lm dq + K dq = tau
with K the Hessian of the potential, so with M, Lm positive definite the number of
unstable poles equals the number of negative eigenvalues of K (a pose the arms would fall
away from); the table lists both counts.

Writes pole_map_poles.png (all poles in the complex plane, symlog real axis),
pole_map_joint.png (largest real part and unstable count over (q1, q2)), pole_map.csv
(one row per valid point) and pole_map.md (summary).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from cosim.analysis.plant_grid import (
    JointGrid,
    default_pose,
    grid_validity,
    plant_and_parameters,
    rest_point,
)
from cosim.analysis.study_output import (
    grid_study_main,
    output_folder,
    save_figure,
    write_csv,
    write_markdown_report,
)
from cosim.linear import Linearizer, LinearizationError, OperatingPointSolver

__all__ = ["PoleMap", "pole_map", "write_pole_map", "main"]


@dataclass(frozen=True)
class PoleMap:
    """Poles at the valid points of a grid (index = position in ``grid.points()``)."""

    grid: JointGrid
    index: np.ndarray  # grid positions of the rows below
    q: np.ndarray  # N x 2 (rad)
    xy: np.ndarray  # N x 2 end effector (m)
    poles: np.ndarray  # N x 4 complex, sorted by real part
    negative_stiffness: np.ndarray  # N: negative eigenvalues of K = Hessian of V
    skipped: int  # valid-status points where the linearisation was refused
    default_pose: tuple[float, float]
    default_poles: np.ndarray

    @property
    def unstable(self) -> np.ndarray:
        return np.sum(self.poles.real > 0, axis=1)


def pole_map(n: int = 61, params=None) -> PoleMap:
    plant, fns, p = plant_and_parameters(params)
    grid = JointGrid(n)
    q_all = grid.points()
    valid = np.flatnonzero(grid_validity(plant, p, q_all) == 0)
    solver, lin = OperatingPointSolver(plant), Linearizer(plant)
    qs = ca.SX.sym("q", 2)
    V = fns.energy(ca.vertcat(qs, 0, 0), p)[1]
    hessian = ca.Function("K", [qs], [ca.hessian(V, qs)[0]])
    rows, poles, negk, xy = [], [], [], []
    skipped = 0

    def poles_at(q):
        ev = np.linalg.eigvals(lin.matrices(rest_point(solver, q, p)).A)
        return np.array(sorted(ev, key=lambda z: (z.real, z.imag)))

    for k in valid:
        q = q_all[:, k]
        try:
            ev = poles_at(q)
        except LinearizationError:
            skipped += 1
            continue
        K = np.array(hessian(q))
        rows.append(k)
        poles.append(ev)
        negk.append(int(np.sum(np.linalg.eigvalsh((K + K.T) / 2) < 0)))
        xy.append(np.asarray(fns.forward_kinematics(q, p)).ravel())
    pose = default_pose(plant, p)
    return PoleMap(
        grid=grid,
        index=np.array(rows, int),
        q=q_all[:, rows].T,
        xy=np.array(xy).reshape(-1, 2),
        poles=np.array(poles).reshape(-1, 4),
        negative_stiffness=np.array(negk, int),
        skipped=skipped,
        default_pose=pose,
        default_poles=poles_at(pose),
    )


def summary_rows(pm: PoleMap) -> list[tuple[str, str]]:
    re = pm.poles.real
    unstable = pm.unstable
    rows = [
        ("grid", f"{pm.grid.n} x {pm.grid.n} over [-pi, pi]^2 rad; {len(pm.index)} valid points "
                 f"linearised ({pm.skipped} refused)"),
        ("default pose poles (1/s)", ", ".join(_z(z) for z in pm.default_poles)),
        ("fastest pole (1/s)", f"{re.min():.4g}"),
        ("slowest stable pole (1/s)", f"{np.where(re < 0, re, -np.inf).max():.4g}"),
        ("largest real part (1/s)", f"{re.max():.4g}"),
        ("largest imaginary part (1/s)", f"{np.abs(pm.poles.imag).max():.4g}"),
    ]
    for count in range(3):
        share = np.mean(unstable == count)
        rows.append((f"points with {count} unstable poles", f"{np.sum(unstable == count)} ({share:.1%})"))
    agree = np.mean(unstable == pm.negative_stiffness)
    rows.append(("unstable count = negative-stiffness count", f"{agree:.1%} of the points"))
    return rows


def _z(z: complex) -> str:
    return f"{z.real:.4g}" if z.imag == 0 else f"{z.real:.4g}{z.imag:+.4g}j"


def _plot(pm: PoleMap, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    colour = np.repeat(pm.unstable, 4)
    sc = ax.scatter(pm.poles.real.ravel(), pm.poles.imag.ravel(), c=colour, s=6, cmap="coolwarm",
                    vmin=0, vmax=2)
    ax.plot(pm.default_poles.real, pm.default_poles.imag, "k*", ms=10, label="default pose")
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set(xlabel="real part (1/s, symlog)", ylabel="imaginary part (1/s)",
           title="poles of the linearised plant at every valid grid point")
    fig.colorbar(sc, ax=ax, label="unstable poles at that point")
    ax.legend(loc="upper left")
    poles_png = out / "pole_map_poles.png"
    save_figure(fig, poles_png)
    plt.close(fig)

    g = pm.grid
    extent = (g.q1[0], g.q1[-1], g.q2[0], g.q2[-1])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    for ax, values, title, cmap in (
        (axes[0], pm.poles.real.max(axis=1), "largest real part (1/s)", "coolwarm"),
        (axes[1], pm.unstable.astype(float), "number of unstable poles", "Reds"),
    ):
        img = np.full(g.n * g.n, np.nan)
        img[pm.index] = values
        ax.set_facecolor("0.75")
        lim = np.nanmax(np.abs(img)) if cmap == "coolwarm" else 2
        im = ax.imshow(g.image(img), origin="lower", extent=extent, cmap=cmap,
                       vmin=-lim if cmap == "coolwarm" else 0, vmax=lim, interpolation="nearest")
        ax.plot(*pm.default_pose, "k*", ms=10)
        ax.set(xlabel="q1 (rad)", ylabel="q2 (rad)", title=title)
        fig.colorbar(im, ax=ax, shrink=0.85)
    fig.suptitle("gravity-holding equilibria (grey: not valid at rest)")
    joint_png = out / "pole_map_joint.png"
    save_figure(fig, joint_png)
    plt.close(fig)
    return [poles_png, joint_png]


def write_pole_map(out: Path, n: int = 61, params=None) -> list[Path]:
    out = output_folder(out)
    pm = pole_map(n, params)
    files = _plot(pm, out)
    header = ["q1", "q2", "x", "y"] + [f"pole{i}_{part}" for i in range(1, 5) for part in ("re", "im")]
    header += ["unstable", "negative_stiffness"]
    rows = []
    for k in range(len(pm.index)):
        row = [float(v) for v in (*pm.q[k], *pm.xy[k])]
        for z in pm.poles[k]:
            row += [float(z.real), float(z.imag)]
        rows.append(row + [int(pm.unstable[k]), int(pm.negative_stiffness[k])])
    csv_path = out / "pole_map.csv"
    write_csv(csv_path, header, rows)
    md = out / "pole_map.md"
    write_markdown_report(md, "Poles of the linearised five-bar plant", ["quantity", "value"],
                          summary_rows(pm))
    return files + [csv_path, md]


def main(argv=None) -> int:
    return grid_study_main("pole_map", "Poles of the linearised five-bar plant over the workspace",
                           61, write_pole_map, argv)


if __name__ == "__main__":
    sys.exit(main())
