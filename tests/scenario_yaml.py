"""Scenario-file pieces shared by the scenario and command-line tests.

Importable from any test below tests/ (pytest puts this folder on sys.path for the
root conftest.py).
"""

__all__ = ["tracking_connections", "write_scenario"]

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
