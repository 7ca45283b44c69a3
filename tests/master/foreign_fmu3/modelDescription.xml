<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="stack" instantiationToken="{stack-3}" description="hand-written FMI 3.0 test FMU: arrays, Int32, Boolean" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="stack" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="1" causality="input" start="0"/>
    <Float64 name="gains" valueReference="2" causality="parameter" variability="fixed" start="1 2 3">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="y" valueReference="3" causality="output" variability="discrete" initial="calculated">
      <Dimension start="3"/>
      <Dimension start="2"/>
    </Float64>
    <Int32 name="n" valueReference="4" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="inc" valueReference="5" causality="input" variability="discrete" start="1"/>
    <Boolean name="enabled" valueReference="6" causality="parameter" variability="fixed" start="true"/>
    <Boolean name="positive" valueReference="7" causality="output" variability="discrete" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
