"""`cosim plant simulate`: run the five-bar plant open loop, print the final state, plot it.

    cosim plant simulate [--tau T1 T2] [--time 3] [--step 0.001] [--tau-d D1 D2]
                         [--param NAME=VALUE ...] [--out results/plant]

Without --tau the motors hold the initial pose against gravity (tau = g(q0)); the pose
is an unstable equilibrium of the damped plant, so it stays there only approximately.
Writes OUT/fivebar.png (q(t) and the end-effector path). Bad input, or a run that
leaves the valid workspace, is a one-line error.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cosim.assignments import parse_assignments

__all__ = ["register"]


def register(subparsers) -> None:
    plant = subparsers.add_parser("plant", help="the five-bar plant on its own")
    sub = plant.add_subparsers(dest="plant_command", metavar="ACTION")
    sim = sub.add_parser(
        "simulate",
        help="simulate the plant under constant torques; print the final state, write a PNG",
        description="Simulate the five-bar plant open loop under constant motor torques.",
    )
    sim.add_argument("--tau", nargs=2, type=float, metavar=("T1", "T2"), default=None,
                     help="motor torques at A and B, N.m (default: the torques g(q0) that "
                          "hold the initial pose against gravity)")
    sim.add_argument("--tau-d", nargs=2, type=float, metavar=("D1", "D2"), default=(0.0, 0.0),
                     help="disturbance torques at A and B, N.m (default 0 0)")
    sim.add_argument("--time", type=float, default=3.0, metavar="S", help="duration, s (default 3)")
    sim.add_argument("--step", type=float, default=1e-3, metavar="H",
                     help="output/communication step, s (default 0.001)")
    sim.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                     help="override a plant parameter (repeatable), e.g. --param delta1=1")
    sim.add_argument("--out", type=Path, default=Path("results/plant"), metavar="DIR",
                     help="output directory (default results/plant)")
    sim.set_defaults(func=_simulate)
    plant.set_defaults(func=lambda args: plant.print_help() or 2)


def _simulate(args: argparse.Namespace) -> int:
    from cosim.components.fivebar import FiveBarParameters
    from cosim.components.fivebar.demo import holding_torques, plot_run, simulate_open_loop

    overrides = parse_assignments(args.param, "--param")
    params = FiveBarParameters.from_mapping(overrides)
    tau = args.tau if args.tau is not None else holding_torques(params)
    torque = (tau[0], tau[1], args.tau_d[0], args.tau_d[1])
    run = simulate_open_loop(params, torque, args.time, args.step)
    png = plot_run(run, Path(args.out) / "fivebar.png")
    q1, q2, dq1, dq2 = run.states[-1]
    x, y = run.end_effector[-1]
    q3, q4 = run.passive[-1]
    print(f"five-bar plant, {args.time:g} s at step {args.step:g} s, "
          f"tau = ({tau[0]:.6g}, {tau[1]:.6g}) N.m{'' if args.tau is not None else ' (holding q0)'}, tau_d = ({args.tau_d[0]:g}, {args.tau_d[1]:g}) N.m")
    print(f"final state: q1 = {q1:.6f} rad, q2 = {q2:.6f} rad, dq1 = {dq1:.6f} rad/s, dq2 = {dq2:.6f} rad/s")
    print(f"passive: q3 = {q3:.6f} rad, q4 = {q4:.6f} rad; end effector: x = {x:.6f} m, y = {y:.6f} m")
    print(f"plot: {png}")
    return 0
