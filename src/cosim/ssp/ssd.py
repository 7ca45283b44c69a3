"""The SSP 1.0 vocabulary cosim reads and writes: namespaces, the annotations, the check.

SSP 1.0 (Modelica Association, System Structure and Parameterization): an ``.ssp`` is a
zip with ``SystemStructure.ssd`` at its root. The prefixes are the conventional ones
(``ssd``, ``ssc``, ``ssv``), which libcosim requires literally (it reads the file as a
property tree). Two annotations carry what SSP 1.0 has no element for:

* ``com.opensimulationplatform`` on ``DefaultExperiment``: ``osp:Algorithm /
  osp:FixedStepAlgorithm baseStepSize`` (s), the step libcosim runs with;
* ``org.cosim`` on ``DefaultExperiment``: ``cosim:Experiment algorithm stepSize`` (the
  master cosim runs the system with) and, on a component, ``cosim:ResolvedInitialLinks``
  (parameters taken at export from another unit's output at the start time).

:func:`schema_problems` checks a document against the SSP 1.0 schemas that fmpy ships.
"""

from __future__ import annotations

from pathlib import Path

from lxml import etree

__all__ = ["NS", "SSD_NAME", "FMU_TYPE", "OSP_ANNOTATION", "COSIM_ANNOTATION", "q",
           "schema_problems"]

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssm": "http://ssp-standard.org/SSP1/SystemStructureParameterMapping",
    "ssb": "http://ssp-standard.org/SSP1/SystemStructureSignalDictionary",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "cosim": "urn:cosim:ssp-annotations:1",
}
SSD_NAME = "SystemStructure.ssd"
FMU_TYPE = "application/x-fmu-sharedlibrary"
OSP_ANNOTATION = "com.opensimulationplatform"
COSIM_ANNOTATION = "org.cosim"


def q(name: str) -> str:
    """``"ssd:System"`` -> ``"{http://...}System"`` (lxml's qualified name)."""
    prefix, _, local = name.partition(":")
    return f"{{{NS[prefix]}}}{local}"


def _schema(file: str) -> etree.XMLSchema:
    import fmpy.ssp

    return etree.XMLSchema(file=str(Path(fmpy.ssp.__file__).parent / "schema" / file))


def schema_problems(root: etree._Element) -> list[str]:
    """Violations of the SSP 1.0 schemas (the SSD, and each inline ssv:ParameterSet
    against the parameter-values schema); empty when valid."""
    problems = []
    checks = [(root, "SystemStructureDescription.xsd")]
    checks += [(s, "SystemStructureParameterValues.xsd")
               for s in root.iter(q("ssv:ParameterSet"))]
    for element, file in checks:
        schema = _schema(file)
        if not schema.validate(etree.ElementTree(element)):
            problems += [f"{file}: line {e.line}: {e.message}" for e in schema.error_log]
    return problems
