"""Continuous linear blocks: ``transfer_function`` and ``state_space``.

    x' = A x + B u,    y = C x + D u,    x(t0) = x0 (parameters x0_1..x0_n)

``transfer_function``: ``num``/``den`` in descending powers of s (python-control's
``ct.tf(num, den)``), realised in controllable canonical form (states x1..xn, x1 the
highest derivative); proper only. ``state_space``: ``A``, ``B``, ``C``, ``D`` (lists of
rows) and ``x0``; inputs u1..um, outputs y1..yp (``u``/``y`` when single). Either block
takes ``system=`` a python-control ``TransferFunction``/``StateSpace`` instead.

``method: exact`` (default) advances each substep by the zero-order-hold solution
(:mod:`.zoh`, exact for inputs held over the step), ``method: rk4`` by one classic
Runge-Kutta step per substep of at most ``max_step``. The coefficients are options: they
fix the order, the realisation and the exact integrator's scaling; a zero of D is no
feedthrough (the output dependencies follow D's non-zeros).

Units: ``input_unit`` and ``output_unit`` (``state_space``: a string, or one per input /
output). The realisation's states and their initial values carry no unit: in canonical
form a state's unit depends on the coefficients' (a plant's own model names them).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from cosim.component import Component, Variable, all_finite
from cosim.options import parse_options

from ..block import unit_option
from .realisation import (LtiOptionsError, affine, fail, finite_number, siso_transfer_function,
                          state_space_matrices)
from .zoh import zoh_matrices

__all__ = ["METHODS", "TransferFunctionOptions", "StateSpaceOptions", "LtiOptionsError",
           "linear_block", "transfer_function", "state_space"]

METHODS = ("exact", "rk4")
#: default substep bound (s) per method: exact is exact for any h, rk4 needs small steps
_MAX_STEP = {"exact": 1.0, "rk4": 1e-3}


@dataclass(frozen=True)
class TransferFunctionOptions:
    """``num``, ``den`` (descending powers of s) or ``system`` (a python-control SISO
    transfer function); ``method`` (exact | rk4), ``max_step`` (s; default 1 for exact,
    1e-3 for rk4); ``input_unit``, ``output_unit``. Default: the first-order lag 1 / (s + 1)."""

    num: object = None
    den: object = None
    system: object = None
    method: str = "exact"
    max_step: object = None
    input_unit: str = ""
    output_unit: str = ""


@dataclass(frozen=True)
class StateSpaceOptions:
    """``A``, ``B``, ``C``, ``D`` (lists of rows), ``x0`` (initial state, the parameters'
    defaults) or ``system`` (a python-control object); ``method``, ``max_step`` as for
    :class:`TransferFunctionOptions`; ``input_unit``, ``output_unit``: a string, or one
    per input / output. Default: x' = -x + u, y = x."""

    A: object = None
    B: object = None
    C: object = None
    D: object = None
    x0: object = None
    system: object = None
    method: str = "exact"
    max_step: object = None
    input_unit: str | tuple = ""
    output_unit: str | tuple = ""


def _method(block: str, opts) -> tuple[str, float]:
    if opts.method not in METHODS:
        fail(block, f"option method must be one of {', '.join(METHODS)}, got {opts.method!r}")
    if opts.max_step is None:
        return opts.method, _MAX_STEP[opts.method]
    return opts.method, finite_number(block, "max_step", opts.max_step, positive=True)


def _signals(prefix: str, units: tuple[str, ...], what: str) -> tuple[Variable, ...]:
    if len(units) == 1:
        return (Variable(prefix, 0.0, units[0], f"{what}"),)
    return tuple(Variable(f"{prefix}{i + 1}", 0.0, u, f"{what} {i + 1}") for i, u in enumerate(units))


def _units(block: str, opts, m: int | None, q: int | None) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The checked input_unit and output_unit of ``opts``: m and q of them (None: one string)."""
    ins = unit_option(block, "input_unit", opts.input_unit, m, error=LtiOptionsError)
    outs = unit_option(block, "output_unit", opts.output_unit, q, error=LtiOptionsError)
    return (ins,) if m is None else ins, (outs,) if q is None else outs


def linear_block(name: str, description: str, A, B, C, D, x0, method: str, max_step: float,
                 units: tuple[tuple[str, ...], tuple[str, ...]] | None = None) -> Component:
    """The Component of x' = A x + B u, y = C x + D u (numpy matrices, checked shapes);
    ``units``: (one per input, one per output), None for none."""
    n, m, q = A.shape[0], B.shape[1], C.shape[0]
    in_units, out_units = units or (("",) * m, ("",) * q)
    states = tuple(Variable(f"x{i + 1}", 0.0, "", f"state {i + 1} of the realisation") for i in range(n))
    params = tuple(Variable(f"x0_{i + 1}", float(x0[i]), "", f"initial value of x{i + 1}") for i in range(n))
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", n), ca.SX.sym("u", m), ca.SX.sym("p", n)
    xdot = affine(A, x) + affine(B, u) if n else ca.SX(0, 1)
    if method == "exact" and n:
        Ad_minus_I, Bd = zoh_matrices(A, B, h, max_step)
        x_next = x + (ca.mtimes(Ad_minus_I, x) + ca.mtimes(Bd, u))
    elif n:
        f = ca.Function("f", [x, u], [xdot])
        k1 = f(x, u)
        k2 = f(x + h / 2 * k1, u)
        k3 = f(x + h / 2 * k2, u)
        k4 = f(x + h * k3, u)
        x_next = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    else:
        x_next = ca.SX(0, 1)
    y = affine(C, x) + affine(D, u) if n else affine(D, u)
    code = ca.if_else(all_finite(u), 0, 1)
    args = ["t", "x", "u", "p"]
    return Component(
        name=name,
        description=description,
        inputs=_signals("u", in_units, "input"),
        outputs=_signals("y", out_units, "output"),
        parameters=params,
        states=states,
        initial_state=ca.Function(f"{name}_initial_state", [p], [p], ["p"], ["x0"]),
        step=ca.Function(f"{name}_step", [t, x, u, p, h], [x_next], args + ["h"], ["x_next"]),
        output=ca.Function(f"{name}_output", [t, x, u, p], [y], args, ["y"]),
        status=ca.Function(f"{name}_status", [t, x, u, p], [code], args, ["code"]),
        status_messages=("non-finite input",),
        max_step=max_step,
        derivative=ca.Function(f"{name}_derivative", [t, x, u, p], [xdot], args, ["xdot"]),
    )


def transfer_function(**options) -> Component:
    """A proper continuous transfer function; options: :class:`TransferFunctionOptions`."""
    block = "transfer_function"
    opts = parse_options(TransferFunctionOptions, block, options, error=LtiOptionsError)
    method, max_step = _method(block, opts)
    A, B, C, D, _ = siso_transfer_function(block, opts, ([1.0], [1.0, 1.0]), discrete=False)
    return linear_block(block, f"transfer function of order {A.shape[0]} ({method})",
                        A, B, C, D, np.zeros(A.shape[0]), method, max_step, _units(block, opts, None, None))


def state_space(**options) -> Component:
    """A continuous state space; options: :class:`StateSpaceOptions`."""
    block = "state_space"
    opts = parse_options(StateSpaceOptions, block, options, error=LtiOptionsError)
    method, max_step = _method(block, opts)
    A, B, C, D, x0, _ = state_space_matrices(block, opts, ([[-1.0]], [[1.0]], [[1.0]], [[0.0]]), discrete=False)
    return linear_block(block, f"state space, {A.shape[0]} states ({method})",
                        A, B, C, D, x0, method, max_step, _units(block, opts, B.shape[1], C.shape[0]))
