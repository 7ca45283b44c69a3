"""The scaffold of the block library's small components (sources, arithmetic, nonlinear).

A block is a :class:`~cosim.component.Component` built from CasADi expressions of the
symbols in :class:`Symbols`. A block without state is declared continuous with zero
states (``derivative`` of length 0): it is algebraic, valid in Model Exchange as in
Co-Simulation, and ``cosim linearize`` gives its D (and its output at the point). A block
with state (the rate limiter) passes its own ``x0`` and ``x_next`` and stays discrete.
Signal names follow one rule across the library: one channel ``u`` -> ``y``, n channels
``u1..un`` -> ``y1..yn`` (:func:`channel_names`).

Units follow one rule across the library (:func:`unit_option`, :func:`derived_unit`):
option ``unit`` where input and output share a unit (sources: the output), options
``input_unit`` / ``output_unit`` where they differ (a string, or one per channel);
a parameter's unit is derived from the signals' (a saturation limit in the signal's
unit, a rate in unit/s, a gain in output/input), never written by hand.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from cosim.units import UnitError, unit_factors, unit_string
from cosim.component import Component, Variable, all_finite
from cosim.options import OptionsError

__all__ = ["BlockOptionsError", "Symbols", "channel_names", "block", "option_error", "unit_option",
           "derived_unit"]


class BlockOptionsError(OptionsError):
    """An unknown or invalid option of a block of the library (the message names it)."""


def option_error(name: str, message: str) -> BlockOptionsError:
    """The one-line error of block ``name``'s option (to raise)."""
    return BlockOptionsError(f"component {name!r}: {message}")


def unit_option(name: str, key: str, value, n: int | None = None, *,
                error: type[OptionsError] = BlockOptionsError):
    """Option ``key`` of block ``name``, checked as a unit string (:mod:`cosim.units`).

    ``n`` None: one string. ``n`` channels: a string for all of them or a list of ``n``,
    returned as a tuple of ``n``. ``error``: the block's own OptionsError class."""
    values = value if n is not None and isinstance(value, (list, tuple)) else None
    if values is not None and len(values) != n:
        raise error(f"component {name!r}: option {key!r} has {len(values)} units for {n} channels")
    try:
        for v in (value,) if values is None else values:
            unit_factors(v)
    except UnitError as e:
        raise error(f"component {name!r}: option {key!r}: {e}") from None
    if n is None:
        return value
    return tuple(values) if values is not None else (value,) * n


def derived_unit(*terms: tuple[str, int]) -> str:
    """The unit of a product of powers ``(unit, exponent)``, simplified: a gain's
    ``derived_unit((output, 1), (input, -1))`` is "V/rad", a rate's ``((u, 1), ("s", -1))``
    "rad/s" ("1/s" for a unitless u), a PSD's ``((u, 2), ("s", 1))`` "rad2.s"."""
    total: dict[str, int] = {}
    for unit, exponent in terms:
        for symbol, e in unit_factors(unit).items():
            total[symbol] = total.get(symbol, 0) + e * exponent
    return unit_string({k: e for k, e in total.items() if e})


def channel_names(prefix: str, n: int) -> tuple[str, ...]:
    """``(prefix,)`` for one channel, else ``prefix1..prefixn``."""
    return (prefix,) if n == 1 else tuple(f"{prefix}{i + 1}" for i in range(n))


@dataclass(frozen=True)
class Symbols:
    """The symbols of one block: time, state, inputs, parameters (``P`` by name), step."""

    t: ca.SX
    x: ca.SX
    u: ca.SX
    p: ca.SX
    h: ca.SX
    P: dict

    @classmethod
    def of(cls, nu: int, parameters: tuple[Variable, ...], nx: int = 0) -> "Symbols":
        p = ca.SX.sym("p", len(parameters))
        return cls(ca.SX.sym("t"), ca.SX.sym("x", nx), ca.SX.sym("u", nu), p, ca.SX.sym("h"),
                   {v.name: p[i] for i, v in enumerate(parameters)})


def block(name: str, description: str, s: Symbols, *, inputs: tuple[Variable, ...],
          outputs: tuple[Variable, ...], parameters: tuple[Variable, ...], y, rules=(),
          states: tuple[Variable, ...] = (), x0=None, x_next=None) -> Component:
    """The Component of block ``name`` with outputs ``y`` (a list or column of expressions).

    Status 1: a non-finite input; then one code per ``(bad, message)`` of ``rules``, the
    first that holds (``bad`` an expression of the parameters and inputs, e.g. lower >
    upper): checked when the unit initialises and after every step, so a rule on
    parameters alone refuses the run at its start."""
    y = ca.vertcat(*y) if isinstance(y, (list, tuple)) else y
    code = ca.SX(0)
    for k, (bad, _) in reversed(list(enumerate(rules, start=2))):
        code = ca.if_else(bad, k, code)
    code = ca.if_else(all_finite(s.u), code, 1)
    messages = (f"non-finite input of {name}",) + tuple(f"{name}: {m}" for _, m in rules)
    args = ["t", "x", "u", "p"]
    discrete = bool(states)
    if x0 is None:
        x0 = ca.SX(0, 1)
    if x_next is None:
        x_next = s.x
    derivative = None if discrete else ca.Function(
        f"{name}_derivative", [s.t, s.x, s.u, s.p], [ca.SX(0, 1)], args, ["xdot"])
    return Component(
        name=name,
        description=description,
        inputs=inputs,
        outputs=outputs,
        parameters=parameters,
        states=states,
        initial_state=ca.Function(f"{name}_initial_state", [s.p], [x0], ["p"], ["x0"]),
        step=ca.Function(f"{name}_step", [s.t, s.x, s.u, s.p, s.h], [x_next], args + ["h"], ["x_next"]),
        output=ca.Function(f"{name}_output", [s.t, s.x, s.u, s.p], [y], args, ["y"]),
        status=ca.Function(f"{name}_status", [s.t, s.x, s.u, s.p], [code], args, ["code"]),
        status_messages=messages,
        max_step=1.0,
        derivative=derivative,
    )
