"""Singularity map of the five-bar plant over the motor-angle square.

    python -m cosim.analysis.singularity_map --out DIR [--n 181] [--param mode=-1 ...]

On an n x n grid of (q1, q2) it evaluates, from the plant's own CasADi functions:

- whether the chain closes: k = ((L3+L4)^2 - |P2-P1|^2)(|P2-P1|^2 - (L3-L4)^2) >= 0;
- closure (type II, "parallel") conditioning: sigma_min/sigma_max of phi_p = d loop /
  d(q3, q4), zero when links 3 and 4 are collinear (the motors cannot hold the end
  effector: M(q) blows up);
- kinematic conditioning: sigma_min/sigma_max of J = d(x, y)/d(q1, q2) from the forward
  kinematics. It goes to zero at type I ("serial") singularities, where link 1 and 3 or
  link 2 and 4 are collinear or the end effector sits on a motor axis (a direction of
  motion is lost; the plant's status does NOT flag these), and also at type II ones,
  where J blows up;
- the plant's status at rest (0 valid; otherwise cannot close / near closure singularity).

Writes singularity_map_joint.png (both conditionings over (q1, q2)),
singularity_map_workspace.png (the same over the end-effector positions),
singularity_map.csv (every grid point) and singularity_map.md (summary: the default
pose, the nearest invalid configuration, the worst conditioning in the valid region
that contains the default pose).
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
)
from cosim.analysis.study_output import (
    grid_study_main,
    output_folder,
    save_figure,
    write_csv,
    write_markdown_report,
)

__all__ = ["SingularityMap", "singularity_map", "summary_rows", "write_singularity_map", "main"]

NEAR_SINGULAR = 0.1  # inverse condition number counted as "close to singular" in the summary


@dataclass(frozen=True)
class SingularityMap:
    """Per-point measures on a :class:`JointGrid` (vectors of length n^2, q1 fastest)."""

    grid: JointGrid
    q: np.ndarray  # 2 x N (rad)
    xy: np.ndarray  # 2 x N end effector (m), NaN where the chain cannot close
    closes: np.ndarray  # bool
    discriminant: np.ndarray  # k / (L3 + L4)^4
    closure_condition: np.ndarray  # sigma_min / sigma_max of phi_p
    transmission_sine: np.ndarray  # |sin(theta4 - theta3)|
    kinematic_condition: np.ndarray  # sigma_min / sigma_max of d(x, y)/d(q1, q2)
    status: np.ndarray  # plant status at rest, 0 valid
    default_pose: tuple[float, float]
    status_messages: tuple[str, ...]
    l5: float  # base distance A-B (m): motor B sits at (l5, 0)

    @property
    def valid(self) -> np.ndarray:
        return self.status == 0


def _inverse_condition_2x2(m: np.ndarray) -> np.ndarray:
    """sigma_min / sigma_max of each 2x2 matrix in m (N x 2 x 2); NaN where not finite."""
    out = np.full(m.shape[0], np.nan)
    ok = np.all(np.isfinite(m.reshape(m.shape[0], -1)), axis=1)
    s = np.linalg.svd(m[ok], compute_uv=False)
    with np.errstate(invalid="ignore", divide="ignore"):
        out[ok] = s[:, 1] / s[:, 0]
    return out


def singularity_map(n: int = 181, params=None) -> SingularityMap:
    """Evaluate the map on an n x n grid over [-pi, pi)^2."""
    plant, fns, p = plant_and_parameters(params)
    grid = JointGrid(n)
    q = grid.points()
    N = q.shape[1]
    qs = ca.SX.sym("q", 2)
    fk = fns.forward_kinematics(qs, p)
    jac = ca.Function("jk", [qs], [fk, ca.reshape(ca.jacobian(fk, qs), 4, 1)])
    xy, jflat = (np.asarray(v) for v in jac.map(N)(q))
    measures = np.asarray(fns.closure_conditioning.map(N)(q, ca.repmat(ca.DM(p), 1, N)))
    closes = measures[2] >= 0
    xy = np.where(closes, xy, np.nan)
    jk = jflat.T.reshape(N, 2, 2, order="F")
    kin = np.where(closes, _inverse_condition_2x2(jk), np.nan)
    return SingularityMap(
        grid=grid,
        q=q,
        xy=xy,
        closes=closes,
        discriminant=measures[2],
        closure_condition=np.where(closes, measures[0], np.nan),
        transmission_sine=np.where(closes, measures[1], np.nan),
        kinematic_condition=kin,
        status=grid_validity(plant, p, q),
        default_pose=default_pose(plant, p),
        status_messages=plant.status_messages,
        l5=p[plant.names("parameters").index("L5")],
    )


def _region_of(smap: SingularityMap, pose) -> np.ndarray:
    """Mask of the valid grid cells 4-connected to the cell nearest ``pose``."""
    from scipy import ndimage

    img = smap.grid.image(smap.valid)
    labels, _ = ndimage.label(img)
    i = int(np.argmin(np.abs(smap.grid.q2 - pose[1])))
    j = int(np.argmin(np.abs(smap.grid.q1 - pose[0])))
    if labels[i, j] == 0:
        return np.zeros(smap.q.shape[1], bool)
    return (labels == labels[i, j]).ravel()


def summary_rows(smap: SingularityMap) -> list[tuple[str, str]]:
    """(quantity, value) rows of the markdown summary."""
    N = smap.q.shape[1]
    rows = [
        ("grid", f"{smap.grid.n} x {smap.grid.n} over q1, q2 in [-pi, pi] rad"),
        ("chain closes", f"{np.mean(smap.closes):.1%} of the grid"),
        ("valid at rest (status 0)", f"{np.mean(smap.valid):.1%} of the grid"),
    ]
    for code in sorted(set(smap.status) - {0}):
        rows.append((f"status {code}", f"{np.sum(smap.status == code)} points "
                     f"({np.mean(smap.status == code):.2%}): "
                     f"{smap.status_messages[code - 1]}"))
    q0 = np.array(smap.default_pose)
    dist = np.hypot(smap.q[0] - q0[0], smap.q[1] - q0[1])
    k0 = int(np.argmin(dist))
    rows.append(("default pose (q1_0, q2_0)", f"({q0[0]:.4g}, {q0[1]:.4g}) rad; nearest grid point "
                 f"closure cond {smap.closure_condition[k0]:.3g}, kinematic cond "
                 f"{smap.kinematic_condition[k0]:.3g}"))
    invalid = np.flatnonzero(~smap.valid)
    if invalid.size:
        k = invalid[np.argmin(dist[invalid])]
        rows.append(("nearest invalid configuration", f"q = ({smap.q[0, k]:.4g}, {smap.q[1, k]:.4g}) "
                     f"rad, {dist[k]:.3g} rad from the default pose: "
                     f"{smap.status_messages[smap.status[k] - 1]}"))
    for label, values in (("closure", smap.closure_condition),
                          ("kinematic", smap.kinematic_condition)):
        low = np.flatnonzero(smap.valid & (values < NEAR_SINGULAR))
        if low.size:
            k = low[np.argmin(dist[low])]
            rows.append((f"nearest valid point with {label} cond < {NEAR_SINGULAR}",
                         f"q = ({smap.q[0, k]:.4g}, {smap.q[1, k]:.4g}) rad, {dist[k]:.3g} rad "
                         f"from the default pose, cond {values[k]:.3g}, end effector "
                         f"({smap.xy[0, k]:.4g}, {smap.xy[1, k]:.4g}) m"))
    region = _region_of(smap, q0)
    rows.append(("valid region around the default pose", f"{region.sum()} of {N} grid points"))
    for label, values in (("closure", smap.closure_condition), ("kinematic", smap.kinematic_condition)):
        vals = np.where(region, values, np.inf)
        if region.any() and np.isfinite(vals).any():
            k = int(np.argmin(vals))
            rows.append((f"worst {label} conditioning in that region",
                         f"{vals[k]:.3g} at q = ({smap.q[0, k]:.4g}, {smap.q[1, k]:.4g}) rad, "
                         f"end effector ({smap.xy[0, k]:.4g}, {smap.xy[1, k]:.4g}) m"))
    return rows


def _plot(smap: SingularityMap, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    g = smap.grid
    extent = (g.q1[0], g.q1[-1], g.q2[0], g.q2[-1])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    for ax, values, title in (
        (axes[0], smap.closure_condition, "closure (type II): sigma_min/sigma_max of phi_p"),
        (axes[1], smap.kinematic_condition, "kinematic (type I): sigma_min/sigma_max of J"),
    ):
        ax.set_facecolor("0.75")  # grey: the chain cannot close
        img = np.clip(g.image(values), 1e-4, 1.0)
        im = ax.imshow(img, origin="lower", extent=extent, norm=LogNorm(1e-4, 1), cmap="viridis",
                       aspect="equal", interpolation="nearest")
        ax.contour(g.q1, g.q2, g.image(smap.valid.astype(float)), levels=[0.5], colors="w",
                   linewidths=0.8)
        ax.plot(*smap.default_pose, "r*", ms=10, label="default pose")
        ax.set(xlabel="q1 (rad)", ylabel="q2 (rad)", title=title)
        fig.colorbar(im, ax=ax, shrink=0.85)
    axes[0].legend(loc="lower left", fontsize=8)
    fig.suptitle("five-bar singularity map (grey: cannot close; white line: status-0 boundary)")
    joint = out / "singularity_map_joint.png"
    save_figure(fig, joint)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    ok = smap.closes
    for ax, values, title in (
        (axes[0], smap.closure_condition, "closure conditioning"),
        (axes[1], smap.kinematic_condition, "kinematic conditioning"),
    ):
        sc = ax.scatter(smap.xy[0, ok], smap.xy[1, ok], c=np.clip(values[ok], 1e-4, 1), s=2,
                        norm=LogNorm(1e-4, 1), cmap="viridis")
        ax.plot([0, smap.l5], [0, 0], "ks", ms=6)
        ax.set(xlabel="x (m)", ylabel="y (m)", title=title, aspect="equal")
        fig.colorbar(sc, ax=ax, shrink=0.85)
    fig.suptitle("end-effector positions of all closing grid points (squares: motors A, B)")
    work = out / "singularity_map_workspace.png"
    save_figure(fig, work)
    plt.close(fig)
    return [joint, work]


def write_singularity_map(out: Path, n: int = 181, params=None) -> list[Path]:
    """Run the study and write its figures and tables into ``out``; returns the paths."""
    out = output_folder(out)
    smap = singularity_map(n, params)
    files = _plot(smap, out)
    csv_path = out / "singularity_map.csv"
    header = ["q1", "q2", "x", "y", "closes", "discriminant", "closure_condition",
              "transmission_sine", "kinematic_condition", "status"]
    rows = zip(smap.q[0], smap.q[1], smap.xy[0], smap.xy[1], smap.closes.astype(int),
               smap.discriminant, smap.closure_condition, smap.transmission_sine,
               smap.kinematic_condition, smap.status)
    write_csv(csv_path, header, ([float(r[0]), float(r[1]), float(r[2]), float(r[3]), int(r[4]),
                                  float(r[5]), float(r[6]), float(r[7]), float(r[8]), int(r[9])]
                                 for r in rows))
    md = out / "singularity_map.md"
    write_markdown_report(md, "Five-bar singularity map", ["quantity", "value"], summary_rows(smap))
    return files + [csv_path, md]


def main(argv=None) -> int:
    return grid_study_main("singularity_map", "Singularity map of the five-bar plant", 181,
                           write_singularity_map, argv)


if __name__ == "__main__":
    sys.exit(main())
