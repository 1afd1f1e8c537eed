<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="TrackIrregularity" guid="{1d357648-0313-fc10-de34-e570748abec6}" description="Vertical track irregularity (FRA track-class PSD, seeded random phases) under the four side frames of a wagon on two bogies, with the wheelbase and bogie-spacing delays" version="0.1.0" generationTool="vehicle 0.1.0 (fmi2-slave, fmu-build)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="TrackIrregularity" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="3" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Category name="logEvents" description="Discrete events (the track model has none)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logAll" description="Everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="speed" valueReference="1" description="Running speed V (default 60 km/h)" causality="parameter" variability="fixed">
      <Real unit="m/s" min="0.0" start="16.666666666666668"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="bogie_half_spacing" valueReference="2" description="Half the bogie center distance l: the rear bogie sees the front bogie's track 2l/V later" causality="parameter" variability="fixed">
      <Real unit="m" min="0.0" start="2.705"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="half_wheelbase" valueReference="3" description="Half the bogie wheelbase a: a side frame moves with the mean rail height under its two axles" causality="parameter" variability="fixed">
      <Real unit="m" min="0.0" start="0.914"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="shortest_wavelength" valueReference="4" description="Shortest wavelength of the profile" causality="parameter" variability="fixed">
      <Real unit="m" min="0.0" start="1.0"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="longest_wavelength" valueReference="5" description="Longest wavelength of the profile" causality="parameter" variability="fixed">
      <Real unit="m" min="0.0" start="100.0"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="fade_in_distance" valueReference="6" description="Length of the C3 fade-in of the profile at the start (everything starts at rest)" causality="parameter" variability="fixed">
      <Real unit="m" min="0.0" start="20.0"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="track_class" valueReference="20" description="FRA track class 1..6 of the vertical-profile PSD" causality="parameter" variability="fixed">
      <Integer min="1" max="6" start="4"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="seed" valueReference="21" description="Seed of the random phases (SplitMix64)" causality="parameter" variability="fixed">
      <Integer min="-2147483648" max="2147483647" start="1"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="component_count" valueReference="22" description="Number of cosines per rail" causality="parameter" variability="fixed">
      <Integer min="1" max="100000" start="512"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="front_left_side_frame_displacement" valueReference="100" description="Vertical displacement of the front-left side frame, + up" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="front_left_side_frame_velocity" valueReference="101" description="Vertical velocity of the front-left side frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="front_left_side_frame_acceleration" valueReference="102" description="Vertical acceleration of the front-left side frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="front_right_side_frame_displacement" valueReference="103" description="Vertical displacement of the front-right side frame, + up" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="front_right_side_frame_velocity" valueReference="104" description="Vertical velocity of the front-right side frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="front_right_side_frame_acceleration" valueReference="105" description="Vertical acceleration of the front-right side frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="rear_left_side_frame_displacement" valueReference="106" description="Vertical displacement of the rear-left side frame, + up" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="rear_left_side_frame_velocity" valueReference="107" description="Vertical velocity of the rear-left side frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="rear_left_side_frame_acceleration" valueReference="108" description="Vertical acceleration of the rear-left side frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="rear_right_side_frame_displacement" valueReference="109" description="Vertical displacement of the rear-right side frame, + up" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="rear_right_side_frame_velocity" valueReference="110" description="Vertical velocity of the rear-right side frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="rear_right_side_frame_acceleration" valueReference="111" description="Vertical acceleration of the rear-right side frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="profile_standard_deviation" valueReference="140" description="Standard deviation of each rail's profile after the fade-in, sqrt(sum a_n^2/2)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
