<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="stairs" guid="{5e1f0c1a-7a11-4d2b-9c3e-7a11e0000002}"
  description="integer staircase that ends the simulation at t_end" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="stairs" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="s"><BaseUnit s="1"/></Unit></UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="period" valueReference="0" causality="parameter" variability="fixed"><Real start="0.25" unit="s"/></ScalarVariable>
    <ScalarVariable name="t_end" valueReference="1" causality="parameter" variability="fixed"><Real start="0.85" unit="s"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="level" valueReference="0" causality="output" variability="discrete"><Integer/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="4" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="3"/><Unknown index="4"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
