"""Solving a :class:`~cosim.fit.problem.FitProblem`: trust-region least squares from
several starts, then the Gauss-Newton covariance and what the data cannot identify.

* :func:`fit` runs scipy's ``least_squares`` (method ``trf``: trust-region reflective,
  bounds in optimisation space, the section's ``loss`` and ``f_scale``, ``x_scale="jac"``)
  with the compiled residuals and their exact Jacobian, from the nominal point and then
  from points drawn uniformly in the bounds of z (log-uniform for log parameters) with the
  section's seed; each start may use ``max_evaluations`` residual evaluations. A point
  whose run fails (a unit status other than 0, or residuals that are not finite or above it) gets residuals of
  :data:`FAILED_RESIDUAL` each and a zero Jacobian, so the trust region shrinks back; the
  start's record counts such points.
* :func:`covariance`: ``cov_z = s^2 (J^T J)^-1`` with ``s^2 = sum r^2 / (N - n_p)`` at the
  best point (J in optimisation space; singular values below the rank tolerance are
  raised to it, so an unidentifiable direction shows as a huge variance, not a crash),
  then ``cov_p = D cov_z D`` with ``D = diag(dp/dz)`` (``p`` for log parameters: the
  delta method). With a robust loss this is the covariance of the plain least-squares
  linearisation at the robust optimum.
* :func:`identifiability`: one warning per parameter whose relative standard error
  exceeds the section's bound, whose Jacobian column is zero, or whose correlation with
  another exceeds ``max_correlation`` in magnitude (naming the other).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from cosim.fit.problem import FitProblem

__all__ = ["FitResult", "fit", "covariance", "identifiability", "FAILED_RESIDUAL", "Evaluator"]

#: each residual of a point whose run failed; a residual this large also counts as a
#: failure (a diverging run: its squares would overflow inside scipy)
FAILED_RESIDUAL = 1e100


class Evaluator:
    """The problem's compiled functions as scipy wants them: ``fun(z) -> r`` (no
    derivatives) and ``jac(z) -> J``, counting calls and points whose run failed, and
    keeping the best point by plain cost 0.5 |r|^2."""

    def __init__(self, problem: FitProblem, budget: int | None = None) -> None:
        self.problem = problem
        self.n = problem.n_residuals
        self._r, self._j = problem.residuals(), problem.jacobian()
        self.nfev = self.njev = self.failed = 0
        self.budget = budget
        self.best = (np.inf, None)
        self.trace: list[tuple[int, float, float]] = []  # (evaluations so far, best cost, perf_counter)
        self.last: tuple | None = None  # (z, r, J, ok) of the last Jacobian

    def _check(self, r, failed) -> tuple[np.ndarray, bool]:
        r = np.asarray(r, dtype=float).ravel()
        ok = not np.asarray(failed).any() and bool(np.all(np.abs(r) < FAILED_RESIDUAL))
        if not ok:
            self.failed += 1
            return np.full(self.n, FAILED_RESIDUAL), False
        return r, True

    def _keep(self, z, r) -> None:
        cost = 0.5 * float(r @ r)
        if cost < self.best[0]:
            self.best = (cost, np.array(z, dtype=float))
        self.trace.append((self.nfev + self.njev, self.best[0], time.perf_counter()))

    def fun(self, z) -> np.ndarray:
        self.nfev += 1
        r, failed = self._r(z)
        r, ok = self._check(r, failed)
        if ok:
            self._keep(z, r)
        return r

    def jac(self, z) -> np.ndarray:
        self.njev += 1
        r, J, failed = self._j(z)
        r, ok = self._check(r, failed)
        J = np.asarray(J, dtype=float).reshape(self.n, len(z))
        self.last = (np.array(z, dtype=float), r, J, ok)  # the covariance at the optimum reuses it
        if not ok:
            return np.zeros((self.n, len(z)))
        self._keep(z, r)
        return J

    def at(self, z) -> tuple[np.ndarray, np.ndarray, bool]:
        """``(r, J, ok)`` at ``z`` (not counted; the last Jacobian's if it was at ``z``)."""
        if self.last is not None and np.array_equal(self.last[0], z):
            return self.last[1], self.last[2], self.last[3]
        r, J, failed = self._j(z)
        r = np.asarray(r, dtype=float).ravel()
        ok = not np.asarray(failed).any() and bool(np.all(np.abs(r) < FAILED_RESIDUAL))
        return r, np.asarray(J, dtype=float).reshape(self.n, len(z)), ok

    def cost_at(self, z) -> float:
        """``0.5 |r|^2`` at ``z`` by the residuals alone (not counted); inf if the run fails."""
        r, failed = self._r(z)
        r = np.asarray(r, dtype=float).ravel()
        ok = not np.asarray(failed).any() and bool(np.all(np.abs(r) < FAILED_RESIDUAL))
        return 0.5 * float(r @ r) if ok else np.inf


@dataclass
class FitResult:
    """What :func:`fit` found, in parameter space unless named ``_z``."""

    names: tuple[str, ...]
    estimates: np.ndarray
    z: np.ndarray
    std_errors: np.ndarray
    correlation: np.ndarray
    cost: float                 # 0.5 sum r^2 at the estimates
    cost_initial: float         # the same at the nominal point
    s2: float                   # residual variance sum r^2 / (N - n_p)
    n_residuals: int
    rank: int                   # of the Jacobian at the estimates
    residuals: np.ndarray
    jacobian: np.ndarray
    evaluations: dict[str, int]
    wall_s: float
    starts: list[dict] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    ok: bool = True             # the estimates' run succeeded


def covariance(J: np.ndarray, r: np.ndarray, n_p: int) -> tuple[np.ndarray, float, int]:
    """``(cov_z, s^2, rank)``; see the module docstring."""
    N = r.size
    s2 = float(r @ r) / max(N - n_p, 1)
    _, S, Vt = np.linalg.svd(J, full_matrices=False)
    tol = (S[0] if S.size else 0.0) * max(J.shape) * np.finfo(float).eps
    rank = int(np.sum(S > tol))
    S = np.maximum(S, tol if tol > 0 else np.finfo(float).tiny)
    cov = s2 * (Vt.T / S**2) @ Vt
    return cov, s2, rank


def identifiability(names, estimates, std, corr, J, max_rse: float, max_corr: float) -> list[str]:
    """Warnings naming each parameter the data cannot identify (module docstring)."""
    out = []
    zero = ~np.any(J != 0, axis=0)
    for i, n in enumerate(names):
        if zero[i]:
            out.append(f"{n}: the residuals do not depend on it (its Jacobian column is zero: the compared "
                       f"signals do not see it, or only through a quantiser or a switch)")
            continue
        rse = std[i] / abs(estimates[i]) if estimates[i] != 0 else np.inf
        if not rse <= max_rse:
            out.append(f"{n}: relative standard error {rse:.3g} above {max_rse:g}: the data do not determine it")
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            if not (zero[i] or zero[j]) and abs(corr[i, j]) > max_corr:
                out.append(f"{names[i]} and {names[j]}: correlation {corr[i, j]:+.4f} (|c| above {max_corr:g}): "
                           f"the data determine a combination of them, not each")
    return out


def _starts(problem: FitProblem, n: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    lo, hi = problem.bounds_z()
    z0 = problem.nominal_z()
    out = [z0]
    finite = np.isfinite(lo) & np.isfinite(hi)
    for _ in range(n - 1):
        z = z0.copy()
        draw = lo + rng.random(len(lo)) * np.where(finite, hi - lo, 0.0)
        z[finite] = draw[finite]
        out.append(z)
    return out


def _inside(z, lo, hi) -> np.ndarray:
    """``z`` moved strictly inside the bounds (trf starts at an interior point)."""
    span = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
    return np.clip(z, lo + 1e-10 * span, hi - 1e-10 * span)


def fit(problem: FitProblem, starts: int | None = None, max_evaluations: int | None = None,
        method: str = "exact") -> FitResult:
    """Least squares from several starts (see the module docstring). ``method``
    ``"exact"`` uses the compiled Jacobian; ``"2-point"``/``"3-point"`` scipy's finite
    differences (the benchmark's baseline)."""
    from scipy.optimize import least_squares

    spec = problem.spec
    starts = starts or spec.starts
    budget = max_evaluations or spec.max_evaluations
    t0 = time.perf_counter()
    lo, hi = problem.bounds_z()
    z_nominal = _inside(problem.nominal_z(), lo, hi)
    total = {"residuals": 0, "jacobians": 0, "failed": 0}
    records, best = [], (np.inf, z_nominal)
    cost_initial = Evaluator(problem).cost_at(z_nominal)
    for k, z_start in enumerate(_starts(problem, starts, spec.seed)):
        ev = Evaluator(problem)
        z_start = _inside(z_start, lo, hi)
        jac = ev.jac if method == "exact" else method
        res = least_squares(ev.fun, z_start, jac=jac, bounds=(lo, hi), method="trf", loss=spec.loss,
                            f_scale=spec.f_scale, x_scale="jac", max_nfev=budget)
        total["residuals"] += ev.nfev
        total["jacobians"] += ev.njev
        total["failed"] += ev.failed
        message = str(res.message)
        if res.status <= 0:
            message = f"did not converge: {message}"
        if not np.isfinite(ev.best[0]):
            message = (f"no point tried runs: the start's run fails ({ev.failed} evaluations given residuals "
                       f"of {FAILED_RESIDUAL:g})")
        elif ev.failed:
            message += f" ({ev.failed} evaluations hit a failing run and were given residuals of {FAILED_RESIDUAL:g})"
        records.append({"start": dict(zip(problem.names, problem.p_of(z_start).tolist())),
                        "cost": ev.best[0], "residual_evaluations": ev.nfev, "jacobian_evaluations": ev.njev,
                        "failed_evaluations": ev.failed, "status": int(res.status), "message": message})
        if ev.best[0] < best[0]:
            best, final = ev.best, ev
    if not np.isfinite(best[0]):
        final = Evaluator(problem)
    r, J, ok = final.at(best[1])
    n_p = len(problem.free)
    cov_z, s2, rank = covariance(J, r, n_p)
    p = problem.p_of(best[1])
    d = np.array([pi if f.log else 1.0 for f, pi in zip(problem.free, p)])
    std_z = np.sqrt(np.maximum(np.diag(cov_z), 0.0))
    std = d * std_z
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov_z / np.outer(std_z, std_z)
    corr[~np.isfinite(corr)] = 0.0
    np.fill_diagonal(corr, 1.0)
    corr = np.clip(corr, -1.0, 1.0)
    warnings = identifiability(problem.names, p, std, corr, J, spec.max_relative_std_error, spec.max_correlation)
    if rank < n_p:
        warnings.append(f"the Jacobian at the estimates has rank {rank} of {n_p}: some combination of the "
                        f"parameters does not change the residuals")
    if not ok or not np.isfinite(best[0]):
        warnings.append("no start reached a point whose runs succeed; the estimates are the nominal values")
    return FitResult(problem.names, p, best[1], std, corr, 0.5 * float(r @ r),
                     cost_initial, s2, r.size, rank, r, J,
                     total, time.perf_counter() - t0, records, warnings, ok)
