"""The fused engine: a schedule of CasADi components as one step map of the whole system.

When every unit offers its CasADi :class:`~cosim.component.Component`
(:meth:`~cosim.master.unit.Unit.casadi_component`: the in-process units), the schedule
is composed symbolically (:class:`FusedSystem`):

* the system state is ``X`` (every unit's state, stacked in declaration order) and ``V``
  (the slot values: the held connection values of the schedule);
* ``init(P, UC) -> (P_eff, X0, V0, codes)`` applies the initial links in
  :func:`~cosim.master.engines.start.initialisation_order`, each unit's ``initial_state``
  and the schedule's propagation passes at ``t0``, exactly as the Python loop does;
  ``P`` stacks every unit's parameters, ``UC`` every unit's input values (the constant
  ones; connected entries are overwritten from ``V``), start values mapped onto them by
  the in-process units' own rule (:func:`~cosim.master.units.inprocess.set_start_values`);
* ``step(t, X, V, P, UC) -> (X', V', codes)`` is one communication step with the
  schedule's Gauss-Seidel or Jacobi semantics, each unit advanced by
  :func:`cosim.master.units.inprocess.advance` (the substep rule of both backends) and its
  status code after every substep returned;
* the rollout is ``step`` accumulated over chunks of :data:`CHUNK` steps (CasADi
  ``mapaccum``), one call a chunk, so the progress bar still moves. The communication
  points are ``t_k = t0 + k h`` computed as :meth:`Experiment.time` does.

The functions are generated as C, compiled once and cached by content (the serialised
CasADi functions, the compiler and its flags: :mod:`cosim.master.engines.compiled`); without a C
compiler they run in CasADi's virtual machine. Both evaluate the same SX operations in
the same order as the in-process units (no contraction), so the recordings are
bit-identical to the Python loop's. A status code other than 0 stops the run at the
first failing step: the recording keeps the points before it, and the failure names the
unit, the time and the component's message, as the Python loop does.

:meth:`FusedSystem.run_batch` rolls out many parameter sets in one call per chunk
(CasADi ``map`` over runs); :meth:`FusedSystem.gradient` differentiates any scalar of
the recorded signals with respect to chosen parameters in reverse mode through the
whole rollout; :mod:`cosim.master.engines.sensitivity` rolls out forward sensitivities
of the recorded signals in a few parameter directions (for least squares). A single run
checkpoints ``X`` and ``V`` at multiples of :data:`CHUNK` steps (:mod:`cosim.master.checkpoint`).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Callable, Mapping, Sequence

import casadi as ca
import numpy as np

from cosim.component import Component, all_finite, substep_count
from cosim.master.checkpoint import CheckpointError, open_session
from cosim.master.engines.compiled import (
    Compiled, Part, compile_parts, compiled_functions, composed_functions, composed_key, composed_library,
    COMPOSED_OPTIMISE,
)
from cosim.master.engines.registry import Engine, UnitKind
from cosim.master.units.inprocess import (
    advance, is_sx, set_start_values, status_message, unit_variables,
)
from cosim.master.schedule import Link, Schedule
from cosim.master.engines.start import initialisation_order, start
from cosim.master.experiment import Experiment
from cosim.master.recording import Recorder, Recording, Sink
from cosim.master.unit import StepError, Unit, UnitError, status_name

__all__ = ["FusedEngine", "FusedSystem", "CHUNK", "fused_system", "system_of", "prepare", "Preparation"]

#: communication steps per call of the compiled rollout
CHUNK = 100
#: runs of at least this many steps get their calling code compiled at -O1, not
#: :data:`~cosim.master.engines.compiled.COMPOSED_OPTIMISE`: it steps faster (see
#: docs/output.md) and takes about a second longer to compile, which only a long run repays;
#: the results are the same at either level
LONG_RUN_STEPS = 100_000
LONG_RUN_OPTIMISE = "-O1"

_FMI_ERROR = 3


@dataclass(frozen=True)
class _CodeRow:
    unit: int  # unit index (declaration order)
    substep: int
    n_substeps: int


class _Compiled:
    """A component whose step, output, status and initial state are its compiled
    part's functions (everything else is the component's)."""

    def __init__(self, component: Component, part: Part) -> None:
        self._component = component
        f = part.functions
        self.initial_state, self.step, self.output, self.status = (
            f[g.name()] for g in (component.initial_state, component.step, component.output,
                                  component.status))

    def __getattr__(self, name: str):
        return getattr(self._component, name)


class _Rollout:
    """The state of ``B`` runs between chunk calls, in numpy buffers bound once to each
    chunk function (no conversion per call)."""

    def __init__(self, B: int, p_eff, X, V, UC, n_codes: int) -> None:
        def rows(a):
            a = np.asarray(a, dtype=float)
            return np.ascontiguousarray(a.reshape(-1, B).T) if a.size else np.zeros((B, 0))
        self.B = B
        self.P, self.X, self.V, self.UC = rows(p_eff), rows(X), rows(V), rows(UC)
        self.n_codes = n_codes
        self._keep = []  # bound buffers hold raw pointers to these arrays

    def bind(self, fn: ca.Function, m: int):
        """A call ``(times of the m steps) -> (V at each point (B, m, n_slots), codes
        (B, m, n_codes))`` that advances X and V in place."""
        B = self.B
        T = np.zeros(B * m)  # a mapped function takes each run's times: B copies
        x_end = np.zeros_like(self.X)
        v_end = np.zeros_like(self.V)
        v_all = np.zeros((B, m, self.V.shape[1]))
        codes = np.zeros((B, m, self.n_codes))
        buf, trigger = fn.buffer()
        args = (self.X, self.V, T, self.P, self.UC)
        outs = (x_end, v_end, v_all, codes)
        for i, a in enumerate(args):
            buf.set_arg(i, memoryview(a))
        for i, r in enumerate(outs):
            buf.set_res(i, memoryview(r))
        self._keep.append((buf, args, outs))

        def call(times: np.ndarray):
            T.reshape(B, m)[:] = times
            trigger()
            self.X[:] = x_end
            self.V[:] = v_end
            return v_all, codes
        return call


class FusedSystem:
    """The schedule of ``components`` (declaration order) as CasADi functions; see the
    module docstring. ``parameters`` and ``inputs`` name the entries of ``P`` and ``UC``
    (``unit.name``)."""

    def __init__(self, components: Sequence[Component], schedule: Schedule,
                 experiment: Experiment, initial_links: Sequence[Link] = ()) -> None:
        if len(components) != schedule.n_units:
            raise UnitError("components do not match the schedule's units")
        self.components = tuple(components)
        self.schedule = schedule
        self.experiment = experiment
        self.initial_links = tuple(initial_links)
        names = schedule.unit_names
        self.parameters = tuple(f"{n}.{p}" for n, c in zip(names, components) for p in c.names("parameters"))
        self.inputs = tuple(f"{n}.{u}" for n, c in zip(names, components) for u in c.names("inputs"))
        self.states = tuple(f"{n}.{x}" for n, c in zip(names, components) for x in c.names("states"))
        self._offsets = {k: np.cumsum([0] + [getattr(c, k) for c in components])
                         for k in ("np", "nu", "nx")}
        h = experiment.step_size
        self._rows = tuple(
            _CodeRow(u, i, substep_count(h, components[u].max_step))
            for u in (int(j) for j in schedule.order)
            for i in range(substep_count(h, components[u].max_step))
        )
        sx = all(is_sx(c) and c.initial_state.is_a("SXFunction") for c in components)
        self._sym = ca.SX if sx else ca.MX
        self._init = self._init_function(self.components, self._sym)
        self._step = self._step_function(self.components, self._sym)
        self._chunk = self._chunk_function(self._step, CHUNK)
        self._one = self._chunk_function(self._step, 1)
        self._compiled: Compiled | None = None
        self._library: tuple[str, str] | None = None  # (compiler, composed_key): its key serialises
        self._optimise = LONG_RUN_OPTIMISE if experiment.n_steps >= LONG_RUN_STEPS else COMPOSED_OPTIMISE
        self._variables: list | None = None  # each unit's UnitVariables, on first use

    # -- sizes and layout ------------------------------------------------------------
    def _part(self, kind: str, vec, u: int):
        o = self._offsets[kind]
        return vec[int(o[u]):int(o[u + 1])]

    @property
    def n_codes(self) -> int:
        return len(self._rows)

    def index(self, name: str) -> int:
        """Position of parameter ``unit.name`` in ``P``."""
        try:
            return self.parameters.index(name)
        except ValueError:
            raise UnitError(f"no parameter {name!r} in the fused system") from None

    def init_function(self) -> ca.Function:
        """``(P, UC) -> (P_eff, X0, V0, codes)``: the initialisation (module docstring)."""
        return self._init

    def step_function(self) -> ca.Function:
        """``(t, X, V, P, UC) -> (X_next, V_next, codes)``: one communication step."""
        return self._step

    # -- the symbolic pieces ----------------------------------------------------------
    def _unit_inputs(self, u: int, uc, v, S):
        """Input column of unit ``u``: ``uc`` with the connected entries from slots ``v``."""
        c = self.components[u]
        entries = [uc[i] for i in range(c.nu)]
        index_u = {n: i for i, n in enumerate(c.names("inputs"))}
        for name, slot in zip(self.schedule.input_names[u], self.schedule.input_slots_of(u)):
            entries[index_u[name]] = v[int(slot)]
        return ca.vertcat(*entries) if entries else S(0, 1)

    def _store(self, u: int, y, v: list) -> None:
        c = self.components[u]
        index_y = {n: i for i, n in enumerate(c.names("outputs"))}
        for name, slot in zip(self.schedule.output_names[u], self.schedule.output_slots_of(u)):
            v[int(slot)] = y[index_y[name]]

    def _init_function(self, comps, S) -> ca.Function:
        """``comps``: the components, or stand-ins calling their compiled functions."""
        sch = self.schedule
        P = S.sym("P", int(self._offsets["np"][-1]))
        UC = S.sym("UC", int(self._offsets["nu"][-1]))
        t0 = self.experiment.start_time
        index = {n: i for i, n in enumerate(sch.unit_names)}
        p = [self._part("np", P, u) for u in range(sch.n_units)]
        uc = [self._part("nu", UC, u) for u in range(sch.n_units)]
        x: list = [None] * sch.n_units
        codes: list = [None] * sch.n_units
        for i in initialisation_order(sch, self.initial_links):
            c = comps[i]
            links = [l for l in self.initial_links if index[l.target.unit] == i]
            if links:
                entries = [p[i][k] for k in range(c.np)]
                pnames = c.names("parameters")
                for l in links:
                    s = index[l.source.unit]
                    src = comps[s]
                    y = src.output(t0, x[s], uc[s], p[s])
                    entries[pnames.index(l.target.variable)] = y[src.names("outputs").index(l.source.variable)]
                p[i] = ca.vertcat(*entries)
            x[i] = c.initial_state(p[i]) if c.nx else S(0, 1)
            # as InProcessUnit.initialize: a non-finite state (-1), else the status at t0
            codes[i] = ca.if_else(all_finite(x[i]), c.status(t0, x[i], uc[i], p[i]), -1)
        v = [S(0)] * sch.n_slots
        for _ in range(sch.init_passes):
            for u in (int(j) for j in sch.order):
                ui = self._unit_inputs(u, uc[u], v, S)
                self._store(u, comps[u].output(t0, x[u], ui, p[u]), v)
        return ca.Function(
            "fused_init", [P, UC],
            [ca.vertcat(*p), ca.vertcat(*x), ca.vertcat(*v), ca.vertcat(*codes)],
            ["P", "UC"], ["P_eff", "X0", "V0", "codes"])

    def _step_function(self, comps, S) -> ca.Function:
        sch = self.schedule
        h = self.experiment.step_size
        t = S.sym("t")
        X = S.sym("X", int(self._offsets["nx"][-1]))
        V = S.sym("V", sch.n_slots)
        P = S.sym("P", int(self._offsets["np"][-1]))
        UC = S.sym("UC", int(self._offsets["nu"][-1]))
        v = [V[k] for k in range(sch.n_slots)]
        x = [self._part("nx", X, u) for u in range(sch.n_units)]
        codes = []
        order = [int(j) for j in sch.order]
        if sch.algorithm == "gauss_seidel":
            for u in order:
                c = comps[u]
                ui = self._unit_inputs(u, self._part("nu", UC, u), v, S)
                x[u], y, code = advance(c, t, x[u], ui, self._part("np", P, u), h)
                self._store(u, y, v)
                codes.append(code)
        else:  # jacobi: every input from the values at t, then every step and output
            held = list(v)
            outs = []
            for u in order:
                c = comps[u]
                ui = self._unit_inputs(u, self._part("nu", UC, u), held, S)
                x[u], y, code = advance(c, t, x[u], ui, self._part("np", P, u), h)
                outs.append((u, y))
                codes.append(code)
            for u, y in outs:
                self._store(u, y, v)
        xs = [xi for xi in x if xi.numel()]
        return ca.Function(
            "fused_step", [t, X, V, P, UC],
            [ca.vertcat(*xs) if xs else S(0, 1), ca.vertcat(*v), ca.vertcat(*codes)],
            ["t", "X", "V", "P", "UC"], ["X_next", "V_next", "codes"])

    @staticmethod
    def _chunk_function(f: ca.Function, m: int) -> ca.Function:
        """(X, V, T[1 x m], P, UC) -> (X after m steps, V after m steps, V at each of the
        m points [n_slots x m], codes of each step [n_codes x m]), ``f`` the step."""
        roll = f.mapaccum(f"fused_roll{m}", m, [1, 2], [0, 1])
        X = ca.MX.sym("X", f.numel_in(1))
        V = ca.MX.sym("V", f.numel_in(2))
        T = ca.MX.sym("T", 1, m)
        P = ca.MX.sym("P", f.numel_in(3))
        UC = ca.MX.sym("UC", f.numel_in(4))
        xs, vs, codes = roll(T, X, V, ca.repmat(P, 1, m), ca.repmat(UC, 1, m))
        return ca.Function(f"fused_chunk{m}", [X, V, T, P, UC],
                           [xs[:, m - 1], vs[:, m - 1], vs, codes],
                           ["X", "V", "T", "P", "UC"], ["X_end", "V_end", "V_all", "codes"])

    # -- evaluation ------------------------------------------------------------------
    def functions(self, compile: bool = True) -> Compiled:
        """The evaluated functions: compiled C where a compiler exists, else the VM
        (``compile=False``: the VM in any case). Compiled, the system is composed of
        its components' functions compiled once each (:meth:`composed`)."""
        if self._compiled is None or (self._compiled.compiled and not compile):
            composed = self.composed() if compile else None
            self._compiled = composed or compiled_functions(
                "fused", [self._init, self._chunk, self._one], compile=False)
        return self._compiled

    # -- composed of compiled parts -------------------------------------------------------
    def _component_functions(self) -> list[tuple[ca.Function, ...]]:
        return [(c.initial_state, c.step, c.output, c.status) for c in self.components]

    def _calling(self, comps) -> list[ca.Function]:
        """init, chunk and one-step functions whose units call ``comps``' (compiled)
        functions: an SX graph of the connections with a call node per unit function."""
        step = self._step_function(comps, ca.SX)
        return [self._init_function(comps, ca.SX), self._chunk_function(step, CHUNK),
                self._chunk_function(step, 1)]

    def is_compiled(self) -> bool:
        """Whether the composed library is in the cache (False without a C compiler)."""
        from cosim.toolchain import find_c_compiler

        return find_c_compiler() is not None and self._library_path().is_file()

    def _library_path(self) -> Path:
        from cosim.toolchain import compiler_identity

        ident = compiler_identity()
        if self._library is None or self._library[0] != ident:
            self._library = (ident, composed_key("fused", self._own(), self._optimise))
        return composed_library("fused", self._own(), self._optimise, key=self._library[1])  # where the cache is now

    def _own(self) -> list[ca.Function]:
        # the functions with the components' own inside: they key the composed library
        return [self._init, self._chunk, self._one]

    def composed(self, parts: Sequence[Part] | None = None) -> Compiled | None:
        """The functions as one library that calls each component's functions compiled
        once into a :class:`~cosim.master.engines.compiled.Part` of their own (shared by
        every system using the component, cached by content), called from the SX
        graph instead of expanded into it: the same operations on the same values, so the recordings do
        not change (tests/master/test_fused.py). ``parts``: compiled beforehand (one per
        unit, see :func:`prepare`). None without a C compiler."""
        def build():
            got = parts if parts is not None else compile_parts(self._component_functions())
            comps = [_Compiled(c, p) for c, p in zip(self.components, got)]
            return self._calling(comps), got

        from cosim.toolchain import find_c_compiler

        if find_c_compiler() is None:
            return None
        return composed_functions("fused", self._own(), build, self._optimise, target=self._library_path())

    @property
    def mode(self) -> str:
        """``compiled C`` or ``CasADi VM``."""
        return self.functions().mode

    def default_values(self) -> tuple[np.ndarray, np.ndarray]:
        """``P`` and ``UC`` of every unit's declared defaults."""
        p = np.concatenate([[v.start for v in c.parameters] for c in self.components] + [[]])
        uc = np.concatenate([[v.start for v in c.inputs] for c in self.components] + [[]])
        return p.astype(float), uc.astype(float)

    def values_of(self, start_values: Sequence[Mapping[str, float | str]]) -> tuple[np.ndarray, np.ndarray]:
        """``P`` and ``UC`` with ``start_values[i]`` (parameters and inputs by name) set on
        unit ``i`` over the defaults, checked and mapped as the in-process unit does
        (:func:`~cosim.master.units.inprocess.set_start_values`, the same messages)."""
        p, uc = self.default_values()
        if self._variables is None:
            self._variables = [unit_variables(c) for c in self.components]
        for u, (name, values) in enumerate(zip(self.schedule.unit_names, start_values)):
            if values:
                op, ou = self._offsets["np"], self._offsets["nu"]
                set_start_values(name, self.components[u], self._variables[u], values,
                                 p[op[u]:op[u + 1]], uc[ou[u]:ou[u + 1]])  # views: set in place
        return p, uc

    def _failure(self, codes: np.ndarray, t: float) -> StepError:
        """The failure of the first nonzero row of the step's ``codes`` column."""
        r = int(np.flatnonzero(codes)[0])
        row = self._rows[r]
        c = self.components[row.unit]
        h = self.experiment.step_size
        msg = status_message(c, int(codes[r]), t + (row.substep + 1) * (h / row.n_substeps))
        return StepError(self.schedule.unit_names[row.unit], t, status_name(_FMI_ERROR), msg)

    def run_batch(self, P: np.ndarray, UC: np.ndarray,
                  progress: Callable[[int, int], None] | None = None,
                  init_failure: Callable[[int], BaseException] | None = None,
                  sinks: Sequence[Sequence[Sink] | None] | None = None,
                  checkpointing=None, resume_from=None) -> list[Recording]:
        """Roll out ``B`` runs at once: ``P`` (n_p x B) and ``UC`` (n_u x B) columns.

        Returns one :class:`Recording` per run, each stopping at its own first failing
        step. A run whose initialisation fails raises ``init_failure(b)`` (default: a
        :class:`UnitError` naming the unit). ``sinks[b]``: where run ``b``'s points go,
        chunk by chunk (default: kept in memory). ``checkpointing``, ``resume_from``: a
        single run's checkpoints (:mod:`cosim.master.checkpoint`; state: X and V)."""
        P = np.asarray(P, dtype=float)
        # B from the columns given: with no parameters at all, -1 in a reshape is undefined
        B = P.shape[1] if P.ndim == 2 else P.size // max(1, len(self.parameters))
        P = P.reshape(len(self.parameters), B)
        UC = np.asarray(UC, dtype=float)
        UC = np.broadcast_to(UC.reshape(len(self.inputs), UC.shape[1] if UC.ndim == 2 else -1 if UC.size else 1),
                             (len(self.inputs), B)).copy()
        fns = self.functions()
        init, chunk, one = (fns[k] for k in ("fused_init", f"fused_chunk{CHUNK}", "fused_chunk1"))
        if B > 1:
            init, chunk, one = init.map(B), chunk.map(B), one.map(B)
        p_eff, X, V, codes0 = (np.asarray(a) for a in init(P, UC))
        codes0 = codes0.reshape(-1, B)
        for b in range(B):
            if codes0[:, b].any():
                if init_failure is not None:
                    raise init_failure(b)
                i = int(np.flatnonzero(codes0[:, b])[0])
                msg = status_message(self.components[i], int(codes0[i, b]), self.experiment.start_time)
                raise UnitError(f"{self.schedule.unit_names[i]}: initialisation failed: {msg}")
        exp = self.experiment
        n = exp.n_steps
        rec = self.schedule.record_slots
        recorders = [Recorder(self.schedule, exp, sinks[b] if sinks is not None else None)
                     for b in range(B)]
        # Column-major CasADi matrices (rows x B) are C-ordered numpy (B, rows) arrays.
        state = _Rollout(B, p_eff, X, V, UC, self.n_codes)
        session, k = self._session(B, checkpointing, resume_from, recorders), 0
        if session is not None and session.resuming:
            k = self._restore(session, state)
        else:
            first = state.V[:, rec]
            for b in range(B):
                recorders[b].add(first[b:b + 1])
        k_done = np.full(B, n)
        failures: list[StepError | None] = [None] * B
        alive = np.ones(B, dtype=bool)
        calls = {CHUNK: state.bind(chunk, CHUNK), 1: state.bind(one, 1)}
        while k < n:
            m = CHUNK if n - k >= CHUNK else 1
            # the chunk's times as Experiment.time(k), made per chunk: memory flat in n
            times = exp.start_time + np.arange(k, k + m) * exp.step_size
            v_all, codes = calls[m](times)
            points = v_all[:, :, rec]
            failing = alive & codes.any(axis=(1, 2)) if codes.any() else np.zeros(B, dtype=bool)
            for b in np.flatnonzero(alive):
                if failing[b]:  # the points before the first failing step
                    j = int(np.flatnonzero(codes[b].any(axis=1))[0])
                    recorders[b].add(points[b, :j])
                    k_done[b] = k + j
                    failures[b] = self._failure(codes[b, j], times[j])
                    alive[b] = False
                else:
                    recorders[b].add(points[b])
            k += m
            if progress is not None and (k % CHUNK == 0 or k == n):
                progress(k, n)
            if not alive.any():
                break
            if session is not None and k == session.next:
                session.save(k, (), {"X": state.X.copy(), "V": state.V.copy()})
        engine = f"fused ({fns.mode})"
        return [recorders[b].finish(failures[b], engine) for b in range(B)]

    # -- checkpoints: the state is X and V (P_eff and UC follow from the start again) -------
    def _session(self, B: int, checkpointing, resume_from, recorders):
        if checkpointing is None and resume_from is None:
            return None
        if B != 1:
            raise CheckpointError(f"checkpoints are of one run; this batch has {B}")
        # chunks start at multiples of CHUNK, so a checkpoint there leaves them unchanged
        return open_session(checkpointing, resume_from, "fused", self.schedule, self.experiment,
                            recorders[0], (), stride=CHUNK)

    @staticmethod
    def _restore(session, state: "_Rollout") -> int:
        k, saved = session.restore(())
        X, V = (np.asarray(saved[key], dtype=float) for key in ("X", "V"))
        if X.shape != state.X.shape or V.shape != state.V.shape:
            raise CheckpointError(f"checkpoint {session.resume_from.path}: its state has "
                                  f"{X.size} + {V.size} values, this system {state.X.size} + {state.V.size}")
        state.X[:], state.V[:] = X, V
        return k

    def rollout_function(self) -> ca.Function:
        """(P, UC) -> (V at every point [n_slots x (n + 1)], codes [n_codes x n]): the whole
        experiment as one differentiable MX function (for :meth:`gradient`). Rolled out
        as chunks of :data:`CHUNK` steps accumulated (the last chunk shorter): the same
        steps in the same order as one flat accumulation, built several times faster
        (10 000 steps: 0.25 s against 2.1 s, and its gradient 1.9 against 2.4 s)."""
        n = self.experiment.n_steps
        P = ca.MX.sym("P", len(self.parameters))
        UC = ca.MX.sym("UC", len(self.inputs))
        p_eff, X, V, _ = self._init(P, UC)
        exp = self.experiment
        T = ca.DM(exp.start_time + np.arange(n) * exp.step_size).T
        q, r = divmod(n, CHUNK)
        vs, codes = [V], []
        if q:
            roll = self._chunk.mapaccum("fused_rollout", q, [0, 1], [0, 1])
            X, V, v_all, c_all = roll(X, V, T[:, :q * CHUNK], ca.repmat(p_eff, 1, q), ca.repmat(UC, 1, q))
            X, V = X[:, q - 1], V[:, q - 1]
            vs.append(v_all)
            codes.append(c_all)
        if r:
            rest = self._step.mapaccum("fused_rollout_rest", r, [1, 2], [0, 1])
            _, v_rest, c_rest = rest(T[:, q * CHUNK:], X, V, ca.repmat(p_eff, 1, r), ca.repmat(UC, 1, r))
            vs.append(v_rest)
            codes.append(c_rest)
        return ca.Function("fused_rollout", [P, UC], [ca.horzcat(*vs), ca.horzcat(*codes)], ["P", "UC"], ["V", "codes"])

    def signals(self, V) -> dict[str, ca.MX]:
        """Recorded signal name -> its row of ``V`` (a symbolic or numeric slot matrix)."""
        return {name: V[int(slot), :] for name, slot in
                zip(self.schedule.record_names, self.schedule.record_slots)}

    def gradient(self, objective: Callable[[Mapping[str, ca.MX], np.ndarray], ca.MX],
                 parameters: Sequence[str], P: np.ndarray, UC: np.ndarray,
                 compile: bool = True) -> tuple[float, np.ndarray]:
        """The value of ``objective(signals, time)`` (a scalar of the recorded signals,
        each a 1 x (n + 1) row; ``time`` the communication points) at ``P``, ``UC`` and
        its gradient with respect to ``parameters`` (``unit.name``), by reverse mode
        through the whole rollout. A run that fails raises its :class:`StepError`."""
        rec = self.run_batch(P, UC)[0]
        if rec.failure is not None:
            raise rec.failure
        fn = self.gradient_function(objective, parameters, compile)
        value, grad = fn(np.asarray(P, float), np.asarray(UC, float))
        return float(value), np.asarray(grad).ravel()

    def gradient_function(self, objective, parameters: Sequence[str], compile: bool = True) -> ca.Function:
        """(P, UC) -> (objective, d objective / d parameters); see :meth:`gradient`."""
        idx = [self.index(n) for n in parameters]
        P = ca.MX.sym("P", len(self.parameters))
        UC = ca.MX.sym("UC", len(self.inputs))
        V, _ = self.rollout_function()(P, UC)
        exp = self.experiment
        time = exp.start_time + np.arange(exp.n_steps + 1) * exp.step_size
        J = objective(self.signals(V), time)
        g = ca.gradient(J, P)[idx]
        fn = ca.Function("fused_gradient", [P, UC], [J, g], ["P", "UC"], ["J", "grad"])
        if not compile:
            return fn
        return compiled_functions("fused_gradient", [fn])["fused_gradient"]



_SYSTEMS: "OrderedDict[tuple, FusedSystem]" = OrderedDict()  # the last few, by what they are made of
_SYSTEMS_KEPT = 16
_SYSTEMS_LOCK = threading.Lock()


def _fingerprint(value):
    """A hashable value equal for equal schedules, experiments and links (arrays by content)."""
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, (Schedule, Experiment)):
        return (type(value).__name__,) + tuple(_fingerprint(getattr(value, f.name)) for f in fields(value))
    if isinstance(value, (tuple, list)):
        return tuple(_fingerprint(v) for v in value)
    return value


def system_of(components: Sequence[Component], schedule: Schedule, experiment: Experiment,
              initial_links: Sequence[Link] = ()) -> FusedSystem:
    """The :class:`FusedSystem` of these parts, built once per process: the same
    component objects (components are immutable and loaded once per process) on an equal
    schedule, experiment and initial links give the system built before, with its
    compiled functions (:func:`cosim.scenario.execute.compile_fused` builds the systems
    that the runs then step)."""
    key = (tuple(map(id, components)), _fingerprint(schedule), _fingerprint(experiment),
           tuple(initial_links))
    with _SYSTEMS_LOCK:
        hit = _SYSTEMS.get(key)
        if hit is not None:
            _SYSTEMS.move_to_end(key)
            return hit
    system = FusedSystem(components, schedule, experiment, initial_links)
    with _SYSTEMS_LOCK:  # the system holds its components: their ids stay theirs
        _SYSTEMS[key] = system
        while len(_SYSTEMS) > _SYSTEMS_KEPT:
            _SYSTEMS.popitem(last=False)
    return system


class Preparation:
    """Systems compiled into the cache as they are handed in (:meth:`add`), each
    distinct component once, the compilers concurrent (one per core): a component's part
    compiles while the next variant's components are still being derived in this
    thread; :meth:`finish` then compiles every system's own code and waits. Nothing is
    compiled for systems already cached."""

    def __init__(self) -> None:
        from concurrent.futures import ThreadPoolExecutor

        from cosim.master.engines.compiled import compile_workers

        self._pool = ThreadPoolExecutor(compile_workers())
        self._parts: dict[tuple[int, ...], object] = {}  # by the functions' ids: futures of Parts
        self._systems: list[tuple[FusedSystem, list]] = []

    def add(self, system: FusedSystem) -> None:
        if system.is_compiled():
            return
        futures = []
        for group in system._component_functions():
            key = tuple(map(id, group))
            if key not in self._parts:
                self._parts[key] = self._pool.submit(lambda g=group: compile_parts([g])[0])
            futures.append(self._parts[key])
        self._systems.append((system, futures))

    def finish(self) -> None:
        """Compile the systems' own code once their parts are in; the first error raised."""
        try:
            # submitted after every part: a system's job never waits on a part queued behind it
            jobs = [self._pool.submit(lambda s=s, f=f: s.composed([x.result() for x in f]))
                    for s, f in self._systems]
            for job in jobs:
                job.result()
        finally:
            self.cancel()

    def cancel(self) -> None:
        """Drop what has not started; wait for the compilers running (their files are
        written atomically either way)."""
        self._pool.shutdown(wait=True, cancel_futures=True)


def prepare(systems: Sequence[FusedSystem]) -> None:
    """Compile ``systems`` into the cache together (:class:`Preparation`), as their first
    runs would one after the other but each distinct component once and the compilers
    concurrent. Nothing is compiled without a C compiler or for systems already cached."""
    from cosim.toolchain import find_c_compiler

    if find_c_compiler() is None:
        return
    prep = Preparation()
    for s in systems:
        prep.add(s)
    prep.finish()


def fused_system(units: Sequence[Unit], schedule: Schedule, experiment: Experiment,
                 initial_links: Sequence[Link] = ()) -> FusedSystem:
    """The :class:`FusedSystem` of ``units``, each asked for its CasADi component
    (:meth:`~cosim.master.unit.Unit.casadi_component`); a unit without one raises
    :class:`UnitError` naming it."""
    comps = []
    for u in units:
        c = u.casadi_component()
        if c is None:
            raise UnitError(f"{u.name}: the fused engine composes CasADi components; "
                            f"this unit ({u.backend}) has none")
        comps.append(c)
    return system_of(comps, schedule, experiment, initial_links)


class FusedEngine(Engine):
    """Every unit a CasADi component: one compiled step map (see the module docstring)."""

    name = "fused"
    unit_backend = "inprocess"
    moves_text = False

    @classmethod
    def problem(cls, units: Sequence[UnitKind]) -> str | None:
        for name, is_component, backend, isolated in units:
            if isolated:
                return f"unit {name!r} runs isolated in a child process; the fused engine composes CasADi components"
            if not is_component:
                return f"unit {name!r} is an FMU given by path; the fused engine composes CasADi components only"
            if backend == "fmu":
                return f"unit {name!r} asks for backend 'fmu'; the fused engine runs CasADi definitions in-process"
        return None

    def simulate(self, units, schedule, experiment, start_values=None, initial_links=(),
                 progress=None, sinks=None, checkpointing=None, resume_from=None) -> Recording:
        try:
            system = fused_system(units, schedule, experiment, initial_links)
            P, UC = system.values_of(start_values or [{} for _ in units])

            def init_failure(_b: int) -> BaseException:
                # the Python initialisation raises the same error with its own words
                try:
                    start(units, schedule, experiment, start_values, initial_links)
                except (UnitError, StepError) as exc:
                    return exc
                return UnitError("initialisation failed in the fused engine but not in the Python loop")

            return system.run_batch(P[:, None], UC[:, None], progress, init_failure,
                                    None if sinks is None else [sinks], checkpointing, resume_from)[0]
        finally:
            for u in units:
                u.close()
