<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="mix" instantiationToken="{mix-3}" description="hand-written FMI 3.0 test FMU: an input array" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="mix" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="w" valueReference="1" causality="input" start="1 2 3">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="limit" valueReference="2" causality="parameter" variability="fixed" start="1e6"/>
    <Float64 name="s" valueReference="3" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="z" valueReference="4" causality="output" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies="1"/>
  </ModelStructure>
</fmiModelDescription>
