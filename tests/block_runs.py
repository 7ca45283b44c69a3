"""Small block scenarios shared by the block families' tests (sources, nonlinear,
arithmetic, discrete, lti): one scenario file written and loaded, one variant run.

Importable from any test below tests/ (pytest puts this folder on sys.path for the
root conftest.py), as :mod:`scenario_yaml` is.
"""

import dataclasses

import yaml

from cosim.scenario import load_scenario, run_variant

__all__ = ["block_scenario", "record"]


def block_scenario(folder, units: dict, connections=(), *, stop: float = 1.0, step: float = 1e-3,
                   name: str = "blocks", **fields):
    """The Scenario of ``units`` (the ``components:`` section) wired by ``connections``,
    run for ``stop`` s at ``step``; ``fields`` are more top-level keys (engine, backend).
    The file is ``folder/NAME.yaml``, so an error names it."""
    doc = {"name": name, "stop_time": stop, "step_size": step, "components": units, **fields}
    if connections:
        doc["connections"] = list(connections)
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return load_scenario(path)


def record(sc, engine: str | None = "python", backend: str | None = "inprocess", completed: bool = True):
    """The Recording of the scenario's first variant on ``engine`` and ``backend`` (None:
    the file's), checked to have ``completed`` (or not)."""
    changes = {k: v for k, v in (("engine", engine), ("backend", backend)) if v is not None}
    sc = dataclasses.replace(sc, **changes)
    rec = run_variant(sc, sc.variant(sc.variant_names()[0])).recording
    assert rec.completed == completed, rec
    return rec
