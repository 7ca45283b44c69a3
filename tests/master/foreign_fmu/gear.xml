<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="gear" guid="{5e1f0c1a-7a11-4d2b-9c3e-7a11e0000004}"
  description="Enumeration with items, bounded Integer and Real values" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="gear" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit></UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Gear"><Enumeration>
      <Item name="reverse" value="-1"/><Item name="neutral" value="0"/><Item name="drive" value="1"/>
    </Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="gear" valueReference="0" causality="input" variability="discrete"><Enumeration declaredType="Gear" start="0"/></ScalarVariable>
    <ScalarVariable name="throttle" valueReference="1" causality="input" variability="discrete"><Integer start="0" min="0" max="100"/></ScalarVariable>
    <ScalarVariable name="gear_out" valueReference="2" causality="output" variability="discrete"><Enumeration declaredType="Gear"/></ScalarVariable>
    <ScalarVariable name="code" valueReference="3" causality="parameter" variability="fixed"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="0" causality="output" variability="continuous"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="gain" valueReference="1" causality="parameter" variability="fixed"><Real start="1" min="0" max="10"/></ScalarVariable>
    <ScalarVariable name="locked" valueReference="0" causality="parameter" variability="fixed"><Boolean start="false"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="5" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="3"/><Unknown index="5"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
