"""Forward sensitivities of a fused rollout: the recorded signals and their derivatives
with respect to a few directions in parameter space, chunk by chunk.

A :class:`Sensitivity` of a :class:`~cosim.master.engines.fused.FusedSystem` and
``n_dir`` directions compiles two small functions (C generated once per system and
direction count, cached by content as the fused rollout is; measured data never enter
them):

* ``init(P, UC) -> (P_eff, X0, V0, codes, dP_eff/dP, dX0/dP, dV0/dP)``: the system's
  initialisation and its Jacobian in ``P`` (initial links make ``P_eff``, states and
  slots depend on parameters);
* ``chunk(X, V, dX, dV, T, P, UC, dP) -> (X_end, V_end, dX_end, dV_end, V_all, dV_all,
  codes)``: :data:`~cosim.master.engines.fused.CHUNK` fused steps accumulated
  (``mapaccum``), each step ``(t, X, V, P, UC) -> (X', V', codes)`` with its forward
  derivative ``dX' = f_X dX + f_V dV + f_P dP`` (same for ``V'``) in the ``n_dir``
  directions; ``dP`` (``n_p x n_dir``: d P_eff / d direction) is constant along the run.

:meth:`Sensitivity.rollout` drives them from numpy, as
:meth:`~cosim.master.engines.fused.FusedSystem.run_batch` does, and returns every slot
value and its derivatives at every communication point, stopping at the first step
whose status is not 0. The nominal values are the same SX operations as the fused
rollout's, so they equal ``run_batch`` (to rounding; bit for bit in practice). Only
the graph of one step is generated; its C is compiled at :data:`OPTIMISE` (seconds,
where ``-O2`` takes minutes on a step of the rig with a few directions).

The directions are split into equal groups of at most ``group`` (the last padded with
zero directions), one compiled function of ``group`` directions mapped over the groups:
the C of a step with many directions is one long function whose compile time grows
faster than its length (6 directions of the rig: about 20 s at -O0, 3 directions 4.5 s),
while each group only recomputes the nominal step once more.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from cosim.master.engines.compiled import Compiled, compiled_functions
from cosim.master.engines.fused import CHUNK, FusedSystem

__all__ = ["Sensitivity", "SensitivityRun", "OPTIMISE", "GROUP"]

#: the C compiler's optimisation level for the sensitivity library
OPTIMISE = "-O0"
#: directions per compiled step function at most
GROUP = 3


@dataclass(frozen=True)
class SensitivityRun:
    """Slot values ``V`` (``n_points x n_slots``) and their derivatives ``dV``
    (``n_points x n_slots x n_dir``) at the communication points reached; ``failed`` the
    index of the first step whose status was not 0 (None: the run finished)."""

    V: np.ndarray
    dV: np.ndarray
    failed: int | None


class Sensitivity:
    """See the module docstring."""

    def __init__(self, system: FusedSystem, n_dir: int, group: int = GROUP) -> None:
        if n_dir < 1 or group < 1:
            raise ValueError("a sensitivity needs at least one direction")
        self.system = system
        self.n_dir = n_dir
        self.groups = -(-n_dir // group)  # the number of groups
        # equal groups (CasADi's map calls one function): the last padded with zero directions
        self.group = -(-n_dir // self.groups)
        self._fns: Compiled | None = None
        self._bound = None

    # -- the symbolic pieces ----------------------------------------------------------
    def _init_function(self) -> ca.Function:
        s = self.system
        init = s.init_function()
        S = ca.SX if init.is_a("SXFunction") else ca.MX
        P = S.sym("P", init.numel_in(0))
        UC = S.sym("UC", init.numel_in(1))
        p_eff, x0, v0, codes = init(P, UC)
        return ca.Function("sens_init", [P, UC],
                           [p_eff, x0, v0, codes, ca.jacobian(p_eff, P), ca.jacobian(x0, P), ca.jacobian(v0, P)],
                           ["P", "UC"], ["P_eff", "X0", "V0", "codes", "dP_eff", "dX0", "dV0"])

    def _step_function(self, n_dir: int) -> ca.Function:
        f = self.system.step_function()
        S = ca.SX if f.is_a("SXFunction") else ca.MX
        nx, ns, n_p, nu = (f.numel_in(i) for i in (1, 2, 3, 4))
        t, X, V, P, UC = S.sym("t"), S.sym("X", nx), S.sym("V", ns), S.sym("P", n_p), S.sym("UC", nu)
        dX, dV, dP = S.sym("dX", nx, n_dir), S.sym("dV", ns, n_dir), S.sym("dP", n_p, n_dir)
        x_next, v_next, codes = f(t, X, V, P, UC)
        # forward mode, one seed column per direction: J [dX; dV; dP] without forming J
        d = ca.jtimes(ca.vertcat(x_next, v_next), ca.vertcat(X, V, P), ca.vertcat(dX, dV, dP))
        return ca.Function("sens_step", [t, X, V, P, UC, dX, dV, dP],
                           [x_next, v_next, codes, d[:nx, :], d[nx:, :]],
                           ["t", "X", "V", "P", "UC", "dX", "dV", "dP"],
                           ["X_next", "V_next", "codes", "dX_next", "dV_next"])

    def _chunk_function(self, n_dir: int, m: int) -> ca.Function:
        f = self._step_function(n_dir)
        roll = f.mapaccum(f"sens_roll{n_dir}_{m}", m, [1, 2, 5, 6], [0, 1, 3, 4])
        ins = [ca.MX.sym(f.name_in(i), f.size_in(i)) for i in range(f.n_in())]
        t_row = ca.MX.sym("T", 1, m)
        _, X, V, P, UC, dX, dV, dP = ins
        xs, vs, codes, dxs, dvs = roll(t_row, X, V, ca.repmat(P, 1, m), ca.repmat(UC, 1, m), dX, dV,
                                       ca.repmat(dP, 1, m))
        last = slice((m - 1) * n_dir, m * n_dir)
        return ca.Function(f"sens_chunk{n_dir}_{m}", [X, V, dX, dV, t_row, P, UC, dP],
                           [xs[:, m - 1], vs[:, m - 1], dxs[:, last], dvs[:, last], vs, dvs, codes],
                           ["X", "V", "dX", "dV", "T", "P", "UC", "dP"],
                           ["X_end", "V_end", "dX_end", "dV_end", "V_all", "dV_all", "codes"])

    # -- evaluation ------------------------------------------------------------------
    def functions(self, compile: bool = True) -> Compiled:
        """The compiled functions (the VM without a C compiler or with ``compile=False``)."""
        if self._fns is None:
            fns = [self._init_function(), self._chunk_function(self.group, CHUNK),
                   self._chunk_function(self.group, 1)]
            # -O0: gcc's register allocation over one step's thousands of live values takes
            # minutes at -O1/-O2 (100 s for the rig, 3 directions) for a 2x faster step
            self._fns = compiled_functions("sensitivity", fns, compile=compile, optimise=OPTIMISE)
        return self._fns

    @property
    def mode(self) -> str:
        return self.functions().mode

    def _bind(self):
        """The chunk functions (mapped over the groups) bound once to numpy buffers.
        A CasADi (rows x cols) matrix is a C-ordered numpy (cols, rows) array; the mapped
        arguments are horizontal concatenations, so the group is the leading axis."""
        if self._bound is not None:
            return self._bound
        fns = self.functions()
        f1 = fns[f"sens_chunk{self.group}_{CHUNK}"]
        g, nd = self.groups, self.group
        nx, ns, n_p, nu = f1.numel_in(0), f1.numel_in(1), f1.numel_in(5), f1.numel_in(6)
        nc = f1.size_out(6)[0]
        state = {"X": np.zeros((g, nx)), "V": np.zeros((g, ns)), "dX": np.zeros((g, nd, nx)),
                 "dV": np.zeros((g, nd, ns)), "P": np.zeros((g, n_p)), "UC": np.zeros((g, nu)),
                 "dP": np.zeros((g, nd, n_p))}
        bound = {"state": state, "calls": {}}
        for m in (CHUNK, 1):
            f = fns[f"sens_chunk{nd}_{m}"]
            if g > 1:
                f = f.map(g)
            T = np.zeros((g, m))
            outs = (np.zeros((g, nx)), np.zeros((g, ns)), np.zeros((g, nd, nx)), np.zeros((g, nd, ns)),
                    np.zeros((g, m, ns)), np.zeros((g, m, nd, ns)), np.zeros((g, m, nc)))
            args = (state["X"], state["V"], state["dX"], state["dV"], T, state["P"], state["UC"], state["dP"])
            buf, trigger = f.buffer()
            for i, a in enumerate(args):
                buf.set_arg(i, memoryview(a))
            for i, r in enumerate(outs):
                buf.set_res(i, memoryview(r))
            bound["calls"][m] = (buf, trigger, T, outs)  # buf holds raw pointers: keep all alive
        self._bound = bound
        return bound

    def rollout(self, P: np.ndarray, UC: np.ndarray, dP: np.ndarray) -> SensitivityRun:
        """Roll out from parameters ``P`` and inputs ``UC`` with ``dP`` (``n_p x n_dir``:
        the derivative of ``P`` in each direction); see :class:`SensitivityRun`."""
        s = self.system
        P = np.asarray(P, dtype=float).ravel()
        UC = np.asarray(UC, dtype=float).ravel()
        dP = np.asarray(dP, dtype=float).reshape(P.size, self.n_dir)
        out = self.functions()["sens_init"](P, UC)
        p_eff, x0, v0, codes0 = (np.asarray(a, dtype=float).ravel() for a in out[:4])
        jp, jx, jv = (np.asarray(ca.DM(a).full(), dtype=float) for a in out[4:])
        exp = s.experiment
        n = exp.n_steps
        ns, nd, g = v0.size, self.n_dir, self.groups
        V = np.empty((n + 1, ns))
        dV = np.empty((n + 1, ns, nd))
        V[0] = v0
        dV[0] = jv @ dP
        if codes0.any():
            return SensitivityRun(V[:1], dV[:1], 0)
        pad = np.zeros((P.size, g * self.group))
        pad[:, :nd] = dP
        b = self._bind()
        st = b["state"]
        st["X"][:] = x0
        st["V"][:] = v0
        # directions d = group * self.group + j; a C-ordered (g, group, rows) array
        st["dX"][:] = (jx @ pad).T.reshape(g, self.group, -1)
        st["dV"][:] = (jv @ pad).T.reshape(g, self.group, -1)
        st["dP"][:] = (jp @ pad).T.reshape(g, self.group, -1)  # d P_eff: constant along the run
        st["P"][:] = p_eff
        st["UC"][:] = UC
        times = exp.start_time + np.arange(n) * exp.step_size  # as Experiment.time(k)
        k = 0
        while k < n:
            m = CHUNK if n - k >= CHUNK else 1
            _, trigger, T, (x_end, v_end, dx_end, dv_end, v_all, dv_all, codes) = b["calls"][m]
            T[:] = times[k:k + m]
            trigger()
            st["X"][:], st["V"][:], st["dX"][:], st["dV"][:] = x_end, v_end, dx_end, dv_end
            V[k + 1:k + m + 1] = v_all[0]
            # (g, m, group, ns) -> (m, ns, directions)
            dV[k + 1:k + m + 1] = dv_all.transpose(1, 3, 0, 2).reshape(m, ns, g * self.group)[:, :, :nd]
            if codes[0].any():
                j = int(np.flatnonzero(codes[0].any(axis=1))[0])
                return SensitivityRun(V[:k + j + 2], dV[:k + j + 2], k + j)
            k += m
        return SensitivityRun(V, dV, None)
