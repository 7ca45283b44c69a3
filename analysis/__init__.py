"""Studies of the models, importable as ``cosim.analysis.<name>``.

Each study runs with one command and leaves PNG figures and a CSV/markdown table:

- ``python -m cosim.analysis.singularity_map --out DIR``: closure and kinematic
  conditioning over the workspace, and where assembly fails;
- ``python -m cosim.analysis.pole_map --out DIR``: poles of the linearised plant across
  the reachable workspace;
- ``python -m cosim.analysis.bode --out DIR``: Bode magnitude at a few poses;
- ``python -m cosim.analysis.margins --out DIR``: the plant closed with each controller's
  linear part at its initial parameters, stability margins;
- ``python -m cosim.analysis.rig_figures RESULTS``: joints, errors, control voltage and
  path of a rig scenario run (``cosim run scenarios/rig_*.yaml``), with a voltage table.
"""

__all__ = ["singularity_map", "pole_map", "bode", "margins", "rig_figures"]
