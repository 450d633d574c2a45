<?xml version="1.0" encoding="UTF-8"?>
<!-- Two producers feed one consumer. Under libcosim, c (50 ms) reads p (20 ms)
     and q (30 ms) only at common step boundaries: every 100 and 150 ms. -->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.01</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="p" source="p.fmu" stepSize="0.02"/>
    <Simulator name="q" source="q.fmu" stepSize="0.03"/>
    <!-- the consumer -->
    <Simulator name="c" source="c.fmu"   stepSize="0.05" />
  </Simulators>
  <Connections>
    <VariableConnection>
      <Variable simulator="p" name="t"/>
      <Variable simulator="c" name="in1"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="q" name="t"/>
      <Variable simulator="c" name="in2"/>
    </VariableConnection>
  </Connections>
</OspSystemStructure>
