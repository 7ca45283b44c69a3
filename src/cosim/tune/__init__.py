"""`cosim tune`: controller gains by gradient through the closed loop.

* :mod:`cosim.tune.spec`: the ``tune:`` section and parameter files (parsed with the
  scenario, :mod:`cosim.scenario.tune_section` and :mod:`cosim.scenario.parameter_files`);
* :mod:`cosim.tune.problem`: objective, constraints and their exact gradients through the
  fused rollout of one variant;
* :mod:`cosim.tune.optimise`: L-BFGS-B / SLSQP from several starts, and a derivative-free
  baseline.

Import the submodules directly.
"""

__all__: list[str] = []
