<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="C3Types"
    instantiationToken="{8c4e810f-3df3-4a00-8276-176fa3c9f003}"
    description="FMI 3.0 test FMU in C: an integrator with outputs of most FMI 3.0 types"
    generationTool="hand-written (quadtrack tests)">
  <CoSimulation modelIdentifier="c3types" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="0.01" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="u" valueReference="1" causality="input" start="0"/>
    <Float32 name="u32" valueReference="2" causality="input" start="0"/>
    <Int16 name="n16" valueReference="3" causality="input" variability="discrete" start="0"/>
    <Boolean name="enable" valueReference="4" causality="input" variability="discrete" start="true"/>
    <Float64 name="gain" valueReference="5" causality="parameter" variability="tunable" start="2"/>
    <String name="label" valueReference="6" causality="parameter" variability="fixed"><Start value="abc"/></String>
    <Float64 name="x" valueReference="7" causality="output" initial="calculated"/>
    <Float32 name="y32" valueReference="8" causality="output" initial="calculated"/>
    <UInt16 name="steps" valueReference="9" causality="output" variability="discrete" initial="calculated"/>
    <Int8 name="tick8" valueReference="10" causality="output" variability="discrete" initial="calculated"/>
    <Int64 name="big" valueReference="11" causality="output" variability="discrete" initial="calculated"/>
    <UInt64 name="ubig" valueReference="12" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="positive" valueReference="13" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="label_length" valueReference="14" causality="output" variability="discrete" initial="calculated"/>
    <Binary name="blob" valueReference="15" causality="output" variability="discrete" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7"/>
    <Output valueReference="8"/>
    <Output valueReference="9"/>
    <Output valueReference="10"/>
    <Output valueReference="11"/>
    <Output valueReference="12"/>
    <Output valueReference="13"/>
    <Output valueReference="14"/>
    <Output valueReference="15"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
  </ModelStructure>
</fmiModelDescription>
