"""Scenario-file pieces shared by the scenario and command-line tests.

Importable from any test below tests/ (pytest puts this folder on sys.path for the
root conftest.py).
"""

__all__ = ["tiny_pd_loop", "short_loop", "tracking_connections", "tracking_metrics", "write_scenario"]

_MEASURED = ("q1", "q2", "dq1", "dq2")
_REFERENCE = ("q1_ref", "q2_ref", "dq1_ref", "dq2_ref", "ddq1_ref", "ddq2_ref")


def tracking_connections(plant="plant", reference="reference", controller="controller") -> str:
    """YAML list items (two-space indent, one per line) closing a tracking loop: measured
    angles and rates and the reference into the controller, its torques into the plant."""
    lines = [f"{plant}.{s} -> {controller}.{s}" for s in _MEASURED]
    lines += [f"{reference}.{s} -> {controller}.{s}" for s in _REFERENCE]
    lines += [f"{controller}.tau{j} -> {plant}.tau{j}" for j in (1, 2)]
    return "".join(f"  - {line}\n" for line in lines)


def write_scenario(folder, text, name="s.yaml"):
    """Write ``text`` to ``folder / name``; returns the path."""
    path = folder / name
    path.write_text(text)
    return path


def tracking_metrics(joints=("A", "B"), plant="plant", reference="reference", controller="controller",
                     path=True) -> str:
    """``metrics:`` and ``figures:`` sections as the project's scenarios write them: per
    joint e, mse, mean |e|, max |e|, rms tau, chattering; the path error; figures joints,
    errors, torques (and path)."""
    m, f = ["metrics:"], ["figures:"]
    pairs = [(j, f"{reference}.q{i}_ref - {plant}.q{i}", f"{controller}.tau{i}", i)
             for i, j in enumerate(joints, start=1)]
    for j, e, tau, _ in pairs:
        m += [f"  e_{j}: {{mean: {e}, scale: 1e-3}}", f"  mse_{j}: {{mean_square: {e}, scale: 1e-3}}",
              f"  mean_abs_e_{j}: {{mean_abs: {e}, scale: 1e-3, group: more}}",
              f"  max_abs_e_{j}: {{max_abs: {e}, scale: 1e-3, group: more}}",
              f"  rms_tau_{j}: {{rms: {tau}, group: more}}",
              f"  chattering_{j}: {{total_variation_rate: {tau}, group: more}}"]
    f += ["  joints:", "    panels:"]
    f += [f"      - {{signals: [{plant}.q{i}], reference: [{reference}.q{i}_ref]}}" for _, _, _, i in pairs]
    f += ["  errors:", "    panels:"] + [f"      - {{signals: [{e}]}}" for _, e, _, _ in pairs]
    f += ["  torques:", "    panels:"] + [f"      - {{signals: [{tau}]}}" for _, _, tau, _ in pairs]
    if path:
        d = f"hypot({plant}.x - {reference}.x_ref, {plant}.y - {reference}.y_ref)"
        m += [f'  rms_path_error: {{rms: "{d}", scale: 1e-3, group: more}}',
              f'  max_path_error: {{max: "{d}", scale: 1e-3, group: more}}']
        f += ["  path:", f"    xy: {{x: {plant}.x, y: {plant}.y, x_ref: {reference}.x_ref, "
                         f"y_ref: {reference}.y_ref, scale: 1e3}}"]
    return "\n".join(m + f) + "\n"


def short_loop(stop_time: float, t_on: float, rest: str) -> str:
    """A scenario file ``short``: the five-bar plant tracking the reference under PD,
    with the paper's disturbance from ``t_on`` s, in-process at 1 ms for ``stop_time`` s;
    ``rest`` (variants, metrics, ...) follows the connections. Shared by the command-line
    and the API tests."""
    return f"""\
name: short
stop_time: {stop_time}
step_size: 0.001
backend: inprocess
components:
  reference: {{component: reference}}
  plant: {{component: fivebar}}
  disturbance: {{component: disturbance, parameters: {{t_on: {t_on}}}}}
  controller: {{component: pd}}
initial:
  - reference.q1_ref -> plant.q1_0
  - reference.q2_ref -> plant.q2_0
connections:
""" + tracking_connections() + """\
  - plant.q1 -> disturbance.q1
  - plant.q2 -> disturbance.q2
  - disturbance.tau_d1 -> plant.tau_d1
  - disturbance.tau_d2 -> plant.tau_d2
""" + rest


def tiny_pd_loop(variants: str = "  pd: {label: PD}\n") -> str:
    """A 0.05 s PD tracking loop without disturbance (plant, reference, pd), its
    ``variants`` (YAML lines under ``variants:``) and joint A's metrics: what the
    regress command and its report are tried on."""
    return ("name: tiny\nstop_time: 0.05\nstep_size: 0.001\nbackend: inprocess\ncomponents:\n"
            "  reference: {component: reference}\n  controller: {component: pd}\n"
            "  plant: {component: fivebar, inputs: {tau_d1: 0.0, tau_d2: 0.0}}\n"
            "initial:\n  - reference.q1_ref -> plant.q1_0\nconnections:\n" + tracking_connections()
            + "variants:\n" + variants + tracking_metrics(joints=("A",), path=False))
