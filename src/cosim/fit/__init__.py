"""`cosim fit`: parameters from measured logs by least squares with exact Jacobians.

* :mod:`cosim.fit.measured`: the logs' compared columns at the communication points;
* :mod:`cosim.fit.problem`: residuals of every experiment and their forward-mode Jacobian
  through the whole fused rollout (the ``fit:`` section is parsed with the scenario,
  :mod:`cosim.scenario.fit_section`);
* :mod:`cosim.fit.solve`: scipy's ``least_squares`` from several starts, the Gauss-Newton
  covariance and the identifiability warnings;
* :mod:`cosim.fit.results`: fit percentages, the JSON, the parameter file and figures.

Import the submodules directly.
"""

__all__: list[str] = []
