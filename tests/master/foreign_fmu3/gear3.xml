<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="gear3" instantiationToken="{gear-3}"
  description="FMI 3.0 twin of foreign_fmu/gear: Enumeration with items, bounded Int32 and Float64 values" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="gear3" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit></UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Gear">
      <Item name="reverse" value="-1"/><Item name="neutral" value="0"/><Item name="drive" value="1"/>
    </EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Enumeration name="gear" valueReference="1" causality="input" variability="discrete" declaredType="Gear" start="0"/>
    <Int32 name="throttle" valueReference="2" causality="input" variability="discrete" start="0" min="0" max="100"/>
    <Enumeration name="gear_out" valueReference="3" causality="output" variability="discrete" declaredType="Gear"/>
    <Int32 name="code" valueReference="4" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="v" valueReference="5" causality="output" variability="continuous" unit="m/s"/>
    <Float64 name="gain" valueReference="6" causality="parameter" variability="fixed" start="1" min="0" max="10"/>
    <Boolean name="locked" valueReference="7" causality="parameter" variability="fixed" start="false"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="5"/>
  </ModelStructure>
</fmiModelDescription>
