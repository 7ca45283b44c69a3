"""A system file of either kind: a scenario YAML file or an SSP 1.0 archive.

:func:`load_system` is what the command line opens: ``.ssp`` goes to
:func:`cosim.ssp.importer.load_ssp`, anything else to
:func:`cosim.scenario.loader.load_scenario`. It lives above both so that the scenario
loader knows nothing of SSP.
"""

from __future__ import annotations

from pathlib import Path

from cosim.scenario.loader import load_scenario
from cosim.scenario.schema import Scenario

__all__ = ["load_system"]


def load_system(path: str | Path) -> Scenario:
    """The :class:`~cosim.scenario.schema.Scenario` of the file at ``path`` (YAML or
    ``.ssp``); raises a one-line :class:`~cosim.errors.CosimError`."""
    if Path(path).suffix.lower() == ".ssp":
        from cosim.ssp.importer import load_ssp

        return load_ssp(path)
    return load_scenario(path)
