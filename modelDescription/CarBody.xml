<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="CarBody" guid="{9393be78-6f4c-6f4b-ba89-ade78f719e51}" description="Rigid freight-wagon car body in bounce and pitch on front and rear center-plate spring-dampers, integrated exactly (matrix exponential) over polynomial bolster inputs" version="0.1.0" generationTool="vehicle 0.1.0 (fmi2-slave, fmu-build)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="CarBody" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Discrete events (the car-body model has none)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logAll" description="Everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="car_body_mass" valueReference="1" description="Loaded car-body mass M" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.0" start="138547.5"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="car_body_pitch_inertia" valueReference="2" description="Pitch moment of inertia J about the center of mass" causality="parameter" variability="fixed">
      <Real unit="kg.m2" min="0.0" start="942567.5"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="bogie_half_spacing" valueReference="3" description="Half the bogie center distance l: center plates at x = +l (front) and -l (rear)" causality="parameter" variability="fixed">
      <Real unit="m" min="0.0" start="2.705"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="center_plate_stiffness" valueReference="4" description="Vertical stiffness k of each center plate" causality="parameter" variability="fixed">
      <Real unit="N/m" min="0.0" start="875634000.0"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="center_plate_damping" valueReference="5" description="Vertical damping c of each center plate" causality="parameter" variability="fixed">
      <Real unit="N.s/m" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="gravity" valueReference="6" description="Gravitational acceleration" causality="parameter" variability="fixed">
      <Real unit="m/s2" min="0.0" start="9.81"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="initial_bounce_displacement" valueReference="7" description="z at the start, from the static equilibrium" causality="parameter" variability="fixed">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="initial_bounce_velocity" valueReference="8" description="dz/dt at the start" causality="parameter" variability="fixed">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="initial_pitch_angle" valueReference="9" description="theta at the start (front end up)" causality="parameter" variability="fixed">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="initial_pitch_velocity" valueReference="10" description="dtheta/dt at the start" causality="parameter" variability="fixed">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="front_left_bolster_displacement" valueReference="30" description="Absolute vertical displacement of the front bolster's left end, + up (the center plate follows the mean of both ends)" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="front_left_bolster_velocity" valueReference="31" description="Absolute vertical velocity of the front bolster's left end" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="front_right_bolster_displacement" valueReference="32" description="Absolute vertical displacement of the front bolster's right end, + up" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="front_right_bolster_velocity" valueReference="33" description="Absolute vertical velocity of the front bolster's right end" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="rear_left_bolster_displacement" valueReference="34" description="Absolute vertical displacement of the rear bolster's left end, + up" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="rear_left_bolster_velocity" valueReference="35" description="Absolute vertical velocity of the rear bolster's left end" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="rear_right_bolster_displacement" valueReference="36" description="Absolute vertical displacement of the rear bolster's right end, + up" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="rear_right_bolster_velocity" valueReference="37" description="Absolute vertical velocity of the rear bolster's right end" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="front_center_plate_force" valueReference="100" description="Force of the front bolster on the car body, + up (compressive): Mg/2 + k delta + c d(delta)/dt" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="rear_center_plate_force" valueReference="101" description="Force of the rear bolster on the car body, + up (compressive)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="bounce_displacement" valueReference="102" description="z: center-of-mass displacement from the static equilibrium, + up" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="bounce_velocity" valueReference="103" description="dz/dt" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="bounce_acceleration" valueReference="104" description="d2z/dt2 with the current inputs" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="pitch_angle" valueReference="105" description="theta, front end up" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="pitch_velocity" valueReference="106" description="dtheta/dt" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="pitch_acceleration" valueReference="107" description="d2theta/dt2 with the current inputs" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="front_acceleration" valueReference="108" description="Vertical acceleration of the car body above the front center plate" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="rear_acceleration" valueReference="109" description="Vertical acceleration of the car body above the rear center plate" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="kinetic_energy" valueReference="110" description="Kinetic energy of the car body" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="potential_energy" valueReference="111" description="Gravity M g z plus center-plate springs sum(P delta + k delta^2/2) with the current inputs" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="center_plate_work" valueReference="112" description="Work of the bolsters on car body + center plates since the start (exact over each step)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="damping_energy" valueReference="113" description="Energy dissipated in the center-plate dampers since the start" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="front_bolster_force_per_side" valueReference="114" description="Force of the car body on each end of the front bolster beyond the static load, + up: -(front_center_plate_force - Mg/2)/2" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="rear_bolster_force_per_side" valueReference="115" description="Force of the car body on each end of the rear bolster beyond the static load, + up" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="bounce_frequency" valueReference="140" description="sqrt(2k/M)/(2 pi): bounce on rigid bolsters" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="pitch_frequency" valueReference="141" description="sqrt(2k l^2/J)/(2 pi): pitch on rigid bolsters" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="static_center_plate_load" valueReference="142" description="P = M g/2 on each center plate" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
