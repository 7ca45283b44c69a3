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
rollout's, so they equal ``run_batch`` (to rounding; bit for bit in practice). The
cost is about ``1 + n_dir`` rollouts, whatever the length of the run; only the graph
of one step is generated.

``threads`` > 1 splits the directions into that many groups evaluated in parallel by
CasADi's thread map (CasADi's Python calls hold the GIL: Python threads would not run
together); each group recomputes the nominal run, so ``threads`` groups cost
``threads + n_dir`` rollouts spread over ``threads`` cores.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from cosim.master.engines.compiled import Compiled, compiled_functions
from cosim.master.engines.fused import CHUNK, FusedSystem

__all__ = ["Sensitivity", "SensitivityRun"]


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

    def __init__(self, system: FusedSystem, n_dir: int, threads: int = 1) -> None:
        if n_dir < 1:
            raise ValueError("a sensitivity needs at least one direction")
        self.system = system
        self.n_dir = n_dir
        self.threads = max(1, min(int(threads), n_dir))
        # directions of each thread's group: as even as possible (the first groups one more)
        base, extra = divmod(n_dir, self.threads)
        self.groups = [base + (1 if g < extra else 0) for g in range(self.threads)]
        self._fns: Compiled | None = None
        self._calls = None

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
            fns = [self._init_function()]
            for n in sorted(set(self.groups)):
                fns += [self._chunk_function(n, CHUNK), self._chunk_function(n, 1)]
            self._fns = compiled_functions("sensitivity", fns, compile=compile)
        return self._fns

    @property
    def mode(self) -> str:
        return self.functions().mode

    def _chunk_calls(self):
        """``m -> function`` over every group at once (a thread map where the groups are
        of one size, else the groups one after the other)."""
        if self._calls is None:
            fns = self.functions()
            calls = {}
            for m in (CHUNK, 1):
                if self.threads > 1 and len(set(self.groups)) == 1:
                    f = fns[f"sens_chunk{self.groups[0]}_{m}"]
                    calls[m] = ("map", f.map(self.threads, "thread", self.threads))
                else:
                    calls[m] = ("each", [fns[f"sens_chunk{n}_{m}"] for n in self.groups])
            self._calls = calls
        return self._calls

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
        ns = v0.size
        V = np.empty((n + 1, ns))
        dV = np.empty((n + 1, ns, self.n_dir))
        V[0] = v0
        dV[0] = jv @ dP
        if codes0.any():
            return SensitivityRun(V[:1], dV[:1], 0)
        dPe = jp @ dP                     # d P_eff in every direction: constant along the run
        cuts = np.cumsum([0] + self.groups)
        parts = [slice(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:])]
        X = [x0] * self.threads
        Vs = [v0] * self.threads
        dX = [(jx @ dP)[:, g] for g in parts]
        dVs = [dV[0][:, g] for g in parts]
        dPs = [dPe[:, g] for g in parts]
        times = exp.start_time + np.arange(n) * exp.step_size  # as Experiment.time(k)
        calls = self._chunk_calls()
        k = 0
        while k < n:
            m = CHUNK if n - k >= CHUNK else 1
            kind, fn = calls[m]
            T = times[k:k + m].reshape(1, m)
            if kind == "map":
                g = self.threads
                res = fn(np.column_stack(X), np.column_stack(Vs), np.hstack(dX), np.hstack(dVs),
                         np.tile(T, (1, g)), p_eff, UC, np.hstack(dPs))
                res = [np.asarray(r, dtype=float) for r in res]
                w = [r.shape[1] // g for r in res]
                res = [[r[:, i * wi:(i + 1) * wi] for r, wi in zip(res, w)] for i in range(g)]
            else:
                res = [[np.asarray(r, dtype=float) for r in f(X[i], Vs[i], dX[i], dVs[i], T, p_eff, UC, dPs[i])]
                       for i, f in enumerate(fn)]
            for i, (x_end, v_end, dx_end, dv_end, _, _, _) in enumerate(res):
                X[i], Vs[i], dX[i], dVs[i] = x_end.ravel(), v_end.ravel(), dx_end, dv_end
            v_all, codes = res[0][4], res[0][6]
            V[k + 1:k + m + 1] = v_all.T
            for i, g in enumerate(parts):
                nd = self.groups[i]
                # columns of dV_all: step j, direction d at j * nd + d
                dV[k + 1:k + m + 1, :, g] = res[i][5].reshape(ns, m, nd).transpose(1, 0, 2)
            if codes.any():
                j = int(np.flatnonzero(codes.any(axis=0))[0])
                return SensitivityRun(V[:k + j + 2], dV[:k + j + 2], k + j)
            k += m
        return SensitivityRun(V, dV, None)
