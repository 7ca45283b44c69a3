"""The schedule: who exchanges what with whom, in which order, as plain arrays.

Building the schedule (this module) is kept apart from running it
(:mod:`cosim.master.engines.python`) so that a compiled stepping loop can consume the same
:class:`Schedule`: every exchanged output has a *slot* in one float64 value array;
unit ``u`` reads its inputs from ``values[input_slots(u)]`` and writes its outputs to
``values[output_slots(u)]``, with the matching value references alongside. The per-unit
lists are stored flat with offsets (CSR layout).

Order. The variable graph has an edge from a connected output to the input it feeds and
from each input to the outputs of the same unit that depend on it directly (declared
feedthrough). A cycle in it is an algebraic loop and is refused, naming the loop. Unit
``B`` must run after unit ``A`` when an output of ``A`` feeds an input of ``B`` on which
some output of ``B`` depends directly; the Gauss-Seidel order is a topological order of
that unit graph, ties (and units in a cycle of the unit graph that is not an algebraic
loop) kept in declaration order.

Algorithms (``t_k = t0 + k h``):

* ``gauss_seidel``: for each unit in order: set its inputs from the latest values, step
  it from ``t_k`` to ``t_k+1``, read its outputs. A unit thus sees the new outputs of the
  units before it and, through feedthrough, outputs consistent at ``t_k+1``.
* ``jacobi``: set every unit's inputs from the values at ``t_k``, step every unit, then
  read every output (a one-step delay through each connection).

Both start from outputs made consistent at ``t0`` by propagating in the schedule order.

Strings. The value array holds numbers; String outputs that feed String inputs or are
recorded get *text slots* of their own (``text_slot_names``), exchanged beside the
numbers by the units' :class:`~cosim.master.unit.TextPort` (the Python loop only).

Recording. Any variable a unit can read after each step may be recorded (outputs, and
for FMUs locals, derivatives, parameters: ``UnitInterface.recordable``); it gets a slot
and is read with the unit's outputs.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from cosim.errors import CosimError
from cosim.master.unit import UnitVariable, connection_problem

__all__ = [
    "ALGORITHMS",
    "Endpoint",
    "Link",
    "UnitInterface",
    "Schedule",
    "build_schedule",
    "ScheduleError",
    "AlgebraicLoopError",
]

ALGORITHMS = ("gauss_seidel", "jacobi")


class ScheduleError(CosimError, ValueError):
    """Connections that cannot be scheduled (unknown variable, input fed twice, ...)."""


class AlgebraicLoopError(ScheduleError):
    """A cycle of direct feedthrough among connected variables."""


@dataclass(frozen=True, order=True)
class Endpoint:
    """``unit.variable``."""

    unit: str
    variable: str

    def __str__(self) -> str:
        return f"{self.unit}.{self.variable}"


@dataclass(frozen=True)
class Link:
    """An output feeding an input (or, for initial links, a parameter)."""

    source: Endpoint
    target: Endpoint

    def __str__(self) -> str:
        return f"{self.source} -> {self.target}"


@dataclass(frozen=True)
class UnitInterface:
    """What the schedule needs to know of a unit."""

    name: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    value_references: Mapping[str, int]
    dependencies: Mapping[str, tuple[str, ...]]  # output -> inputs (direct feedthrough)
    types: Mapping[str, str] = field(default_factory=dict)  # variable -> FMI type; absent: Real
    recordable: tuple[str, ...] = ()  # variables other than outputs that can be recorded
    variables: Mapping[str, UnitVariable] = field(default_factory=dict)  # for connection checks

    @classmethod
    def of(cls, unit) -> "UnitInterface":
        """From a :class:`~cosim.master.unit.Unit`."""
        v = unit.variables
        return cls(
            unit.name,
            unit.names("input"),
            unit.names("output"),
            {n: var.value_reference for n, var in v.items()},
            dict(unit.output_dependencies),
            {n: var.type for n, var in v.items()},
            tuple(n for n, var in v.items() if var.causality != "output" and unit.record_problem(n) is None),
            dict(v),
        )

    def variable(self, name: str) -> UnitVariable:
        return self.variables.get(name) or UnitVariable(name, 0, "", self.types.get(name, "Real"))

    def is_text(self, name: str) -> bool:
        return self.types.get(name) == "String"


def _csr(rows: Sequence[Sequence[int]]) -> tuple[np.ndarray, np.ndarray]:
    offsets = np.zeros(len(rows) + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([len(r) for r in rows])
    flat = np.array([x for r in rows for x in r], dtype=np.int64)
    return offsets, flat


@dataclass(frozen=True, eq=False)
class Schedule:
    """Plain arrays describing one co-simulation (see the module docstring)."""

    algorithm: str
    unit_names: tuple[str, ...]
    order: np.ndarray  # unit indices, Gauss-Seidel order (also the propagation order)
    init_passes: int  # propagation passes at t0 (1 unless the unit graph has cycles)
    slot_names: tuple[str, ...]  # "unit.output" of each slot of the value array
    input_offsets: np.ndarray
    input_vrs: np.ndarray
    input_slots: np.ndarray
    input_names: tuple[tuple[str, ...], ...]
    output_offsets: np.ndarray
    output_vrs: np.ndarray
    output_slots: np.ndarray
    output_names: tuple[tuple[str, ...], ...]
    record_slots: np.ndarray
    record_names: tuple[str, ...] = field(default=())
    # Strings (see the module docstring): text slots, per unit (name, text slot) pairs
    text_slot_names: tuple[str, ...] = ()
    text_inputs: tuple[tuple[tuple[str, int], ...], ...] = ()
    text_outputs: tuple[tuple[tuple[str, int], ...], ...] = ()
    text_record_slots: tuple[int, ...] = ()
    text_record_names: tuple[str, ...] = ()

    @property
    def n_units(self) -> int:
        return len(self.unit_names)

    @property
    def n_slots(self) -> int:
        return len(self.slot_names)

    def input_slots_of(self, u: int) -> np.ndarray:
        return self.input_slots[self.input_offsets[u] : self.input_offsets[u + 1]]

    def output_slots_of(self, u: int) -> np.ndarray:
        return self.output_slots[self.output_offsets[u] : self.output_offsets[u + 1]]

    def order_names(self) -> tuple[str, ...]:
        return tuple(self.unit_names[i] for i in self.order)


def _check_links(units: Mapping[str, UnitInterface], links: Sequence[Link]) -> None:
    fed: dict[Endpoint, Link] = {}
    for link in links:
        for end, kind in ((link.source, "outputs"), (link.target, "inputs")):
            iface = units.get(end.unit)
            if iface is None:
                raise ScheduleError(f"connection {link}: no unit called {end.unit!r}")
            if end.variable not in getattr(iface, kind):
                raise ScheduleError(
                    f"connection {link}: {end.unit!r} has no {kind[:-1]} {end.variable!r}"
                )
        why = connection_problem(units[link.source.unit].variable(link.source.variable),
                                 units[link.target.unit].variable(link.target.variable))
        if why:
            raise ScheduleError(f"connection {link}: {why}")
        if link.target in fed:
            raise ScheduleError(
                f"input {link.target} is connected twice ({fed[link.target].source} and "
                f"{link.source})"
            )
        fed[link.target] = link


def _find_loop(units: Mapping[str, UnitInterface], links: Sequence[Link]) -> list[Endpoint] | None:
    """A cycle of the variable graph, as the list of endpoints along it, or None."""
    succ: dict[Endpoint, list[Endpoint]] = {}
    for link in links:
        succ.setdefault(link.source, []).append(link.target)
    for iface in units.values():
        for y, us in iface.dependencies.items():
            for u in us:
                succ.setdefault(Endpoint(iface.name, u), []).append(Endpoint(iface.name, y))
    for nodes in succ.values():
        nodes.sort()
    white, grey, black = 0, 1, 2
    colour: dict[Endpoint, int] = {}
    for root in sorted(succ):
        if colour.get(root, white) != white:
            continue
        path = [root]
        stack = [iter(succ.get(root, ()))]
        colour[root] = grey
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                colour[path.pop()] = black
                stack.pop()
                continue
            c = colour.get(nxt, white)
            if c == grey:
                return path[path.index(nxt) :] + [nxt]
            if c == white:
                colour[nxt] = grey
                path.append(nxt)
                stack.append(iter(succ.get(nxt, ())))
    return None


def _strongly_connected(n: int, succ: Sequence[set[int]]) -> list[int]:
    """Component id of each node (Tarjan, iterative)."""
    index = [-1] * n
    low = [0] * n
    on_stack = [False] * n
    comp = [-1] * n
    stack: list[int] = []
    counter = 0
    n_comp = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        work = [(root, iter(sorted(succ[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = True
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if index[w] < 0:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack[w] = True
                    work.append((w, iter(sorted(succ[w]))))
                elif on_stack[w]:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    comp[w] = n_comp
                    if w == v:
                        break
                n_comp += 1
    return comp


def _unit_order(names: Sequence[str], units: Mapping[str, UnitInterface], links: Sequence[Link]):
    idx = {n: i for i, n in enumerate(names)}
    n = len(names)
    succ: list[set[int]] = [set() for _ in range(n)]
    for link in links:
        target = units[link.target.unit]
        feeds_through = any(link.target.variable in us for us in target.dependencies.values())
        a, b = idx[link.source.unit], idx[link.target.unit]
        if feeds_through and a != b:
            succ[a].add(b)
    comp = _strongly_connected(n, succ)
    n_comp = max(comp) + 1 if comp else 0
    members: list[list[int]] = [[] for _ in range(n_comp)]
    for i, c in enumerate(comp):
        members[c].append(i)
    csucc: list[set[int]] = [set() for _ in range(n_comp)]
    indeg = [0] * n_comp
    for a in range(n):
        for b in succ[a]:
            ca_, cb = comp[a], comp[b]
            if ca_ != cb and cb not in csucc[ca_]:
                csucc[ca_].add(cb)
                indeg[cb] += 1
    heap = [(min(members[c]), c) for c in range(n_comp) if indeg[c] == 0]
    heapq.heapify(heap)
    order: list[int] = []
    while heap:
        _, c = heapq.heappop(heap)
        order.extend(sorted(members[c]))
        for d in csucc[c]:
            indeg[d] -= 1
            if indeg[d] == 0:
                heapq.heappush(heap, (min(members[d]), d))
    passes = 1
    for m in members:
        if len(m) > 1:  # a unit cycle without algebraic loop: propagate until settled
            passes = max(passes, 1 + sum(len(units[names[i]].outputs) for i in m))
    return order, passes


def build_schedule(
    units: Sequence[UnitInterface],
    links: Sequence[Link],
    algorithm: str = "gauss_seidel",
    record: Sequence[Endpoint] = (),
) -> Schedule:
    """The :class:`Schedule` of ``units`` (in declaration order) connected by ``links``.

    ``record`` lists variables to be recorded at every communication point (outputs or
    ``recordable``; Strings go to text slots). Raises
    :class:`AlgebraicLoopError` naming the loop, :class:`ScheduleError` otherwise.
    """
    if algorithm not in ALGORITHMS:
        raise ScheduleError(f"unknown algorithm {algorithm!r}; use one of {', '.join(ALGORITHMS)}")
    names = tuple(u.name for u in units)
    if len(set(names)) != len(names):
        raise ScheduleError(f"unit names must be unique, got {', '.join(names)}")
    by_name = {u.name: u for u in units}
    _check_links(by_name, links)
    for end in record:
        iface = by_name.get(end.unit)
        if iface is None or end.variable not in (*iface.outputs, *iface.recordable):
            raise ScheduleError(f"cannot record {end}: not an output or a recordable variable")
    loop = _find_loop(by_name, links)
    if loop is not None:
        raise AlgebraicLoopError("algebraic loop: " + " -> ".join(map(str, loop)))
    order, passes = _unit_order(names, by_name, links)

    # One slot per exchanged or recorded variable, numbered unit by unit in declaration
    # order (outputs first); Strings in text slots.
    needed = {link.source for link in links} | set(record)
    slots: dict[Endpoint, int] = {}
    text_slots: dict[Endpoint, int] = {}
    for u in units:
        for y in (*u.outputs, *u.recordable):
            end = Endpoint(u.name, y)
            if end in needed:
                table = text_slots if u.is_text(y) else slots
                table[end] = len(table)
    fed_by = {link.target: link.source for link in links}
    in_names, in_vrs, in_slots, out_names, out_vrs, out_slots = [], [], [], [], [], []
    text_in, text_out = [], []
    for u in units:
        fed = [x for x in u.inputs if Endpoint(u.name, x) in fed_by]
        text_in.append(tuple((x, text_slots[fed_by[Endpoint(u.name, x)]]) for x in fed if u.is_text(x)))
        text_out.append(tuple((y, text_slots[Endpoint(u.name, y)]) for y in (*u.outputs, *u.recordable)
                              if Endpoint(u.name, y) in text_slots))
        ins = tuple(x for x in fed if not u.is_text(x))
        outs = tuple(y for y in (*u.outputs, *u.recordable) if Endpoint(u.name, y) in slots)
        in_names.append(ins)
        in_vrs.append([u.value_references[x] for x in ins])
        in_slots.append([slots[fed_by[Endpoint(u.name, x)]] for x in ins])
        out_names.append(outs)
        out_vrs.append([u.value_references[y] for y in outs])
        out_slots.append([slots[Endpoint(u.name, y)] for y in outs])
    io, ivr = _csr(in_vrs)
    _, isl = _csr(in_slots)
    oo, ovr = _csr(out_vrs)
    _, osl = _csr(out_slots)
    return Schedule(
        algorithm=algorithm,
        unit_names=names,
        order=np.array(order, dtype=np.int64),
        init_passes=passes,
        slot_names=tuple(str(e) for e in slots),
        input_offsets=io,
        input_vrs=ivr,
        input_slots=isl,
        input_names=tuple(in_names),
        output_offsets=oo,
        output_vrs=ovr,
        output_slots=osl,
        output_names=tuple(out_names),
        record_slots=np.array([slots[e] for e in record if e in slots], dtype=np.int64),
        record_names=tuple(str(e) for e in record if e in slots),
        text_slot_names=tuple(str(e) for e in text_slots),
        text_inputs=tuple(text_in),
        text_outputs=tuple(text_out),
        text_record_slots=tuple(text_slots[e] for e in record if e in text_slots),
        text_record_names=tuple(str(e) for e in record if e in text_slots),
    )
