<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="label" guid="{5e1f0c1a-7a11-4d2b-9c3e-7a11e0000003}"
  description="String parameter, input and output" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="label" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <ScalarVariable name="prefix" valueReference="0" causality="parameter" variability="fixed"><String start="n="/></ScalarVariable>
    <ScalarVariable name="text" valueReference="1" causality="input" variability="discrete"><String start="-"/></ScalarVariable>
    <ScalarVariable name="message" valueReference="2" causality="output" variability="discrete"><String/></ScalarVariable>
    <ScalarVariable name="steps" valueReference="0" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <ScalarVariable name="length" valueReference="1" causality="output" variability="discrete"><Integer/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="4" dependencies=""/><Unknown index="5" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="3"/><Unknown index="4"/><Unknown index="5"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
