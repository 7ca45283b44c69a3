"""Arithmetic blocks: gain (vector), sum with signs, product with division. Stateless.

    gain      y_i = k_i u_i                        i = 1..n   (u -> y, k for n = 1)
    sum       y = s_1 u_1 + s_2 u_2 + ... + s_n u_n           s_i = +1 or -1 (option signs)
    product   y = u_1^e_1 u_2^e_2 ... u_n^e_n                 e_i = +1 (*) or -1 (/)

Evaluated left to right in that order (the same rounding everywhere). A divisor input
that is 0 is status 2 ("input uK divides and is 0"), checked at the start and after every
step: the run stops there with that line instead of recording an infinity.

Units: ``sum`` takes ``unit`` (every input and the output); ``gain`` takes
``input_unit`` and ``output_unit`` (a string, or one per channel), k_i in
output_i/input_i; ``product`` takes ``input_unit`` (a string, or one per input) and an
``output_unit`` that defaults to the product of the inputs' (V and A give "V.A"; give
"W" instead, and it must have the same dimension where :mod:`cosim.units` knows
both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from cosim.units import base_unit
from cosim.component import Component, Variable
from cosim.options import parse_options

from ..block import BlockOptionsError, Symbols, block, channel_names, derived_unit, option_error, unit_option

__all__ = ["GainOptions", "SumOptions", "ProductOptions", "gain", "summation", "product"]


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _operators(name: str, key: str, value, allowed: str) -> str:
    """``value`` ("+-+" or a list of one-character strings) as a string over ``allowed``."""
    if isinstance(value, (list, tuple)) and all(isinstance(c, str) for c in value):
        value = "".join(value)
    if not (isinstance(value, str) and value and set(value) <= set(allowed)):
        raise option_error(name, f"option '{key}' must be a non-empty string or list of "
                                 f"{' and '.join(repr(c) for c in allowed)}, got {value!r}")
    return value


@dataclass(frozen=True)
class GainOptions:
    """``n`` channels, or ``gains``: the default value of each channel's gain (n = its length);
    ``input_unit``, ``output_unit``: a unit string, or a list of one per channel."""

    n: int | None = None
    gains: tuple | None = None
    input_unit: str | tuple = ""
    output_unit: str | tuple = ""

    def __post_init__(self) -> None:
        if self.n is not None and not (_is_int(self.n) and self.n >= 1):
            raise option_error("gain", f"option 'n' must be a positive integer, got {self.n!r}")
        gains = self.gains
        if gains is None:
            gains = (1.0,) * (self.n or 1)
        elif not (isinstance(gains, (list, tuple)) and gains and all(_is_number(g) for g in gains)):
            raise option_error("gain", f"option 'gains' must be a non-empty list of finite numbers, got {gains!r}")
        if self.n is not None and self.n != len(gains):
            raise option_error("gain", f"option 'n' ({self.n}) differs from the {len(gains)} 'gains'")
        object.__setattr__(self, "gains", tuple(float(g) for g in gains))
        object.__setattr__(self, "n", len(gains))


@dataclass(frozen=True)
class SumOptions:
    """``signs``: one '+' or '-' per input, as a string ("+-+") or a list; ``unit`` of the
    inputs and the output."""

    signs: str | tuple = "++"
    unit: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "signs", _operators("sum", "signs", self.signs, "+-"))


@dataclass(frozen=True)
class ProductOptions:
    """``ops``: one '*' (multiply) or '/' (divide) per input, as Simulink's "*/";
    ``input_unit`` (a string, or one per input); ``output_unit`` (None: the inputs'
    product)."""

    ops: str | tuple = "**"
    input_unit: str | tuple = ""
    output_unit: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "ops", _operators("product", "ops", self.ops, "*/"))


def _inputs(units: tuple[str, ...], start: float = 0.0) -> tuple[Variable, ...]:
    return tuple(Variable(name, start, unit, f"input {i + 1}")
                 for i, (name, unit) in enumerate(zip(channel_names("u", len(units)), units)))


def gain(**options) -> Component:
    """``y_i = k_i u_i``; options: :class:`GainOptions`."""
    opts = parse_options(GainOptions, "gain", options, error=BlockOptionsError)
    n = opts.n
    ins = unit_option("gain", "input_unit", opts.input_unit, n)
    outs = unit_option("gain", "output_unit", opts.output_unit, n)
    parameters = tuple(Variable(name, g, derived_unit((o, 1), (i, -1)), f"gain of channel {c + 1}")
                       for c, (name, g, i, o) in enumerate(zip(channel_names("k", n), opts.gains, ins, outs)))
    s = Symbols.of(n, parameters)
    outputs = tuple(Variable(name, 0.0, o, f"output {c + 1}")
                    for c, (name, o) in enumerate(zip(channel_names("y", n), outs)))
    return block("gain", f"gain of {n} channel(s)", s, inputs=_inputs(ins), outputs=outputs,
                 parameters=parameters, y=[s.p[i] * s.u[i] for i in range(n)])


def summation(**options) -> Component:
    """``y = sum s_i u_i``; options: :class:`SumOptions` (catalog name ``sum``)."""
    opts = parse_options(SumOptions, "sum", options, error=BlockOptionsError)
    n = len(opts.signs)
    unit = unit_option("sum", "unit", opts.unit)
    s = Symbols.of(n, ())
    y = ca.SX(0)
    for i, sign in enumerate(opts.signs):
        y = y + s.u[i] if sign == "+" else y - s.u[i]
    return block("sum", f"sum with signs {opts.signs}", s, inputs=_inputs((unit,) * n),
                 outputs=(Variable("y", 0.0, unit, "signed sum of the inputs"),), parameters=(), y=[y])


def product(**options) -> Component:
    """``y = prod u_i^(+-1)``; options: :class:`ProductOptions`."""
    opts = parse_options(ProductOptions, "product", options, error=BlockOptionsError)
    n = len(opts.ops)
    ins = unit_option("product", "input_unit", opts.input_unit, n)
    out = derived_unit(*((u, 1 if op == "*" else -1) for u, op in zip(ins, opts.ops)))
    if opts.output_unit is not None:
        given = unit_option("product", "output_unit", opts.output_unit)
        if None not in (base_unit(given), base_unit(out)) and base_unit(given) != base_unit(out):
            raise option_error("product", f"option 'output_unit' {given!r} is not the unit of the "
                                          f"product of the inputs, {out!r}")
        out = given
    s = Symbols.of(n, ())
    y = ca.SX(1)
    for i, op in enumerate(opts.ops):
        y = y * s.u[i] if op == "*" else y / s.u[i]
    names = channel_names("u", n)
    rules = [(s.u[i] == 0, f"input {names[i]} divides and is 0") for i, op in enumerate(opts.ops) if op == "/"]
    # start values of 1: a divisor left unconnected does not fail at initialisation
    return block("product", f"product {opts.ops}", s, inputs=_inputs(ins, 1.0),
                 outputs=(Variable("y", 0.0, out, "product of the inputs"),), parameters=(), y=[y],
                 rules=rules)
