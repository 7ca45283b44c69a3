"""Discrete blocks sampled at t0 + k dt: ``unit_delay``, ``zero_order_hold``,
``discrete_transfer_function``, ``discrete_state_space``.

    x[k+1] = A x[k] + B u[k],   y[k] = C x[k] + D u[k],   y held between samples

(:mod:`.sampler`: the sample-instant rule, feedthrough, a communication step that does
not divide dt). ``unit_delay``: y[k] = u[k-1], y[0] = ``initial`` (A = 0, B = C = I);
without ``dt`` it delays by one communication step. ``zero_order_hold``: y[k] = u[k]
(D = I). ``discrete_transfer_function``: ``num``/``den`` in descending powers of z as
python-control's ``ct.tf(num, den, dt)``, controllable canonical form (as the continuous
block). ``discrete_state_space``: ``A``, ``B``, ``C``, ``D``, ``x0``. Both take
``system=`` a discrete python-control object (its dt, or the option's). ``dt`` is an
option (it fixes the sample grid and the FMU's DefaultExperiment stepSize): a dt <= 0 is
an option error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosim.component import Component, Variable
from cosim.options import parse_options

from ..block import unit_option
from ..lti.realisation import LtiOptionsError, fail, finite_number, siso_transfer_function, state_space_matrices
from .sampler import SLACK, sampled_block, signals

__all__ = ["SLACK", "UnitDelayOptions", "ZeroOrderHoldOptions", "DiscreteTransferFunctionOptions",
           "DiscreteStateSpaceOptions", "unit_delay", "zero_order_hold", "discrete_transfer_function",
           "discrete_state_space"]

#: s, the default sample period of the blocks that need one
DEFAULT_DT = 0.01


@dataclass(frozen=True)
class UnitDelayOptions:
    """``channels`` (u1..un -> y1..yn; u -> y for one), ``dt`` (s; None: every
    communication step), ``unit`` of the signals (a string or one per channel)."""

    channels: int = 1
    dt: object = None
    unit: str | tuple = ""


@dataclass(frozen=True)
class ZeroOrderHoldOptions:
    """``channels``, ``dt`` (s, the sample period), ``unit`` (a string or one per channel)."""

    channels: int = 1
    dt: object = DEFAULT_DT
    unit: str | tuple = ""


@dataclass(frozen=True)
class DiscreteTransferFunctionOptions:
    """``num``, ``den`` (descending powers of z) and ``dt``, or ``system`` (a discrete
    SISO ``ct.tf``/``ct.ss``); ``input_unit``, ``output_unit``. Default: 0.5 / (z - 0.5)
    at dt = 0.01 s."""

    num: object = None
    den: object = None
    dt: object = None
    system: object = None
    input_unit: str = ""
    output_unit: str = ""


@dataclass(frozen=True)
class DiscreteStateSpaceOptions:
    """``A``, ``B``, ``C``, ``D`` (lists of rows), ``x0``, ``dt``, or ``system`` (a
    discrete python-control object); ``input_unit``, ``output_unit``: a string, or one per
    input / output. Default: x[k+1] = 0.5 x + 0.5 u, y = x, dt = 0.01 s."""

    A: object = None
    B: object = None
    C: object = None
    D: object = None
    x0: object = None
    dt: object = None
    system: object = None
    input_unit: str | tuple = ""
    output_unit: str | tuple = ""


def _dt(block: str, value, from_system: float | None = None) -> float:
    if value is None:
        return DEFAULT_DT if from_system is None else from_system
    dt = finite_number(block, "dt", value, positive=True)
    if from_system is not None and dt != from_system:
        fail(block, f"option dt = {dt} differs from the system's dt = {from_system}")
    return dt


def _initial(n: int, x0) -> tuple[Variable, ...]:
    return tuple(Variable(f"x0_{i + 1}", float(x0[i]), "", f"initial value of x{i + 1}") for i in range(n))


def unit_delay(**options) -> Component:
    """y[k] = u[k-1]; options: :class:`UnitDelayOptions`."""
    block = "unit_delay"
    opts = parse_options(UnitDelayOptions, block, options, error=LtiOptionsError)
    dt = None if opts.dt is None else _dt(block, opts.dt)
    n = opts.channels
    unit = unit_option(block, "unit", opts.unit, n, error=LtiOptionsError)
    eye, zero = np.eye(n), np.zeros((n, n))
    initial = signals("initial", n, "output before the first delayed sample", unit)
    period = "each communication step" if dt is None else f"dt = {dt:g} s"
    return sampled_block(block, f"unit delay, {n} channel(s), {period}", zero, eye, eye, zero, dt,
                         signals("u", n, "input", unit), signals("y", n, "delayed input", unit),
                         initial)


def zero_order_hold(**options) -> Component:
    """y = u sampled at t0 + k dt, held; options: :class:`ZeroOrderHoldOptions`."""
    block = "zero_order_hold"
    opts = parse_options(ZeroOrderHoldOptions, block, options, error=LtiOptionsError)
    dt = _dt(block, opts.dt)
    n = opts.channels
    unit = unit_option(block, "unit", opts.unit, n, error=LtiOptionsError)
    empty = np.zeros((0, 0))
    return sampled_block(block, f"zero-order hold, {n} channel(s), dt = {dt:g} s",
                         empty, np.zeros((0, n)), np.zeros((n, 0)), np.eye(n), dt,
                         signals("u", n, "input", unit), signals("y", n, "held sample", unit), ())


def discrete_transfer_function(**options) -> Component:
    """A proper transfer function in z; options: :class:`DiscreteTransferFunctionOptions`."""
    block = "discrete_transfer_function"
    opts = parse_options(DiscreteTransferFunctionOptions, block, options, error=LtiOptionsError)
    A, B, C, D, sys_dt = siso_transfer_function(block, opts, ([0.5], [1.0, -0.5]), discrete=True)
    dt = _dt(block, opts.dt, sys_dt)
    n = A.shape[0]
    ui = unit_option(block, "input_unit", opts.input_unit, error=LtiOptionsError)
    uo = unit_option(block, "output_unit", opts.output_unit, error=LtiOptionsError)
    return sampled_block(block, f"discrete transfer function of order {n}, dt = {dt:g} s",
                         A, B, C, D, dt, signals("u", 1, "input", ui), signals("y", 1, "output", uo),
                         _initial(n, np.zeros(n)))


def discrete_state_space(**options) -> Component:
    """A discrete state space; options: :class:`DiscreteStateSpaceOptions`."""
    block = "discrete_state_space"
    opts = parse_options(DiscreteStateSpaceOptions, block, options, error=LtiOptionsError)
    A, B, C, D, x0, sys_dt = state_space_matrices(block, opts, ([[0.5]], [[0.5]], [[1.0]], [[0.0]]), discrete=True)
    dt = _dt(block, opts.dt, sys_dt)
    n = A.shape[0]
    m, q = B.shape[1], C.shape[0]
    ui = unit_option(block, "input_unit", opts.input_unit, m, error=LtiOptionsError)
    uo = unit_option(block, "output_unit", opts.output_unit, q, error=LtiOptionsError)
    return sampled_block(block, f"discrete state space, {n} states, dt = {dt:g} s", A, B, C, D, dt,
                         signals("u", m, "input", ui), signals("y", q, "output", uo),
                         _initial(n, x0))
