"""``cosim linearize``: linearise a component (default: the five-bar plant).

    cosim linearize [COMPONENT] [--q Q1 Q2] [--dq DQ1 DQ2] [--x NAME=VALUE ...]
                    [--u VALUE... | --u NAME=VALUE ...] [--hold NAME ...] [--step H]
                    [--param NAME=VALUE ...] [--option KEY=VALUE ...] [--t T] [--json FILE]

COMPONENT is a catalog name or your own ``module:function`` (``motor:component``, found
in the working directory). Without --q/--u the point is the component's initial state held by its leading inputs
(the plant: the pose q1_0, q2_0 at rest, motor torques holding it against gravity).
Prints A, B, C, D, the poles, and the controllability and observability ranks.

A discrete component (no derivative: the sampled blocks, a rate limiter) is linearised
as its one-step map x+ = step(x, u), y = the output after the step, over h = --step or
its sample period (one of them is required): a discrete-time system with dt = h, poles
in the z-plane with |z| and their continuous equivalent (cosim.linear.discrete).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from cosim.assignments import option_assignments, parse_assignments, parse_number
from cosim.errors import CosimError

__all__ = ["register", "LinearizeArgumentError"]


class LinearizeArgumentError(CosimError, ValueError):
    """A ``cosim linearize`` argument that cannot be used."""


def _states(component, args) -> dict[str, float] | None:
    states: dict[str, float] = {}
    names = component.names("states")
    for flag, prefix in (("q", "q"), ("dq", "dq")):
        values = getattr(args, flag)
        if values is None:
            continue
        for i, text in enumerate(values, start=1):
            name = f"{prefix}{i}"
            if name not in names:
                raise LinearizeArgumentError(
                    f"--{flag} gives {len(values)} values but component "
                    f"{component.name!r} has no state {name!r}; its states are: "
                    f"{', '.join(names)}"
                )
            states[name] = parse_number(text, f"--{flag} value {i}")
        wanted = [n for n in names if n.startswith(prefix) and n[len(prefix):].isdigit()]
        if len(values) != len(wanted):
            raise LinearizeArgumentError(
                f"--{flag} needs {len(wanted)} values ({', '.join(wanted)}), got {len(values)}"
            )
    states.update(parse_assignments(args.x, "--x"))
    return states or None


def _inputs(args):
    if not args.u:
        return None
    if all("=" in item for item in args.u):
        return parse_assignments(args.u, "--u")
    if any("=" in item for item in args.u):
        raise LinearizeArgumentError("--u takes either all input values or NAME=VALUE items")
    return [parse_number(v, f"--u value {i}") for i, v in enumerate(args.u, start=1)]


def run(args) -> int:
    from cosim.components import load
    from cosim.linear import linearize, operating_point
    from cosim.linear.report import report_dict, report_text
    from cosim.user_components import is_function_reference, load_function_component

    if is_function_reference(args.component):  # the user's own, found in the working directory
        component = load_function_component(args.component, Path.cwd(), **option_assignments(args.option))
    else:
        component = load(args.component, **option_assignments(args.option))
    if not component.is_continuous:
        return _discrete(component, args)
    if args.step is not None:
        raise LinearizeArgumentError(
            f"--step applies to discrete components; {component.name!r} is continuous"
        )
    point = operating_point(
        component,
        x=_states(component, args),
        u=_inputs(args),
        params=parse_assignments(args.param, "--param") or None,
        hold=args.hold,
        t=parse_number(args.t, "--t"),
    )
    sys = linearize(component, point)
    print(report_text(component, point, sys))
    _write_json(args.json, lambda: report_dict(component, point, sys))
    return 0


def _discrete(component, args) -> int:
    from cosim.linear import discrete_operating_point, linearize_discrete, step_of
    from cosim.linear.report import discrete_report_dict, discrete_report_text

    if args.hold is not None:
        raise LinearizeArgumentError(
            f"--hold applies to continuous components; {component.name!r} is discrete"
        )
    h = step_of(component, None if args.step is None else parse_number(args.step, "--step"))
    point = discrete_operating_point(
        component,
        h=h,
        x=_states(component, args),
        u=_inputs(args),
        params=parse_assignments(args.param, "--param") or None,
        t=parse_number(args.t, "--t"),
    )
    lin = linearize_discrete(component, point)
    print(discrete_report_text(component, point, lin))
    _write_json(args.json, lambda: discrete_report_dict(component, point, lin))
    return 0


def _write_json(name, build) -> None:
    if not name:
        return
    path = Path(name)
    try:
        path.write_text(json.dumps(build(), indent=2) + "\n")
    except OSError as exc:
        raise LinearizeArgumentError(f"{path}: cannot write JSON ({exc.strerror})") from None
    print(f"wrote {path}")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "linearize",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        help="linearise a component at an operating point (discrete: its one-step map)",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    p.add_argument("component", nargs="?", default="fivebar",
                   help="catalog name of a component (default: fivebar), or "
                        "module:function of your own (found in the working directory)")
    p.add_argument("--q", nargs="+", metavar="Q", help="joint angles q1 q2 ... (rad)")
    p.add_argument("--dq", nargs="+", metavar="DQ", help="joint velocities dq1 dq2 ... (rad/s)")
    p.add_argument("--x", nargs="+", metavar="NAME=VALUE", help="any state by name")
    p.add_argument("--u", nargs="+", metavar="U",
                   help="all inputs in order (nothing held), or NAME=VALUE for some")
    p.add_argument("--hold", nargs="*", metavar="NAME",
                   help="inputs solved to hold the state (default: the fewest leading inputs;"
                        " give --hold with no names to hold none)")
    p.add_argument("--param", nargs="+", metavar="NAME=VALUE", help="parameter overrides")
    p.add_argument("--option", nargs="+", metavar="KEY=VALUE", help="component build options")
    p.add_argument("--t", default="0", help="time of the operating point (s)")
    p.add_argument("--step", metavar="H",
                   help="discrete components: the step to linearise over (s; default: the "
                        "component's sample period, required without one)")
    p.add_argument("--json", metavar="FILE", help="also write the result as JSON")
    p.set_defaults(func=run)
