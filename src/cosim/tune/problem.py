"""The tuning problem of one variant: objective and constraints through the fused loop.

:class:`TuneProblem` builds, from a scenario's ``tune:`` section and one variant, the
CasADi function ``z -> (J, dJ/dz, g, dg/dz, failed)`` where ``z`` are the free
parameters in optimisation space (log of the value where ``log: true``), ``J`` the
objective (sum of weight x metric on each case, the cases summed or their worst taken),
``g`` the constrained metrics on every case, and ``failed`` whether any case's run hit a
non-zero status (the arm leaving its workspace). Every case is the whole fused rollout
(:class:`cosim.master.engines.fused.FusedSystem`), differentiated in reverse mode; the metrics
are the scenario's own (:func:`cosim.report.metrics.metric_symbolic`), evaluated on the
exact loop.

Where the loop is not smooth the gradient is CasADi's derivative of the branch taken:
``sign(s)`` in cmac_smc contributes 0 (its derivative almost everywhere), a saturated
torque or a projected CMAC weight contributes 0 through the clipped entries, ``max`` and
``max_abs`` differentiate the sample attaining the maximum, and ``worst`` the worst case.
The optimiser thus sees a piecewise-smooth function; the tests show it converges.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from cosim.errors import CosimError
from cosim.master.engines.compiled import compiled_functions
from cosim.report.metrics import metric_symbolic
from cosim.scenario.batch import FusedVariant, fused_variant
from cosim.scenario.located import Problem, ScenarioError
from cosim.scenario.overrides import RunOptions, apply_options
from cosim.scenario.schema import Scenario, TuneParameter
from cosim.scenario.tune_section import bounds_problem, check_tune_bounds, declared_values

__all__ = ["TuneProblem", "TuneError", "tune_problem", "QUICK_COMPILE_STEPS", "LONG_OPTIMISE"]


#: rollouts of at most this many steps (over the cases) are compiled at -O0: at 400 steps
#: -O2 took 19-36 s to compile against 2-6 s at -O0, for 15 against 38 ms an evaluation, with
#: bit-identical results (bench/bench_tune_compile.py); longer tunes are dominated by their
#: evaluations and get :data:`LONG_OPTIMISE`
QUICK_COMPILE_STEPS = 2000
#: the level of long rollouts: tuned_nominal's 10 000-step gradient compiled in 20 s of CPU
#: at -O1 against 26 s at -O2 and evaluated as fast (0.52 against 0.65 s; -O0: 3.4 s and
#: 1.1 s), the same bits at every level
LONG_OPTIMISE = "-O1"


class TuneError(CosimError, ValueError):
    """A tuning problem that cannot be set up or solved (names the variant and why)."""


@dataclass(frozen=True)
class _Free:
    name: str
    index: int
    lower: float
    upper: float
    log: bool
    nominal: float

    def to_z(self, p):
        return np.log(p) if self.log else p

    def to_p(self, z):
        return np.exp(z) if self.log else z


class TuneProblem:
    """See the module docstring; ``evaluate(z)`` is the compiled function."""

    def __init__(self, scenario: Scenario, variant: str, fv: FusedVariant) -> None:
        spec = scenario.tune
        self.scenario, self.variant, self.spec, self.fv = scenario, variant, spec, fv
        system = fv.system
        self.declared = declared_values(scenario, variant)
        self.free = tuple(self._free(p) for p in spec.parameters_of(variant))
        if not self.free:
            raise TuneError(f"variant {variant!r} has no free parameters under tune.parameters "
                            f"(tuned variants: {', '.join(v for v, _ in spec.parameters) or 'none'})")
        self.cases = tuple(c.name for c in spec.cases)
        self.case_P = []
        for case in spec.cases:
            p = fv.P.copy()
            for name, value in case.values:  # checked as any value set on a parameter
                p[system.index(name)] = fv.check(name, value, str(case.where) if case.where.file else
                                                 f"tune.cases.{case.name}")
            self.case_P.append(p)
        self.constraints = spec.constraints
        self._function = None
        self._forward = None

    def _free(self, p: TuneParameter) -> _Free:
        try:
            i = self.fv.system.index(p.name)
        except CosimError:
            raise ScenarioError(Problem(p.where, f"variant {self.variant!r} has no parameter {p.name!r}")) from None
        nominal = float(self.fv.P[i])  # where the first start begins (a tuned value included)
        try:
            lower, upper = p.bounds(self.declared.get(p.name, nominal))  # bounds: not from a tuned value
            var = self.fv.variables.get(p.name)
            why = var and bounds_problem(p, var, self.declared.get(p.name, nominal))
        except ValueError as exc:
            raise ScenarioError(Problem(p.where, str(exc))) from None
        if why:
            raise ScenarioError(Problem(p.where, f"{why} (variant {self.variant!r})"))
        return _Free(p.name, i, lower, upper, p.log, nominal)

    # -- spaces ------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.free)

    def bounds_z(self) -> list[tuple[float, float]]:
        return [(float(f.to_z(f.lower)), float(f.to_z(f.upper))) for f in self.free]

    def z_of(self, values) -> np.ndarray:
        return np.array([f.to_z(float(v)) for f, v in zip(self.free, values)])

    def p_of(self, z) -> np.ndarray:
        return np.array([f.to_p(float(x)) for f, x in zip(self.free, z)])

    def nominal_z(self) -> np.ndarray:
        return self.z_of([min(max(f.nominal, f.lower), f.upper) for f in self.free])

    # -- the functions -------------------------------------------------------------------
    def _graph(self, with_gradient: bool) -> ca.Function:
        system = self.fv.system
        rollout = system.rollout_function()
        exp = system.experiment
        time = exp.times()
        z = ca.MX.sym("z", len(self.free))
        metrics = self.scenario.metrics.metrics
        needed = {n for n, _ in self.spec.objective} | {c.metric for c in self.constraints}
        for m in metrics:  # the terms of a weighted sum are needed too
            if m.name in needed:
                needed |= {n for n, _ in m.terms}
        case_J, g, failed = [], [], []
        for P0 in self.case_P:
            P = ca.MX(ca.DM(P0))
            entries = [P[i] for i in range(P.numel())]
            for k, f in enumerate(self.free):
                entries[f.index] = ca.exp(z[k]) if f.log else z[k]
            V, codes = rollout(ca.vertcat(*entries), ca.DM(self.fv.UC))
            signals = system.signals(V)
            values: dict = {}
            for m in metrics:
                if m.name in needed:
                    values[m.name] = metric_symbolic(m, signals, time, values)
            case_J.append(sum(w * values[n] for n, w in self.spec.objective))
            g += [values[c.metric] for c in self.constraints]
            failed.append(ca.sum1(ca.sum2(codes != 0)))
        J = ca.mmax(ca.vertcat(*case_J)) if self.spec.combine == "worst" else sum(case_J)
        G = ca.vertcat(*g) if g else ca.MX(0, 1)
        F = ca.vertcat(*failed)
        outs = [J, ca.vertcat(*case_J), G, F]
        names = ["J", "J_cases", "g", "failed"]
        if with_gradient:
            outs += [ca.gradient(J, z), ca.jacobian(G, z) if g else ca.MX(0, len(self.free))]
            names += ["dJ", "dg"]
        name = "tune_gradient" if with_gradient else "tune_forward"
        return ca.Function(name, [z], outs, ["z"], names)

    def optimise(self) -> str:
        """The compiler's optimisation level: ``-O0`` for rollouts of at most
        :data:`QUICK_COMPILE_STEPS` steps over the cases (compiling dominates), else
        :data:`LONG_OPTIMISE`."""
        steps = len(self.fv.system.experiment.times()) * len(self.case_P)
        return "-O0" if steps <= QUICK_COMPILE_STEPS else LONG_OPTIMISE

    def function(self) -> ca.Function:
        """``z -> (J, J per case, g, failed per case, dJ/dz, dg/dz)``, compiled and cached."""
        if self._function is None:
            f = self._graph(True)
            self._function = compiled_functions(f.name(), [f], optimise=self.optimise())[f.name()]
        return self._function

    def forward(self) -> ca.Function:
        """``z -> (J, J per case, g, failed per case)`` without derivatives."""
        if self._forward is None:
            f = self._graph(False)
            self._forward = compiled_functions(f.name(), [f], optimise=self.optimise())[f.name()]
        return self._forward

    def constraint_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of ``g`` (one entry per constraint and case)."""
        lo, hi = [], []
        for _ in self.case_P:
            for c in self.constraints:
                lo.append(-np.inf if c.lower is None else c.lower)
                hi.append(np.inf if c.upper is None else c.upper)
        return np.array(lo), np.array(hi)


def tune_problem(scenario: Scenario, variant: str, stop_time: float | None = None) -> TuneProblem:
    """The :class:`TuneProblem` of ``variant`` of ``scenario`` (which must have a ``tune:``
    section), optionally cut at ``stop_time``."""
    if scenario.tune is None:
        raise TuneError(f"{scenario.path}: no 'tune:' section")
    if stop_time is not None:  # the rule and message of the loader and of cosim run
        scenario = apply_options(scenario, RunOptions(stop_time=stop_time))
    check_tune_bounds(scenario, variant)  # before anything is assembled
    return TuneProblem(scenario, variant, fused_variant(scenario, variant))
