"""A linearisation as text for people and as a JSON-ready dict for scripts."""

from __future__ import annotations

import control
import numpy as np

from cosim.component import Component
from cosim.linear.discrete import DiscreteLinearisation, DiscretePoint, z_pole
from cosim.linear.operating_point import OperatingPoint
from cosim.linear.properties import properties

__all__ = ["report_dict", "report_text", "discrete_report_dict", "discrete_report_text"]


def _dict(component: Component, point, sys: control.StateSpace, extra: dict, dropped=None) -> dict:
    """The fields both reports share; ``extra`` goes after the component's name,
    ``dropped`` (a list) after the states."""
    out = {"component": component.name, **extra, "operating_point": point.as_dict(component),
           "states": list(sys.state_labels)}
    if dropped is not None:
        out["dropped_states"] = list(dropped)
    out.update(inputs=list(sys.input_labels), outputs=list(sys.output_labels))
    for name in "ABCD":
        out[name] = np.asarray(getattr(sys, name), float).tolist()
    out.update(properties(sys).as_dict())
    return out


def report_dict(component: Component, point: OperatingPoint, sys: control.StateSpace) -> dict:
    """Names, operating point, A B C D (nested lists), poles [re, im], ranks."""
    return _dict(component, point, sys, {})


def discrete_report_dict(component: Component, point: DiscretePoint, lin: DiscreteLinearisation) -> dict:
    """As :func:`report_dict` for the one-step map: ``dt``, z-plane poles with |z| and
    their continuous equivalents, the dropped states; ``stable``: every |z| < 1."""
    out = _dict(component, point, lin.sys, {"discrete": True, "dt": point.h}, lin.dropped)
    poles = properties(lin.sys).poles
    out["poles"] = [z_pole(p, point.h) for p in poles]
    out["stable"] = all(abs(p) < 1 for p in poles)
    return out


def _matrix(m: np.ndarray, rows: list[str], cols: list[str]) -> list[str]:
    if m.size == 0:
        return ["  (empty)"]
    width = max(12, max(len(c) for c in cols) + 2)
    lead = max(len(r) for r in rows) + 2
    lines = [" " * lead + "".join(c.rjust(width) for c in cols)]
    for r, row in zip(rows, m):
        lines.append(r.rjust(lead) + "".join(f"{v:{width}.5g}" for v in row))
    return lines


def _pairs(names, values, marked=()) -> str:
    return "  ".join(f"{n}={v:.6g}" + ("*" if n in marked else "") for n, v in zip(names, values))


def _text(lines: list[str], sys: control.StateSpace, next_rows: list[str], next_name: str, poles_title: str,
          pole_line) -> str:
    """``lines`` then A, B, C, D (rows ``next_rows`` for A and B, named ``next_name``),
    the poles (``pole_line(p)`` each) and the two ranks."""
    props = properties(sys)
    xs, us, ys = list(sys.state_labels), list(sys.input_labels), list(sys.output_labels)
    for name, rows, cols in (("A", next_rows, xs), ("B", next_rows, us), ("C", ys, xs), ("D", ys, us)):
        lines.append(f"{name} = d {next_name if name in 'AB' else 'output'}"
                     f" / d {'state' if name in 'AC' else 'input'}:")
        lines += _matrix(np.asarray(getattr(sys, name), float), rows, cols)
    lines.append(poles_title)
    lines += [pole_line(p) for p in props.poles]
    lines.append(f"controllability rank: {props.controllability_rank} of {props.n_states}")
    lines.append(f"observability rank:   {props.observability_rank} of {props.n_states}")
    return "\n".join(lines)


def report_text(component: Component, point: OperatingPoint, sys: control.StateSpace) -> str:
    """A, B, C, D with row and column names, the poles and the two ranks."""
    xs, us = list(sys.state_labels), list(sys.input_labels)
    lines = [f"{component.name} linearised at t = {point.t:g} s"]
    lines.append("  states: " + _pairs(xs, point.x))
    lines.append("  inputs: " + _pairs(us, point.u, point.held)
                 + ("   (* solved to hold the state)" if point.held else ""))
    if point.is_equilibrium():
        lines.append("  equilibrium: yes (derivative zero)")
    else:
        lines.append("  equilibrium: NO, derivative " + _pairs([f"d{n}" for n in xs], point.xdot))

    def pole(p):
        kind = "stable" if p.real < 0 else ("UNSTABLE" if p.real > 0 else "marginal")
        return f"  {p.real:14.6g} {p.imag:+14.6g}j   {kind}"

    return _text(lines, sys, [f"der({n})" for n in xs], "derivative", "poles (1/s):", pole)


def discrete_report_text(component: Component, point: DiscretePoint, lin: DiscreteLinearisation) -> str:
    """A, B, C, D of the one-step map, the z-plane poles and the two ranks."""
    sys = lin.sys
    lines = [f"{component.name} linearised over one step of h = {point.h:g} s from t = {point.t:g} s "
             "(x+ = step(x, u), y = output after the step)"]
    lines.append("  states: " + _pairs(component.names("states"), point.x))
    lines.append("  inputs: " + _pairs(list(sys.input_labels), point.u))
    if lin.dropped:
        lines.append("  dropped (reach no output): " + ", ".join(lin.dropped))

    def pole(p):
        q = z_pole(p, point.h)
        kind = "stable" if abs(p) < 1 else ("UNSTABLE" if abs(p) > 1 else "marginal")
        if q["s"] is None:
            equivalent = "z = 0: a pure delay"
        else:
            equivalent = f"s = {q['s'][0]:.6g} {q['s'][1]:+.6g}j 1/s, wn = {q['natural_frequency']:.6g} rad/s"
        return f"  {p.real:14.6g} {p.imag:+14.6g}j   |z| = {abs(p):.6g}   {kind}   {equivalent}"

    return _text(lines, sys, [f"{n}+" for n in sys.state_labels], "next state", "poles (z-plane, dt = h):", pole)
