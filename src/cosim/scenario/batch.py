"""Many runs of one variant at once, and gradients through the closed loop (fused engine).

The kernel that sweeps and tuning use. :func:`fused_variant` assembles a variant whose
units are all CasADi components into a :class:`FusedVariant`: the fused step map of its
schedule (:class:`cosim.master.engines.fused.FusedSystem`) with the variant's parameter and input
values as the nominal point. Then

* :meth:`FusedVariant.run_batch` runs a list of parameter sets (``{"unit.parameter":
  value}``) in one call per chunk (CasADi ``map`` over runs) and returns one
  :class:`~cosim.master.recording.Recording` per set, each exactly the recording that
  ``cosim run FILE --variant V --set ...`` gives for those values;
* :meth:`FusedVariant.metrics` scores recordings with the scenario's metrics, one row
  (``{"A.mse": ..., "path.rms_path_error": ...}``) per run;
* :meth:`FusedVariant.gradient` returns the value of a scalar of the recorded signals
  and its gradient with respect to chosen parameters, by reverse-mode AD through the
  whole rollout (compiled once and cached like the rollout).

Example::

    fv = fused_variant(load_scenario("scenarios/uncertain.yaml"), "cmac_sd")
    recs = fv.run_batch([{"controller.zeta1": z} for z in (0.05, 0.07, 0.09)])
    J, g = fv.gradient(lambda s, t: casadi.sumsqr(s["reference.q1_ref"] - s["plant.q1"]),
                       ["controller.zeta1", "controller.lambda"])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from cosim.master.engines.fused import FusedSystem, fused_system
from cosim.master.recording import Recording
from cosim.report.metrics import metric_row
from cosim.scenario.assembly import assemble
from cosim.scenario.located import Problem, ScenarioError
from cosim.scenario.schema import Scenario

__all__ = ["FusedVariant", "fused_variant"]


@dataclass(frozen=True, eq=False)
class FusedVariant:
    """A variant as a fused system with its nominal values ``P`` and ``UC``."""

    scenario: Scenario
    variant: str
    system: FusedSystem
    P: np.ndarray
    UC: np.ndarray

    def parameters(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """``P`` with ``values`` (``unit.parameter`` -> value) set over the nominal."""
        p = self.P.copy()
        for name, v in (values or {}).items():
            p[self.system.index(name)] = float(v)
        return p

    def run_batch(self, sets: Sequence[Mapping[str, float]],
                  progress: Callable[[int, int], None] | None = None) -> list[Recording]:
        """One recording per parameter set, all rolled out together."""
        if not sets:
            return []
        P = np.column_stack([self.parameters(s) for s in sets])
        return self.system.run_batch(P, self.UC[:, None], progress)

    def metrics(self, recordings: Sequence[Recording]) -> list[dict[str, float]]:
        """The scenario's metrics of each recording, flattened (``"A.mse"``, ...)."""
        return [metric_row(self.scenario.metrics, rec) for rec in recordings]

    def gradient(self, objective, parameters: Sequence[str],
                 values: Mapping[str, float] | None = None) -> tuple[float, np.ndarray]:
        """``objective(signals, time)`` (signals: recorded name -> 1 x (n + 1) CasADi row)
        and its gradient w.r.t. ``parameters`` at the nominal values with ``values``
        set; see :meth:`FusedSystem.gradient`."""
        return self.system.gradient(objective, parameters, self.parameters(values), self.UC)


def fused_variant(scenario: Scenario, variant: str) -> FusedVariant:
    """The :class:`FusedVariant` of ``variant`` (every unit must be a CasADi component;
    raises :class:`ScenarioError` naming the unit otherwise)."""
    import dataclasses

    try:
        v = scenario.variant(variant)
    except KeyError:
        raise ScenarioError(Problem(scenario.where, f"no variant {variant!r}; variants: "
                                    f"{', '.join(scenario.variant_names())}")) from None
    a = assemble(dataclasses.replace(scenario, engine="fused"), v)
    try:
        system = fused_system(a.units, a.schedule, a.experiment, a.initial_links)
        P, UC = system.values_of(a.start_values)
    finally:
        a.close()
    return FusedVariant(scenario, variant, system, P, UC)
