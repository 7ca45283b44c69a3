<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="pulse" guid="{5e1f0c1a-7a11-4d2b-9c3e-7a11e0000006}"
  description="pulse train with time events inside doStep" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="pulse" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="s"><BaseUnit s="1"/></Unit></UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="period" valueReference="0" causality="parameter" variability="fixed"><Real start="0.35" unit="s"/></ScalarVariable>
    <ScalarVariable name="width" valueReference="1" causality="parameter" variability="fixed"><Real start="0.12" unit="s"/></ScalarVariable>
    <ScalarVariable name="p" valueReference="2" causality="output" variability="discrete"><Real/></ScalarVariable>
    <ScalarVariable name="area" valueReference="3" causality="output" variability="continuous" initial="exact"><Real start="0" unit="s"/></ScalarVariable>
    <ScalarVariable name="events" valueReference="0" causality="output" variability="discrete" initial="exact"><Integer start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="4" dependencies=""/><Unknown index="5" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="3"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
