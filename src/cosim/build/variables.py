"""The variable table of a component: one list that generates modelDescription.xml and C.

Order, value references and dependencies all come from the component definition:

* value reference = position in the table: ``time`` (0), the parameters, the inputs, the
  outputs, the states that are not outputs, then (continuous components) the state
  derivatives ``der(NAME)``, each group in the component's declaration order;
* a state whose name equals an output's name is ONE variable, the output: its value is
  the state itself (the build checks that ``output`` returns exactly that state entry),
  it is the continuous state of Model Exchange, and reading it needs no evaluation;
* output and derivative dependencies are the structural sparsity of the CasADi Jacobians
  of ``output`` and ``derivative`` w.r.t. the knowns of FMI 2.0 (section 2.2.8): time,
  the inputs and (continuous components) the states;
* initial unknowns (outputs; for Model Exchange also states and derivatives) are what
  initialization mode computes from time, the inputs and the parameters, through
  ``x0 = initial_state(p)``: their dependencies are the sparsity of
  ``output(t, initial_state(p), u, p)`` (and of ``initial_state``, ``derivative``
  composed the same way) w.r.t. (t, u, p).

FMI 3.0 (:func:`fmi3_table`) uses the same table with one change: a run of local states
named ``BASE_i_j`` (or ``BASE_i``) that covers a full index grid from 1 in row-major
order, contiguous in x, is one array variable ``BASE`` with those dimensions (the CMAC's
weights ``W``, centres ``m`` and widths ``sigma``); value references are renumbered by
position again. FMI 2.0 keeps the scalars.
"""

from __future__ import annotations

import math
import random
import re
from dataclasses import dataclass, replace
from typing import Literal

import casadi as ca

from cosim.component import Component
from cosim.errors import CosimError

__all__ = ["FmuVariable", "VariableTable", "variable_table", "VariableTableError",
           "initialization_function", "fmi3_table"]

Kind = Literal["time", "parameter", "input", "output", "state", "derivative"]


class VariableTableError(CosimError, ValueError):
    """A component cannot be mapped onto FMI variables (e.g. a state/output name clash)."""


@dataclass(frozen=True)
class FmuVariable:
    """One ScalarVariable. ``index`` is the position in its vector (p, u, y, x or xdot);
    ``state_index`` >= 0 marks an output that is the state ``x[state_index]``."""

    name: str
    value_reference: int
    kind: Kind
    index: int
    type: str
    causality: str
    variability: str
    initial: str | None
    start: float | None
    unit: str
    description: str
    state_index: int = -1
    derivative_of: int | None = None  # value reference of the state (derivatives only)
    dimensions: tuple[int, ...] = ()  # FMI 3.0 arrays; () for a scalar
    min: float | None = None  # declared range (parameters and inputs; Variable.min/max)
    max: float | None = None

    @property
    def is_state(self) -> bool:
        return self.kind == "state" or self.state_index >= 0

    @property
    def count(self) -> int:
        """Number of elements (1 for a scalar)."""
        return math.prod(self.dimensions)

    def element_names(self) -> tuple[str, ...]:
        """``W[1,1]``, ``W[1,2]``... in row-major order (the name itself for a scalar)."""
        if not self.dimensions:
            return (self.name,)
        grid = [()]
        for n in self.dimensions:
            grid = [g + (i,) for g in grid for i in range(1, n + 1)]
        return tuple(f"{self.name}[{','.join(map(str, g))}]" for g in grid)


@dataclass(frozen=True)
class VariableTable:
    """All variables of one FMU plus the ModelStructure dependencies (value references)."""

    component: Component
    variables: tuple[FmuVariable, ...]
    output_dependencies: tuple[tuple[int, ...], ...]  # per output, vrs of knowns
    derivative_dependencies: tuple[tuple[int, ...], ...]  # per state, vrs of knowns
    # (vr of the unknown, vrs of the knowns it depends on in initialization mode)
    initial_dependencies: tuple[tuple[int, tuple[int, ...]], ...] = ()
    fmi_version: str = "2.0"  # "3.0": from fmi3_table (arrays, renumbered)

    @property
    def model_exchange(self) -> bool:
        return self.component.is_continuous

    def by_name(self, name: str) -> FmuVariable:
        for v in self.variables:
            if v.name == name:
                return v
        raise VariableTableError(f"component {self.component.name!r} has no variable {name!r}")

    def of_kind(self, kind: Kind) -> tuple[FmuVariable, ...]:
        return tuple(v for v in self.variables if v.kind == kind)

    def state_variables(self) -> tuple[FmuVariable, ...]:
        """The variable holding each state entry, in state order."""
        found = {v.state_index if v.kind == "output" else v.index: v
                 for v in self.variables if v.is_state}
        return tuple(found[i] for i in range(self.component.nx))

    def value_references(self) -> dict[str, int]:
        return {v.name: v.value_reference for v in self.variables}


def _real_or_integer(v) -> str:
    if v.type not in ("Real", "Integer"):
        raise VariableTableError(f"variable {v.name!r}: unsupported type {v.type!r}")
    return v.type


def _per_second(unit: str) -> str:
    """Unit of a time derivative: "rad" -> "rad/s", "rad/s" -> "rad/s2", "" -> "1/s"."""
    if not unit:
        return "1/s"
    if unit.endswith("/s"):
        return unit + "2"
    return unit + "/s"


def _check_output_is_state(c: Component, j: int, i: int) -> None:
    """Output j must be exactly state i (structurally and numerically)."""
    out = c.output
    name = c.outputs[j].name
    for k, arg in enumerate(("t", "x", "u", "p")):
        sp = out.jac_sparsity(0, k)
        row = [col for col in range(sp.size2()) if sp.has_nz(j, col)]
        expected = [i] if arg == "x" else []
        if row != expected:
            raise VariableTableError(
                f"component {c.name!r}: output {name!r} shares its name with a state but "
                f"does not equal that state (it depends on {arg} entries {row})"
            )
    rng = random.Random(0)
    for _ in range(3):
        x = [rng.uniform(-2.0, 2.0) for _ in range(c.nx)]
        u = [rng.uniform(-2.0, 2.0) for _ in range(c.nu)]
        p = c.default_parameters()
        y = out(0.5, x, u, p)
        if float(y[j]) != x[i]:
            raise VariableTableError(
                f"component {c.name!r}: output {name!r} shares its name with a state but "
                f"returns {float(y[j])!r} where the state is {x[i]!r}"
            )


def _dependencies(fn: ca.Function, row: int, knowns: list[tuple[int, int, int]]) -> tuple[int, ...]:
    """vrs of the knowns (input slot, entry, vr) that output 0 row ``row`` depends on."""
    deps = []
    for slot, entry, vr in knowns:
        if fn.jac_sparsity(0, slot).has_nz(row, entry):
            deps.append(vr)
    return tuple(sorted(deps))


def initialization_function(c: Component) -> ca.Function:
    """``(t, u, p) -> (y, x, xdot)``: what initialization mode computes, with
    ``x = initial_state(p)``; ``xdot`` is empty for a discrete component."""
    t, u, p = ca.MX.sym("t"), ca.MX.sym("u", c.nu), ca.MX.sym("p", c.np)
    x = c.initial_state(p)
    xdot = c.derivative(t, x, u, p) if c.is_continuous else ca.MX(0, 1)
    return ca.Function(f"{c.name}_initialization", [t, u, p],
                       [c.output(t, x, u, p), x, xdot], ["t", "u", "p"], ["y", "x", "xdot"])


def _initial_dependencies(c: Component, rows: list[FmuVariable],
                          states: tuple[FmuVariable, ...]) -> tuple[tuple[int, tuple[int, ...]], ...]:
    """(vr, dependencies) of each initial unknown, in value-reference order."""
    fn = initialization_function(c)
    # knowns in initialization mode: slots t=0, u=1, p=2 of initialization_function
    knowns = [(0, 0, 0)]
    knowns += [(1 if v.kind == "input" else 2, v.index, v.value_reference)
               for v in rows if v.kind in ("input", "parameter")]

    def deps(out: int, row: int) -> tuple[int, ...]:
        return tuple(sorted(vr for slot, entry, vr in knowns
                            if fn.jac_sparsity(out, slot).has_nz(row, entry)))

    found = [(v.value_reference, deps(0, v.index)) for v in rows if v.kind == "output"]
    if c.is_continuous:
        found += [(s.value_reference, deps(1, i)) for i, s in enumerate(states)
                  if s.kind == "state"]
        found += [(v.value_reference, deps(2, v.index)) for v in rows if v.kind == "derivative"]
    return tuple(sorted(found))


_TABLES: dict[int, tuple[Component, VariableTable]] = {}  # by id: the component kept, so its id stays
_TABLES_KEPT = 64


def variable_table(c: Component) -> VariableTable:
    """The FMI variable table of component ``c`` (see the module docstring for the rules);
    once per component object (components are immutable; a scenario's run describes each
    variant several times, and the dependencies cost CasADi sparsity queries)."""
    hit = _TABLES.get(id(c))
    if hit is not None and hit[0] is c:
        return hit[1]
    table = _variable_table(c)
    if len(_TABLES) >= _TABLES_KEPT:
        _TABLES.pop(next(iter(_TABLES)))  # the oldest
    _TABLES[id(c)] = (c, table)
    return table


def _variable_table(c: Component) -> VariableTable:
    continuous = c.is_continuous
    rows: list[FmuVariable] = []

    def add(**kw) -> FmuVariable:
        v = FmuVariable(value_reference=len(rows), **kw)
        rows.append(v)
        return v

    add(name="time", kind="time", index=0, type="Real", causality="independent",
        variability="continuous", initial=None, start=None, unit="s",
        description="simulation time")
    for k, v in enumerate(c.parameters):
        add(name=v.name, kind="parameter", index=k, type=_real_or_integer(v),
            causality="parameter", variability="fixed", initial="exact",
            start=float(v.start), unit=v.unit, description=v.description, min=v.min, max=v.max)
    for k, v in enumerate(c.inputs):
        t = _real_or_integer(v)
        add(name=v.name, kind="input", index=k, type=t, causality="input",
            variability="continuous" if t == "Real" else "discrete", initial=None,
            start=float(v.start), unit=v.unit, description=v.description, min=v.min, max=v.max)
    state_of = {v.name: i for i, v in enumerate(c.states)}
    if len(state_of) != c.nx:
        raise VariableTableError(f"component {c.name!r}: duplicate state names")
    state_var = "continuous" if continuous else "discrete"
    for k, v in enumerate(c.outputs):
        t = _real_or_integer(v)
        i = state_of.get(v.name, -1)
        if i >= 0:
            _check_output_is_state(c, k, i)
        variability = state_var if i >= 0 else ("continuous" if t == "Real" else "discrete")
        add(name=v.name, kind="output", index=k, type=t, causality="output",
            variability=variability, initial="calculated", start=None, unit=v.unit,
            description=v.description, state_index=i)
    output_names = {v.name for v in c.outputs}
    for i, v in enumerate(c.states):
        if v.name in output_names:
            continue
        add(name=v.name, kind="state", index=i, type="Real", causality="local",
            variability=state_var, initial="calculated", start=None, unit=v.unit,
            description=v.description)
    table = VariableTable(c, tuple(rows), (), ())
    states = table.state_variables()
    if continuous:
        for i, s in enumerate(states):
            unit = _per_second(s.unit)
            add(name=f"der({s.name})", kind="derivative", index=i, type="Real",
                causality="local", variability="continuous", initial="calculated",
                start=None, unit=unit, description=f"time derivative of {s.name}",
                derivative_of=s.value_reference)

    # knowns: (function input slot, entry, vr); the slots are t=0, x=1, u=2, p=3
    knowns = [(0, 0, 0)]  # time, the independent variable (vr 0)
    knowns += [(2, v.index, v.value_reference) for v in rows if v.kind == "input"]
    if continuous:
        knowns += [(1, i, s.value_reference) for i, s in enumerate(states)]
    out_deps = tuple(_dependencies(c.output, j, knowns) for j in range(c.ny))
    der_deps = (tuple(_dependencies(c.derivative, i, knowns) for i in range(c.nx))
                if continuous else ())
    return VariableTable(c, tuple(rows), out_deps, der_deps,
                         _initial_dependencies(c, rows, states))


_ELEMENT = re.compile(r"^(?P<base>[A-Za-z]\w*?)((?:_\d+)+)$")


def _indices(name: str) -> tuple[str, tuple[int, ...]] | None:
    m = _ELEMENT.match(name)
    if not m:
        return None
    return m.group("base"), tuple(int(i) for i in m.group(2)[1:].split("_"))


def _array_runs(rows: tuple[FmuVariable, ...]) -> list[list[FmuVariable]]:
    """The variables split into runs: an array run (local states forming a full
    row-major grid from 1, contiguous in x) or a single variable."""
    runs: list[list[FmuVariable]] = []
    k = 0
    while k < len(rows):
        v, parsed = rows[k], _indices(rows[k].name)
        end = k + 1
        if v.kind == "state" and parsed:
            base, first = parsed
            while (end < len(rows) and rows[end].kind == "state"
                   and rows[end].index == rows[end - 1].index + 1
                   and rows[end].unit == v.unit
                   and (_indices(rows[end].name) or ("", ()))[0] == base
                   and len(_indices(rows[end].name)[1]) == len(first)):
                end += 1
            group = rows[k:end]
            idx = [_indices(g.name)[1] for g in group]
            dims = tuple(max(i[d] for i in idx) for d in range(len(first)))
            grid = [()]
            for n in dims:
                grid = [g + (i,) for g in grid for i in range(1, n + 1)]
            if len(group) < 2 or idx != grid:
                group, end = [v], k + 1
            runs.append(list(group))
        else:
            runs.append([v])
        k = end
    return runs


def fmi3_table(table: VariableTable) -> VariableTable:
    """The FMI 3.0 variable table of the same component (see the module docstring):
    array runs merged, value references renumbered, dependencies mapped."""
    new_vr: dict[int, int] = {}
    rows: list[FmuVariable] = []
    for run in _array_runs(table.variables):
        v = run[0]
        vr = len(rows)
        for r in run:
            new_vr[r.value_reference] = vr
        if len(run) == 1:
            rows.append(replace(v, value_reference=vr))
            continue
        base, first = _indices(v.name)
        dims = tuple(max(_indices(r.name)[1][d] for r in run) for d in range(len(first)))
        shape = " x ".join(map(str, dims))
        rows.append(replace(v, name=base, value_reference=vr, dimensions=dims,
                            description=f"{shape} array; element {run[0].name}: {v.description}"))
    rows = [replace(r, derivative_of=None if r.derivative_of is None else new_vr[r.derivative_of])
            for r in rows]

    def deps(d: tuple[int, ...]) -> tuple[int, ...]:
        return tuple(sorted({new_vr[x] for x in d}))

    return VariableTable(
        table.component, tuple(rows),
        tuple(deps(d) for d in table.output_dependencies),
        tuple(deps(d) for d in table.derivative_dependencies),
        tuple(sorted({(new_vr[vr], deps(d)) for vr, d in table.initial_dependencies})),
        fmi_version="3.0")
