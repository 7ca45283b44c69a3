"""Open-loop simulation of the plant under constant torques, and its plot (the CLI demo).

Runs the plant's own discrete step (the one the FMU uses) at a fixed step, checks the
status after every step and refuses, with the time and the numbers, a run that leaves
the valid workspace.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim.component import substep_count

from .model import model
from .plant import MAX_STEP
from .parameters import FiveBarParameters
from .validity import ConfigurationError, Tolerances, check_configuration, diagnose, margins

__all__ = ["OpenLoopRun", "simulate_open_loop", "plot_run", "holding_torques"]


@dataclass(frozen=True)
class OpenLoopRun:
    """Sampled trajectory: t (s), states (n, 4), end effector (n, 2), passive angles (n, 2)."""

    params: FiveBarParameters
    torque: tuple[float, float, float, float]
    t: np.ndarray
    states: np.ndarray
    end_effector: np.ndarray
    passive: np.ndarray


def holding_torques(params: FiveBarParameters) -> tuple[float, float]:
    """Motor torques (N.m) that hold the initial pose (q1_0, q2_0) at rest: g(q0)."""
    tol = Tolerances()
    pv = params.vector()
    x0 = np.array([params.q1_0, params.q2_0, 0.0, 0.0])
    check_configuration(x0, pv, tol, what="initial pose")
    g0 = np.array(model(tolerances=tol).gravity(x0[:2], pv)).ravel()
    return float(g0[0]), float(g0[1])


def simulate_open_loop(
    params: FiveBarParameters,
    torque: tuple[float, float, float, float],
    duration: float,
    step: float = 1e-3,
) -> OpenLoopRun:
    """Simulate ``duration`` s at step ``step`` s with u = ``torque`` (tau1, tau2, tau_d1, tau_d2)."""
    if not (np.isfinite(duration) and duration > 0):
        raise ConfigurationError(f"simulation time must be > 0 s, got {duration!r}")
    if not (np.isfinite(step) and 0 < step <= duration):
        raise ConfigurationError(f"step must be in (0, time] s, got {step!r}")
    tol = Tolerances()
    fns = model(tolerances=tol)
    pv = params.vector()
    x = np.array([params.q1_0, params.q2_0, params.dq1_0, params.dq2_0], dtype=float)
    check_configuration(x, pv, tol, what="initial pose")
    n = int(round(duration / step))
    states = np.empty((n + 1, 4))
    states[0] = x
    u = [float(v) for v in torque]
    # the step is RK4 with internal substeps sized for h <= MAX_STEP: split longer steps
    sub = substep_count(step, MAX_STEP)
    for k in range(n):
        x_next = x
        for _ in range(sub):
            x_next = np.array(fns.step(x_next, u, pv, step / sub)).ravel()
        if int(fns.status(x_next, pv)) != 0:
            last = margins(x, pv)
            raise ConfigurationError(
                f"five-bar simulation refused at t = {(k + 1) * step:.6g} s: {diagnose(x_next, pv, tol)}; "
                f"last valid state at t = {k * step:.6g} s had sigma_min/sigma_max = "
                f"{last['closure_inverse_condition']:.3g}, |P2 - P1| = {last['tip_distance']:.6g} m"
            )
        x = x_next
        states[k + 1] = x
    qs = states[:, :2].T
    xy = np.array(fns.forward_kinematics.map(n + 1)(qs, pv)).T
    qp = np.array(fns.closure.map(n + 1)(qs, pv)).T
    return OpenLoopRun(params, tuple(u), np.arange(n + 1) * step, states, xy, qp)


def plot_run(run: OpenLoopRun, path: Path) -> Path:
    """Write a PNG: q1..q4 against time, and the end-effector path with the final pose."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = run.params
    fig, (ax_q, ax_xy) = plt.subplots(1, 2, figsize=(11, 4.5))
    for i, name in enumerate(("q1", "q2")):
        ax_q.plot(run.t, run.states[:, i], label=name)
    for i, name in enumerate(("q3", "q4")):
        ax_q.plot(run.t, run.passive[:, i], "--", label=name)
    ax_q.set_xlabel("t (s)")
    ax_q.set_ylabel("angle (rad)")
    ax_q.set_title(f"joint angles, tau = ({run.torque[0]:g}, {run.torque[1]:g}) N.m")
    ax_q.legend()
    ax_q.grid(True)
    ax_xy.plot(run.end_effector[:, 0], run.end_effector[:, 1], label="end effector path")
    q1, q2 = run.states[-1, :2]
    tip1 = (p.L1 * np.cos(q1), p.L1 * np.sin(q1))
    tip2 = (p.L5 + p.L2 * np.cos(q2), p.L2 * np.sin(q2))
    ex, ey = run.end_effector[-1]
    ax_xy.plot([0, tip1[0], ex, tip2[0], p.L5], [0, tip1[1], ey, tip2[1], 0], "k-o", ms=3,
               label="final pose")
    ax_xy.set_aspect("equal")
    ax_xy.set_xlabel("x (m)")
    ax_xy.set_ylabel("y (m)")
    ax_xy.set_title(f"assembly mode {p.mode:+d}, delta = ({p.delta1:g}, {p.delta2:g}, {p.delta3:g}, {p.delta4:g}) rad")
    ax_xy.legend()
    ax_xy.grid(True)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
