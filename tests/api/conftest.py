"""A short PD loop (50 ms at 1 ms, in-process) shared by the API tests: two variants, the
second with its own Kp and a label that needs escaping in HTML."""

import pytest

from scenario_yaml import short_loop

SHORT = short_loop(0.05, 0.01, """\
variants:
  pd: {label: PD}
  stiff: {label: "PD <Kp=400>", components: {controller: {component: pd, parameters: {Kp: 400}}}}
metrics:
  mse_A: {mean_square: reference.q1_ref - plant.q1}
  rms_tau_A: {rms: controller.tau1}
""")


@pytest.fixture
def short(tmp_path):
    """The path of the short scenario, in its own folder."""
    path = tmp_path / "short.yaml"
    path.write_text(SHORT)
    return path
