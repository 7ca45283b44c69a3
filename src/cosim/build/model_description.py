"""modelDescription.xml (FMI 2.0) from a :class:`~cosim.build.variables.VariableTable`.

Written by hand rather than through an XML library so that the text (attribute order,
number formatting) is fixed: the instantiation token is a hash of it.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

from cosim import __version__
from cosim.units import base_unit
from cosim.build.variables import FmuVariable, VariableTable

__all__ = ["model_description", "GUID_PLACEHOLDER", "fmu_description", "unit_definitions",
           "default_experiment", "number", "attrs"]

GUID_PLACEHOLDER = "{00000000-0000-0000-0000-000000000000}"


def number(x: float, integer: bool) -> str:
    if integer:
        if x != int(x):
            raise ValueError(f"Integer start value {x!r} is not integral")
        return str(int(x))
    return repr(float(x))  # shortest text that round-trips


def attrs(**kw) -> str:
    return "".join(f" {k}={quoteattr(str(v))}" for k, v in kw.items() if v is not None)


def fmu_description(table: VariableTable) -> str | None:
    """The FMU's description: the component's, and for a sampled controller what a
    communication step longer than its sample period does."""
    c = table.component
    text = (c.description or "").strip()
    if c.sample_period is not None:
        if text and not text.endswith((".", "!", "?")):
            text += "."
        text += (f" Sampled controller, designed for a {c.sample_period:g} s communication "
                 f"step (DefaultExperiment stepSize): a longer step holds the inputs over "
                 f"ceil(h/{c.sample_period:g} s) adaptation substeps, so the controller "
                 f"sees the plant less often than designed; use {c.sample_period:g} s.")
    return text.strip() or None


def unit_definitions(table: VariableTable, indent: str = "  ") -> list[str]:
    """``<UnitDefinitions>`` with a ``<BaseUnit>`` for every unit :func:`base_unit`
    understands; empty when no variable has a unit (the schema wants a child)."""
    units = sorted({v.unit for v in table.variables if v.unit and v.type == "Real"})
    if not units:
        return []
    lines = [f"{indent}<UnitDefinitions>"]
    for u in units:
        base = base_unit(u)
        if base is None:
            lines.append(f"{indent}  <Unit name={quoteattr(u)}/>")
        else:
            lines += [f"{indent}  <Unit name={quoteattr(u)}>",
                      f"{indent}    <BaseUnit{attrs(**base)}/>", f"{indent}  </Unit>"]
    lines.append(f"{indent}</UnitDefinitions>")
    return lines


def default_experiment(table: VariableTable) -> str:
    """``<DefaultExperiment>``: a sampled controller's sample period as ``stepSize``."""
    period = table.component.sample_period
    step = None if period is None else repr(float(period))
    return f"  <DefaultExperiment{attrs(startTime='0.0', stepSize=step)}/>"


def _variable(v: FmuVariable, index_of: dict[int, int]) -> list[str]:
    head = attrs(name=v.name, valueReference=v.value_reference,
                  description=v.description or None, causality=v.causality,
                  variability=v.variability, initial=v.initial)
    integer = v.type == "Integer"
    inner = attrs(
        unit=(v.unit or None) if not integer else None,
        start=None if v.start is None else number(v.start, integer),
        min=None if v.min is None else number(v.min, integer),
        max=None if v.max is None else number(v.max, integer),
        derivative=None if v.derivative_of is None else index_of[v.derivative_of],
    )
    return [f"    <ScalarVariable{head}>", f"      <{v.type}{inner}/>", "    </ScalarVariable>"]


def _unknown(index: int, deps: tuple[int, ...] | None, index_of: dict[int, int]) -> str:
    if deps is None:
        return f'      <Unknown index="{index}"/>'
    dep = " ".join(str(index_of[vr]) for vr in deps)
    kinds = " ".join("dependent" for _ in deps)
    return f'      <Unknown index="{index}" dependencies="{dep}" dependenciesKind="{kinds}"/>'


def model_description(table: VariableTable, source_files: tuple[str, ...],
                      guid: str = GUID_PLACEHOLDER) -> str:
    """The modelDescription.xml text; ``source_files`` go into ``<SourceFiles>``."""
    c = table.component
    ident = c.name
    index_of = {v.value_reference: k + 1 for k, v in enumerate(table.variables)}
    files = ["    <SourceFiles>"] + [f"      <File name={quoteattr(f)}/>" for f in source_files]
    files.append("    </SourceFiles>")
    caps = attrs(modelIdentifier=ident, needsExecutionTool="false",
                  canGetAndSetFMUstate="true", canSerializeFMUstate="true",
                  providesDirectionalDerivative="true")
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    lines.append("<fmiModelDescription" + attrs(
        fmiVersion="2.0", modelName=ident, guid=guid, description=fmu_description(table),
        generationTool=f"cosim {__version__}", variableNamingConvention="flat",
        numberOfEventIndicators=0) + ">")
    if table.model_exchange:
        lines += [f"  <ModelExchange{caps}>", *files, "  </ModelExchange>"]
    lines += [f"  <CoSimulation{caps}"
              + attrs(canHandleVariableCommunicationStepSize="true",
                       canInterpolateInputs="false", maxOutputDerivativeOrder=0) + ">",
              *files, "  </CoSimulation>"]
    # The schema wants at least one child in UnitDefinitions, Outputs, Derivatives and
    # InitialUnknowns: an empty one is left out (a component may lack outputs or units).
    lines += unit_definitions(table)
    lines.append("  <LogCategories>")
    lines.append('    <Category name="logStatusError" description="errors: bad calls and failed steps"/>')
    lines.append('    <Category name="logCalls" description="every fmi2 call (debug logging)"/>')
    lines.append("  </LogCategories>")
    lines.append(default_experiment(table))
    lines.append("  <ModelVariables>")
    for v in table.variables:
        lines += _variable(v, index_of)
    lines.append("  </ModelVariables>")
    lines.append("  <ModelStructure>")
    outputs = table.of_kind("output")
    if outputs:
        lines.append("    <Outputs>")
        for v, deps in zip(outputs, table.output_dependencies):
            lines.append(_unknown(index_of[v.value_reference], deps, index_of))
        lines.append("    </Outputs>")
    derivatives = table.of_kind("derivative")
    if derivatives:
        lines.append("    <Derivatives>")
        for v, deps in zip(derivatives, table.derivative_dependencies):
            lines.append(_unknown(index_of[v.value_reference], deps, index_of))
        lines.append("    </Derivatives>")
    # Initial unknowns (outputs; Model Exchange: also states and derivatives), with what
    # they depend on in initialization mode (time, inputs, parameters through
    # initial_state): without the list a master must assume every known.
    if table.initial_dependencies:
        lines.append("    <InitialUnknowns>")
        for vr, deps in table.initial_dependencies:
            lines.append(_unknown(index_of[vr], deps, index_of))
        lines.append("    </InitialUnknowns>")
    lines.append("  </ModelStructure>")
    lines.append("</fmiModelDescription>")
    return "\n".join(lines) + "\n"
