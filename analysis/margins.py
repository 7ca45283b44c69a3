"""Stability margins of the linearised plant closed by each controller's linear part.

    python -m cosim.analysis.margins --out DIR [--q Q1 Q2] [--h 0.001] [--param NAME=VALUE ...]

Each controller (cmac_sd, cmac_smc, rbf, pd) is linearised at its initial state
(parameters at their defaults: initial weights w0 = 0, so the network contributes no
gain) and at zero tracking error: its linear part is the static gain
tau = -K [q; dq] + (reference terms), K = -d tau / d(q, dq) from the exact CasADi
Jacobian of its output. For cmac_sd that is the robust term's gain on d_s,
((1 + Delta^T Delta) zeta^2 + 1) / (2 zeta^2) * Y * (edot + lambda e); for rbf Kv s; for
pd Kp, Kd; for cmac_smc it is ZERO: K sign(s) is a relay (CasADi's derivative of sign is
0), so no linear margin exists and the table says so. The adaptive state is frozen.

The plant is linearised at the gravity-holding equilibrium at the pose (default: its
initial pose). Loops are broken one at a time at a plant input (the other loop closed):
gain margins at the phase crossovers (the lower one, below 1, exists because the open
loop is unstable), phase margin at the gain crossover, and min |1 + L(jw)|. Three
models: continuous; sampled (zero-order hold, period h, controller on the current
sample); sampled with a one-step delay (what a Jacobi master adds).

Writes margins.csv, margins.md, and margins_nyquist.png.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.linalg import expm

from cosim.analysis.plant_grid import (
    default_pose,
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

__all__ = [
    "CONTROLLERS",
    "FEEDBACK_SIGNALS",
    "LoopMargins",
    "controller_gain",
    "plant_matrices",
    "loop_margins",
    "closed_loop_poles",
    "margins_table",
    "write_margins",
    "main",
]

CONTROLLERS: tuple[str, ...] = ("cmac_sd", "cmac_smc", "rbf", "pd")
FEEDBACK_SIGNALS: tuple[str, ...] = ("q1", "q2", "dq1", "dq2")  # plant outputs = controller inputs
TORQUES: tuple[str, ...] = ("tau1", "tau2")
MODELS: tuple[str, ...] = ("continuous", "sampled", "sampled+delay")


def controller_gain(name: str, pose) -> np.ndarray:
    """K (2 x 4) with tau = -K [q1, q2, dq1, dq2] near zero error, at the initial state."""
    from cosim.components import load

    c = load(name)
    p = c.default_parameters()
    x0 = np.asarray(c.initial_state(p)).ravel()
    inputs = c.names("inputs")
    u0 = np.zeros(c.nu)
    for k, v in enumerate(pose):  # measured = reference = pose, velocities zero
        u0[inputs.index(f"q{k + 1}")] = v
        u0[inputs.index(f"q{k + 1}_ref")] = v
    t = ca.MX.sym("t")
    x = ca.MX.sym("x", c.nx)
    u = ca.MX.sym("u", c.nu)
    pp = ca.MX.sym("p", c.np)
    y = c.output(t, x, u, pp)
    D = np.array(ca.Function("D", [t, x, u, pp], [ca.jacobian(y, u)])(0.0, x0, u0, p))
    rows = [c.names("outputs").index(n) for n in TORQUES]
    cols = [inputs.index(n) for n in FEEDBACK_SIGNALS]
    return -D[np.ix_(rows, cols)]


def plant_matrices(pose, params=None):
    """(A, B, C) of the plant at the gravity-holding equilibrium at ``pose``: inputs
    tau1, tau2; outputs q1, q2, dq1, dq2."""
    plant, _, p = plant_and_parameters(params)
    point = rest_point(OperatingPointSolver(plant), pose, p)
    m = Linearizer(plant).matrices(point)
    iu = [plant.names("inputs").index(n) for n in TORQUES]
    iy = [plant.names("outputs").index(n) for n in FEEDBACK_SIGNALS]
    return m.A, m.B[:, iu], m.C[iy], point


def _discretise(A, B, h):
    n, m = B.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n], aug[:n, n:] = A, B
    e = expm(aug * h)
    return e[:n, :n], e[:n, n:]


def _loop(A, B, C, K, j, model, h):
    """(a, b, c, discrete) of the loop broken at plant input j (negative feedback)."""
    others = [i for i in range(B.shape[1]) if i != j]
    if model == "continuous":
        a = A - B[:, others] @ K[others] @ C
        return a, B[:, j], K[j] @ C, False
    Ad, Bd = _discretise(A, B, h)
    if model == "sampled":
        return Ad - Bd[:, others] @ K[others] @ C, Bd[:, j], K[j] @ C, True
    n, m = Bd.shape  # one-step delay on every torque: states [x; u_held]
    a = np.zeros((n + m, n + m))
    a[:n, :n], a[:n, n:] = Ad, Bd
    a[n + np.array(others, int), :n] = -(K[others] @ C)
    b = np.zeros(n + m)
    b[n + j] = 1.0
    c = np.concatenate([K[j] @ C, np.zeros(m)])
    return a, b, c, True


def closed_loop_poles(A, B, C, K, model, h):
    """Closed-loop eigenvalues: s-plane (continuous) or z-plane (sampled)."""
    if model == "continuous":
        return np.linalg.eigvals(A - B @ K @ C)
    Ad, Bd = _discretise(A, B, h)
    if model == "sampled":
        return np.linalg.eigvals(Ad - Bd @ K @ C)
    n, m = Bd.shape
    a = np.zeros((n + m, n + m))
    a[:n, :n], a[:n, n:], a[n:, :n] = Ad, Bd, -(K @ C)
    return np.linalg.eigvals(a)


@dataclass(frozen=True)
class LoopMargins:
    """Margins of one broken loop. Gains as factors (upper > 1, lower < 1), phase in deg."""

    upper_gain: float  # inf: no phase crossover above
    lower_gain: float  # 0: none below
    phase_margin: float  # deg; nan: no gain crossover
    gain_crossover: float  # rad/s
    min_return_difference: float  # min |1 + L(jw)|

    def as_row(self) -> list[float]:
        return [_db(self.upper_gain), _db(self.lower_gain), self.phase_margin,
                self.gain_crossover, self.min_return_difference]


def _db(g: float) -> float:
    if g == 0:
        return -math.inf
    return 20 * math.log10(g) if math.isfinite(g) else math.inf


def loop_margins(a, b, c, discrete: bool, h: float, omega=None) -> LoopMargins:
    """Margins from L(jw) = c (jw I - a)^-1 b (or z = exp(jwh)) on a dense frequency grid."""
    if not np.any(c):
        return LoopMargins(math.inf, 0.0, math.nan, math.nan, 1.0)
    top = math.pi / h if discrete else 1e6
    omega = np.logspace(-4, math.log10(top) - 1e-9, 6000) if omega is None else omega
    s = np.exp(1j * omega * h) if discrete else 1j * omega
    n = a.shape[0]
    L = np.array([c @ np.linalg.solve(sk * np.eye(n) - a, b) for sk in s])
    mag, phase = np.abs(L), np.unwrap(np.angle(L))
    upper, lower = math.inf, 0.0
    # at w = 0 (and at the Nyquist frequency when sampled) L is real: a negative value
    # is a phase crossover there (at w = 0: an unstable gravity mode against the P gain)
    ends = [1.0, -1.0] if discrete else [0.0]  # z = 1 and z = -1 (Nyquist), or s = 0
    for s0 in ends:
        try:
            L0 = complex(c @ np.linalg.solve(s0 * np.eye(n) - a, b))
        except np.linalg.LinAlgError:
            continue
        if L0.real < 0 and abs(L0.imag) <= 1e-9 * abs(L0):
            g = 1.0 / abs(L0)
            upper, lower = (min(upper, g), lower) if g > 1 else (upper, max(lower, g))
    # phase crossovers: phase = -180 deg (mod 360)
    shifted = (phase + np.pi) / (2 * np.pi)
    for k in np.flatnonzero(np.floor(shifted[:-1]) != np.floor(shifted[1:])):
        frac = (np.ceil(min(shifted[k], shifted[k + 1])) - shifted[k]) / (shifted[k + 1] - shifted[k])
        g = 1.0 / np.exp(np.log(mag[k]) + frac * (np.log(mag[k + 1]) - np.log(mag[k])))
        if g > 1:
            upper = min(upper, g)
        else:
            lower = max(lower, g)
    pm, wc = math.nan, math.nan
    cross = np.flatnonzero((mag[:-1] - 1) * (mag[1:] - 1) < 0)
    for k in cross:
        frac = -np.log(mag[k]) / (np.log(mag[k + 1]) - np.log(mag[k]))
        ph = phase[k] + frac * (phase[k + 1] - phase[k])
        margin = (math.degrees(ph) + 180.0 + 180.0) % 360.0 - 180.0
        if math.isnan(pm) or abs(margin) < abs(pm):
            pm, wc = margin, float(omega[k] * (omega[k + 1] / omega[k]) ** frac)
    return LoopMargins(float(upper), float(lower), pm, wc, float(np.min(np.abs(1 + L))))


def margins_table(pose=None, h: float = 1e-3, params=None):
    """(header, rows, gains, plant point) of the study."""
    A, B, C, point = plant_matrices(pose or (0, 0), params) if pose else (None,) * 4
    if pose is None:
        plant, _, p = plant_and_parameters(params)
        pose = default_pose(plant, p)
        A, B, C, point = plant_matrices(pose, params)
    header = ["controller", "Kp_equiv", "Kd_equiv", "model", "loop", "upper_gm_db",
              "lower_gm_db", "phase_margin_deg", "gain_crossover_rad_s", "min_1_plus_L",
              "closed_loop_stable", "worst_pole"]
    rows, gains = [], {}
    for name in CONTROLLERS:
        K = controller_gain(name, pose)
        gains[name] = K
        for model in MODELS:
            poles = closed_loop_poles(A, B, C, K, model, h)
            if model == "continuous":
                stable, worst = bool(np.all(poles.real < 0)), float(poles.real.max())
            else:
                stable, worst = bool(np.all(np.abs(poles) < 1)), float(np.abs(poles).max())
            for j, tau in enumerate(TORQUES):
                a, b, c, discrete = _loop(A, B, C, K, j, model, h)
                lm = loop_margins(a, b, c, discrete, h)
                rows.append([name, float(K[j, j]), float(K[j, 2 + j]), model, tau, *lm.as_row(),
                             stable, worst])
    return header, rows, gains, pose


def _nyquist(pose, gains, h, params, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    A, B, C, _ = plant_matrices(pose, params)
    fig, ax = plt.subplots(figsize=(6.5, 5.5), constrained_layout=True)
    omega = np.logspace(-3, math.log10(math.pi / h) - 1e-9, 3000)
    for name, K in gains.items():
        if not np.any(K):
            continue
        a, b, c, _ = _loop(A, B, C, K, 0, "sampled", h)
        z = np.exp(1j * omega * h)
        L = np.array([c @ np.linalg.solve(zk * np.eye(a.shape[0]) - a, b) for zk in z])
        ax.plot(L.real, L.imag, label=f"{name} (loop tau1, sampled h = {h:g} s)")
    ax.plot([-1], [0], "r+", ms=12)
    ax.set(xlim=(-3, 1), ylim=(-3, 1), xlabel="Re L", ylabel="Im L", aspect="equal",
           title=f"Nyquist, plant at q = ({pose[0]:g}, {pose[1]:g}) rad")
    ax.grid(lw=0.4)
    ax.legend(fontsize=8)
    save_figure(fig, path)
    plt.close(fig)


def write_margins(out: Path, pose=None, h: float = 1e-3, params=None) -> list[Path]:
    if not h > 0:
        raise StudyError(f"sample period --h must be positive, got {h!r}")
    out = output_folder(out)
    header, rows, gains, pose = margins_table(pose, h, params)
    csv_path = out / "margins.csv"
    write_csv(csv_path, header, rows)
    notes = [f"Plant at the gravity-holding equilibrium q = ({pose[0]:g}, {pose[1]:g}) rad; "
             f"sample period h = {h:g} s. Gains in N m/rad and N m s/rad.", ""]
    for name, K in gains.items():
        if not np.any(K):
            notes.append(f"- {name}: linear part is zero (switching term K sign(s) is a relay, "
                         "network weights start at 0): no linear margin; the loop is open, the "
                         "plant's unstable gravity poles remain.")
    md = out / "margins.md"
    write_markdown_report(md, "Stability margins, each controller's linear part at its initial state",
                          header, rows, preamble="\n".join(notes))
    png = out / "margins_nyquist.png"
    _nyquist(pose, gains, h, params, png)
    return [csv_path, md, png]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m cosim.analysis.margins",
                                     description="Stability margins of the linearised loops")
    parser.add_argument("--out", required=True)
    parser.add_argument("--q", nargs=2, type=float, metavar=("Q1", "Q2"), help="pose (rad)")
    parser.add_argument("--h", type=float, default=1e-3, help="sample period (s)")
    parser.add_argument("--param", nargs="+", metavar="NAME=VALUE")
    args = parser.parse_args(argv)
    return run_study("margins", lambda: write_margins(
        Path(args.out), tuple(args.q) if args.q else None, args.h,
        parse_assignments(args.param) or None))


if __name__ == "__main__":
    sys.exit(main())
