"""SSP 1.0 (System Structure and Parameterization): whole systems in and out of cosim.

* :mod:`cosim.ssp.ssd`: namespaces, annotations, the schema check;
* :mod:`cosim.ssp.export`: a scenario variant -> ``.ssp`` (``cosim export-ssp``);
* :mod:`cosim.ssp.importer`: ``.ssp`` -> :class:`~cosim.scenario.schema.Scenario`
  (``cosim run SYSTEM.ssp``);
* :mod:`cosim.ssp.systems`: :func:`load_system`, a YAML scenario or an ``.ssp``.
"""

from cosim.ssp.export import SspExportError, export_ssp
from cosim.ssp.importer import SspImportError, load_ssp
from cosim.ssp.ssd import schema_problems
from cosim.ssp.systems import load_system

__all__ = ["SspExportError", "SspImportError", "export_ssp", "load_ssp", "load_system", "schema_problems"]
