"""In-process backend: a project :class:`~cosim.component.Component` as a :class:`Unit`.

The CasADi functions are evaluated through CasADi function buffers bound once to numpy
arrays (about 2 us a call instead of 10-50 us for an ordinary call). One communication
step of length ``h`` is one call of a function that applies exactly the
:func:`cosim.component.substep_count` substeps, substep i starting at ``t + i*hs``
(``step`` on each, then the finiteness of the state and ``status`` at the end of each
substep) and evaluates ``output`` at ``t + h``, as the generic FMI wrapper does, so the
two backends agree to rounding. A non-zero status stops the step: the state is not
advanced and the step reports ``fmi2Error`` with the component's status message.

Start values are checked as the component's FMU checks them (the same variables, the
same rules and messages: :func:`set_start_values`, also used by the fused engine).
"""

from __future__ import annotations

from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from cosim.component import Component, all_finite, substep_count
from cosim.build.variables import VariableTable, variable_table
from cosim.master.unit import Port, Unit, UnitError, UnitVariable, start_problem, typed_value

__all__ = ["InProcessUnit", "advance", "is_sx", "status_message", "unit_variables",
           "set_start_values"]

_FMI_OK = 0
_FMI_ERROR = 3


def _variables(table: VariableTable) -> dict[str, UnitVariable]:
    """The unit's variables from the component's FMU variable table: the same names,
    value references, causalities, variabilities and initials as its FMU (``time`` and
    derivatives excluded)."""
    return {
        v.name: UnitVariable(v.name, v.value_reference, v.causality, v.type, v.start,
                             v.unit, v.description, v.variability, v.initial or "")
        for v in table.variables if v.kind not in ("time", "derivative")
    }


def unit_variables(c: Component) -> dict[str, UnitVariable]:
    """The variables an in-process unit of ``c`` has (those of its FMI 2.0 FMU)."""
    return _variables(variable_table(c))


def set_start_values(name: str, c: Component, variables: Mapping[str, UnitVariable],
                     values: Mapping[str, float | str], p: np.ndarray, u: np.ndarray) -> None:
    """Put the start ``values`` (by variable name) of unit ``name`` evaluating ``c`` into
    its parameter vector ``p`` and input vector ``u`` (in place), each checked as the
    component's FMU checks it: a known variable (``variables``, see
    :func:`unit_variables`) that may be given a start value
    (:func:`~cosim.master.unit.start_problem`: parameters and inputs) and a value of its
    type (:func:`~cosim.master.unit.typed_value`). Raises :class:`UnitError` with the FMU
    unit's words. The one mapping of start values in-process: :meth:`InProcessUnit.set_start`
    and the fused engine's :meth:`~cosim.master.engines.fused.FusedSystem.values_of`."""
    p_index = {n: i for i, n in enumerate(c.names("parameters"))}
    u_index = {n: i for i, n in enumerate(c.names("inputs"))}
    for key, value in values.items():
        var = variables.get(key)
        if var is None:
            raise UnitError(f"{name}: no variable called {key!r}")
        why = start_problem(var)
        if why:
            raise UnitError(f"{name}: {key!r} {why}")
        try:
            x = typed_value(var, value)
        except ValueError as exc:
            raise UnitError(f"{name}: {key!r} {exc}") from None
        if key in p_index:
            p[p_index[key]] = x
        elif key in u_index:
            u[u_index[key]] = x
        else:  # the table lets no other variable be set; kept for a table that would
            raise UnitError(f"{name}: {key!r} is {var.causality}; in-process only parameters "
                            "and inputs take start values")


def _dependencies(table: VariableTable) -> dict[str, tuple[str, ...]]:
    """Direct feedthrough, output -> inputs, from the table's ModelStructure (the CasADi
    Jacobian sparsity of ``output`` w.r.t. ``u``), as the FMU declares it."""
    inputs = {v.value_reference: v.name for v in table.of_kind("input")}
    return {
        y.name: tuple(inputs[vr] for vr in deps if vr in inputs)
        for y, deps in zip(table.of_kind("output"), table.output_dependencies)
    }


def advance(c: Component, t, x, u, p, h: float):
    """One communication step of ``c`` as CasADi expressions, the rule both backends and
    the fused engine apply: ``substep_count(h, c.max_step)`` equal substeps, substep i
    from ``t + i*hs``, each followed by the status check. Returns (x after the step, the
    output at ``t + h``, the status code at the end of each substep: 0 valid, k > 0 the
    component's status k, -1 a non-finite state)."""
    n = substep_count(h, c.max_step)
    hs = h / n
    xi = x
    codes = []
    for i in range(n):
        ti = t + i * hs  # as component.substep_times: t + (i * hs)
        xi = c.step(ti, xi, u, p, hs)
        codes.append(ca.if_else(all_finite(xi), c.status(ti + hs, xi, u, p), -1))
    return xi, c.output(t + h, xi, u, p), ca.vertcat(*codes)


def is_sx(c: Component) -> bool:
    """Whether ``c``'s step, status and output are SX functions: a composition of them
    can be expanded into one SX graph (the same operations in the same order, so
    bit-identical results, without the per-call overhead of MX)."""
    return all(g.is_a("SXFunction") for g in (c.step, c.status, c.output))


def status_message(c: Component, code: int, t: float) -> str:
    """The text of status ``code`` of ``c`` at time ``t`` (s) (-1: non-finite state)."""
    if code == -1:
        return f"state is not finite (at t = {t:.6g} s)"
    msgs = c.status_messages
    text = msgs[code - 1] if 1 <= code <= len(msgs) else f"status code {code}"
    return f"{text} (at t = {t:.6g} s)"


class _Buffer:
    """A CasADi function evaluated in place on fixed numpy arrays."""

    def __init__(self, fn: ca.Function, args: Sequence[np.ndarray], results: Sequence[np.ndarray]):
        self._buf, _ = fn.buffer()
        self._keep = (tuple(args), tuple(results))  # the buffer holds raw pointers
        for i, a in enumerate(args):
            self._buf.set_arg(i, memoryview(a))
        for i, r in enumerate(results):
            self._buf.set_res(i, memoryview(r))
        self.eval = self._buf._eval


class _InProcessPort(Port):
    def __init__(self, unit: "InProcessUnit", inputs: Sequence[str], outputs: Sequence[str], h: float):
        c = unit.component
        self._unit = unit
        self._h = h
        index_u = {n: i for i, n in enumerate(c.names("inputs"))}
        index_y = {n: i for i, n in enumerate(c.names("outputs"))}
        self._in_idx = np.array([index_u[n] for n in inputs], dtype=np.intp)
        self._out_idx = np.array([index_y[n] for n in outputs], dtype=np.intp)
        self.inputs = np.zeros(len(inputs))
        self.outputs = np.zeros(len(outputs))
        n = substep_count(h, c.max_step)
        self._x_next = np.zeros(c.nx)
        self._codes = np.zeros(n)
        self._t = np.zeros(1)
        u = unit._u
        self._advance = _Buffer(
            self._advance_function(c, h, n), (self._t, unit._x, u, unit._p),
            (self._x_next, unit._y, self._codes),
        )
        self._output = _Buffer(c.output, (self._t, unit._x, u, unit._p), (unit._y,))
        self._fresh = False  # unit._y matches the current time, state and inputs

    @staticmethod
    def _advance_function(c: Component, h: float, n: int) -> ca.Function:
        """(t, x, u, p) -> :func:`advance` (``n`` substeps of ``h``)."""
        t = ca.MX.sym("t")
        x = ca.MX.sym("x", c.nx)
        u = ca.MX.sym("u", c.nu)
        p = ca.MX.sym("p", c.np)
        name = f"{c.name}_advance"
        f = ca.Function(name, [t, x, u, p], list(advance(c, t, x, u, p, h)))
        return f.expand(name) if is_sx(c) else f

    def push(self) -> int:
        self._unit._u[self._in_idx] = self.inputs
        self._fresh = False
        return _FMI_OK

    def step(self, t: float, h: float) -> int:
        unit = self._unit
        if h != self._h:
            raise UnitError(f"{unit.name}: bound for steps of {self._h} s, asked for {h} s")
        self._t[0] = t
        self._advance.eval()
        if self._codes.any():
            i = int(np.flatnonzero(self._codes)[0])
            unit._message = unit.status_message(int(self._codes[i]), t + (i + 1) * (h / len(self._codes)))
            self._fresh = False
            return _FMI_ERROR
        unit._x[:] = self._x_next
        unit._time = t + h
        self._fresh = True
        return _FMI_OK

    def pull(self) -> int:
        if not self._fresh:
            self._t[0] = self._unit._time
            self._output.eval()
            self._fresh = True
        np.take(self._unit._y, self._out_idx, out=self.outputs)
        return _FMI_OK


class InProcessUnit(Unit):
    """A :class:`~cosim.component.Component` evaluated in this process."""

    backend = "inprocess"

    def __init__(self, component: Component, name: str | None = None) -> None:
        self.component = component
        self.name = name or component.name
        self.table = variable_table(component)
        self._variables = _variables(self.table)
        self._deps = _dependencies(self.table)
        c = component
        self._p = np.array(c.default_parameters(), dtype=float)
        self._u = np.array([v.start for v in c.inputs], dtype=float)
        self._x = np.zeros(c.nx)
        self._y = np.zeros(c.ny)
        self._time = 0.0
        self._message = ""
        self._initialized = False

    @property
    def variables(self) -> Mapping[str, UnitVariable]:
        return self._variables

    @property
    def output_dependencies(self) -> Mapping[str, tuple[str, ...]]:
        return self._deps

    def status_message(self, code: int, t: float) -> str:
        return status_message(self.component, code, t)

    def casadi_component(self) -> Component:
        return self.component

    def instantiate(self, start_time: float, stop_time: float) -> None:
        self._time = float(start_time)

    def set_start(self, values: Mapping[str, float | str]) -> None:
        """Set parameters and inputs before :meth:`initialize`, checked as the FMU checks
        them (:func:`set_start_values`)."""
        set_start_values(self.name, self.component, self._variables, values, self._p, self._u)

    def initialize(self) -> None:
        c = self.component
        self._x[:] = np.asarray(c.initial_state(self._p), dtype=float).ravel()
        bad = np.flatnonzero(~np.isfinite(self._x))
        if bad.size:  # as the FMI wrapper's fmi2ExitInitializationMode
            raise UnitError(
                f"{self.name}: initialisation failed at t = {self._time:.6g} s: initial state "
                f"{c.states[bad[0]].name} is not finite with the parameters set"
            )
        code = int(c.status(self._time, self._x, self._u, self._p))
        if code:
            raise UnitError(
                f"{self.name}: initialisation failed: {self.status_message(code, self._time)}"
            )
        self._initialized = True

    def read(self, names: Sequence[str]) -> np.ndarray:
        c = self.component
        y = np.asarray(c.output(self._time, self._x, self._u, self._p), dtype=float).ravel()
        values = dict(zip(c.names("outputs"), y))
        values.update(zip(c.names("parameters"), self._p))
        try:
            return np.array([values[n] for n in names])
        except KeyError as exc:
            raise UnitError(f"{self.name}: no output or parameter called {exc.args[0]!r}") from None

    def bind(self, inputs: Sequence[str], outputs: Sequence[str], step_size: float) -> Port:
        if not self._initialized:
            raise UnitError(f"{self.name}: bind() before initialize()")
        return _InProcessPort(self, inputs, outputs, step_size)

    def last_message(self) -> str:
        return self._message

    # -- state for checkpoints: time, then x, u and p as float64 -----------------------
    def state_problem(self) -> str | None:
        return None

    def save_state(self) -> bytes:
        return np.concatenate([[self._time], self._x, self._u, self._p]).astype("<f8").tobytes()

    def restore_state(self, state: bytes) -> None:
        c = self.component
        a = np.frombuffer(state, dtype="<f8")
        if len(a) != 1 + c.nx + c.nu + c.np:
            raise UnitError(f"{self.name}: a saved state of {len(a)} values, this unit has "
                            f"{1 + c.nx + c.nu + c.np} (time, states, inputs, parameters)")
        # in place: the ports' function buffers point at these arrays
        self._time = float(a[0])
        self._x[:] = a[1:1 + c.nx]
        self._u[:] = a[1 + c.nx:1 + c.nx + c.nu]
        self._p[:] = a[1 + c.nx + c.nu:]

    def close(self) -> None:
        self._initialized = False
