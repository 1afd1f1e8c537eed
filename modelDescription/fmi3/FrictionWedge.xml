<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="FrictionWedge" instantiationToken="{7e77057d-b75b-13be-052d-7abad1be091d}" description="Vertical stick-slip dynamics of a three-piece bogie friction-wedge suspension (Lyu et al. 2021), exact at its events" version="0.1.0" generationTool="friction_wedge 0.1.0 (fmi3-slave, fmu-build)" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="FrictionWedge" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="FrictionWedge" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="2" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="dB"><BaseUnit/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="m.s"><BaseUnit m="1" s="1"/></Unit>
    <Unit name="m2.s"><BaseUnit m="2" s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="ExcitationSource">
      <Item name="InternalHarmonic" value="0" description="internal harmonic A cos(2 pi f t)"/>
      <Item name="Inputs" value="1" description="side-frame inputs"/>
    </EnumerationType>
    <EnumerationType name="Method">
      <Item name="Exact" value="0" description="exact piecewise closed form with certified events"/>
      <Item name="PaperRk4" value="1" description="the paper's fixed-step RK4 (0.001 in tau)"/>
    </EnumerationType>
    <EnumerationType name="StickRule">
      <Item name="Band" value="0" description="the paper's sticking band (eqs 20-21)"/>
      <Item name="Coulomb" value="1" description="two-face Coulomb admissibility"/>
    </EnumerationType>
    <EnumerationType name="ContactLossAction">
      <Item name="Warn" value="0" description="go on, set contact_lost and warn once per episode (fmi2Warning)"/>
      <Item name="Discard" value="1" description="fmi2Discard at the exact time a normal force turns negative"/>
      <Item name="Notice" value="2" description="as 0, but the step returns fmi2OK (the message is still logged)"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Every stick/slip mode switch, with its time, kind and bolster displacement"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logAll" description="Everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="2.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time" unit="s"/>
    <Float64 name="wedge_mass" valueReference="1" description="Mass of each wedge M_w" causality="parameter" variability="fixed" unit="kg" min="0.0" start="0.17"/>
    <Float64 name="bolster_mass" valueReference="2" description="Mass of the bolster M_b" causality="parameter" variability="fixed" unit="kg" min="0.0" start="0.7"/>
    <Float64 name="wedge_spring_stiffness" valueReference="3" description="Stiffness of each wedge spring group K_w" causality="parameter" variability="fixed" unit="N/m" min="0.0" start="2550.6"/>
    <Float64 name="bolster_spring_stiffness" valueReference="4" description="Stiffness of the bolster spring groups K_b" causality="parameter" variability="fixed" unit="N/m" min="0.0" start="5101.2"/>
    <Float64 name="wedge_angle" valueReference="5" description="Wedge angle alpha between wedge-bolster face and vertical" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" min="0.0" max="1.5707963267948966" start="0.6544984694978736"/>
    <Float64 name="side_frame_angle" valueReference="6" description="Side-frame angle gamma between column face and vertical (not 0)" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" min="-1.5707963267948966" max="1.5707963267948966" start="0.06981317007977318"/>
    <Float64 name="friction_coefficient_wedge_side_frame" valueReference="7" description="Coulomb friction coefficient wedge-side frame mu_ws" causality="parameter" variability="fixed" min="0.0" max="1.0" start="0.29"/>
    <Float64 name="friction_coefficient_wedge_bolster" valueReference="8" description="Coulomb friction coefficient wedge-bolster mu_wb" causality="parameter" variability="fixed" min="0.0" max="1.0" start="0.29"/>
    <Float64 name="wedge_spring_offset" valueReference="9" description="Wedge spring offset Y_w0: spring force -K_w (Y_w + Y_w0)" causality="parameter" variability="fixed" unit="m" start="-0.00346"/>
    <Float64 name="bolster_spring_offset" valueReference="10" description="Bolster spring offset Y_b0: spring force -K_b/2 (Y_b + Y_b0) per half" causality="parameter" variability="fixed" unit="m" start="0.00304"/>
    <Float64 name="gravity" valueReference="11" description="Gravitational acceleration" causality="parameter" variability="fixed" unit="m/s2" min="0.0" start="9.81"/>
    <Float64 name="initial_bolster_displacement" valueReference="12" description="Y_b at the start time" causality="parameter" variability="fixed" unit="m" start="0.0"/>
    <Float64 name="initial_bolster_velocity" valueReference="13" description="dY_b/dt at the start time" causality="parameter" variability="fixed" unit="m/s" start="0.0"/>
    <Float64 name="excitation_amplitude" valueReference="14" description="Amplitude A of the internal side-frame motion A cos(2 pi f t)" causality="parameter" variability="fixed" unit="m" min="0.0" start="0.015"/>
    <Float64 name="excitation_frequency" valueReference="15" description="Frequency f of the internal side-frame motion" causality="parameter" variability="fixed" unit="Hz" min="0.0" start="7.0"/>
    <Float64 name="bolster_static_load" valueReference="16" description="Constant load on the whole bolster, + down (e.g. the car-body share at rest): the bolster feels bolster_external_force - bolster_static_load" causality="parameter" variability="fixed" unit="N" start="0.0"/>
    <Enumeration name="excitation_source" valueReference="20" description="0: internal harmonic A cos(2 pi f t); 1: side-frame inputs" causality="parameter" variability="fixed" declaredType="ExcitationSource" start="0"/>
    <Enumeration name="solver_method" valueReference="21" description="0: exact piecewise closed form with certified events; 1: the paper's fixed-step RK4 (0.001 in tau)" causality="parameter" variability="fixed" declaredType="Method" start="0"/>
    <Enumeration name="stick_rule" valueReference="22" description="0: the paper's sticking band (eqs 20-21); 1: two-face Coulomb admissibility" causality="parameter" variability="fixed" declaredType="StickRule" start="0"/>
    <Enumeration name="contact_loss_action" valueReference="23" description="0: go on, set contact_lost and warn once per episode (fmi2Warning); 1: fmi2Discard at the exact time a normal force turns negative; 2: as 0, but the step returns fmi2OK (the message is still logged)" causality="parameter" variability="fixed" declaredType="ContactLossAction" start="0"/>
    <Float64 name="side_frame_displacement" valueReference="30" description="Side-frame vertical displacement Y_s (used with excitation_source = 1)" causality="input" variability="continuous" unit="m" start="0.0"/>
    <Float64 name="side_frame_velocity" valueReference="31" description="Side-frame vertical velocity (used with excitation_source = 1)" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="side_frame_acceleration" valueReference="32" description="Side-frame vertical acceleration, drives the relative motion (used with excitation_source = 1)" causality="input" variability="continuous" unit="m/s2" start="0.0"/>
    <Float64 name="bolster_external_force" valueReference="33" description="Vertical force on the whole bolster from the car body, + up" causality="input" variability="continuous" unit="N" start="0.0"/>
    <Float64 name="bolster_displacement" valueReference="100" description="Y_b: bolster displacement relative to the side frame" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="bolster_velocity" valueReference="101" description="dY_b/dt relative to the side frame" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="bolster_acceleration" valueReference="102" description="d2Y_b/dt2 relative to the side frame (0 while stuck)" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="excitation_displacement" valueReference="103" description="Side-frame displacement Y_s" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="excitation_velocity" valueReference="104" description="Side-frame velocity" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="excitation_acceleration" valueReference="105" description="Side-frame acceleration" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="wedge_vertical_displacement" valueReference="106" description="Y_w = Gamma Y_b relative to the side frame" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="wedge_horizontal_displacement" valueReference="107" description="X_w = tan(gamma) Y_w" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="normal_force_wedge_side_frame" valueReference="108" description="Normal force N_s between each wedge and the side frame (+ pressing)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="friction_force_wedge_side_frame" valueReference="109" description="Friction on each wedge from the side frame, along the column face upwards" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="normal_force_wedge_bolster" valueReference="110" description="Normal force N_b between each wedge and the bolster (+ pressing)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="friction_force_wedge_bolster" valueReference="111" description="Friction on each wedge from the bolster, along the bolster face upwards" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="force_on_side_frame" valueReference="112" description="Vertical force of the whole suspension on the side frame, + down" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="friction_energy" valueReference="113" description="Energy dissipated by friction on all faces since the start" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="isolation_rate" valueReference="114" description="Vibration isolation rate (eq 22) over the completed excitation periods, RMS about the mean" causality="output" variability="discrete" initial="calculated" unit="dB"/>
    <Float64 name="isolation_rate_with_offset" valueReference="115" description="Vibration isolation rate (eq 22) over the completed excitation periods, RMS with the static offset" causality="output" variability="discrete" initial="calculated" unit="dB"/>
    <Float64 name="bolster_absolute_displacement" valueReference="116" description="Y_s + Y_b: bolster displacement in the inertial frame, + up" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="bolster_absolute_velocity" valueReference="117" description="Bolster velocity in the inertial frame" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="bolster_absolute_acceleration" valueReference="118" description="Bolster acceleration in the inertial frame" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Int32 name="stick_count" valueReference="120" description="Stick intervals entered since the start" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="sliding_direction" valueReference="121" description="+1 sliding up, -1 sliding down, 0 stuck" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="completed_periods" valueReference="122" description="Excitation periods completed since the start" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="sticking" valueReference="130" description="Both wedge faces stuck" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="contact_lost" valueReference="131" description="A normal force is negative: the bilateral contact model is invalid" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="natural_frequency" valueReference="140" description="omega_0/(2 pi) = sqrt(K_b/M_b)/(2 pi) (eq 9)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="Hz"/>
    <Float64 name="coefficient_f_up" valueReference="141" description="Nondimensional f+ of eq 12 (sliding up)" causality="calculatedParameter" variability="fixed" initial="calculated"/>
    <Float64 name="coefficient_h_up" valueReference="142" description="Nondimensional h+ of eq 12 (constant term)" causality="calculatedParameter" variability="fixed" initial="calculated"/>
    <Float64 name="coefficient_l_up" valueReference="143" description="Nondimensional l+ of eq 12 (factor of 1 - a psi^2 cos)" causality="calculatedParameter" variability="fixed" initial="calculated"/>
    <Float64 name="coefficient_f_down" valueReference="144" description="Nondimensional f- of eq 12 (sliding down)" causality="calculatedParameter" variability="fixed" initial="calculated"/>
    <Float64 name="coefficient_h_down" valueReference="145" description="Nondimensional h- of eq 12" causality="calculatedParameter" variability="fixed" initial="calculated"/>
    <Float64 name="coefficient_l_down" valueReference="146" description="Nondimensional l- of eq 12" causality="calculatedParameter" variability="fixed" initial="calculated"/>
    <Float64 name="harmonic_balance_amplitude" valueReference="147" description="Amplitude of Y_b by first-order harmonic balance (eq 19a); 0 where it has no solution" causality="calculatedParameter" variability="fixed" initial="calculated" unit="m"/>
    <Float64 name="harmonic_balance_phase" valueReference="148" description="Phase theta of the harmonic-balance solution (eq 19b, sign corrected)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="rad"/>
    <Float64 name="harmonic_balance_isolation_rate" valueReference="149" description="Isolation rate (eq 22) of the harmonic-balance solution; 0 where it has no solution" causality="calculatedParameter" variability="fixed" initial="calculated" unit="dB"/>
    <Float64 name="displacement_integral" valueReference="160" description="Integral of Y_b over time since the start (the isolation rate's mean)" causality="local" variability="continuous" initial="calculated" unit="m.s"/>
    <Float64 name="displacement_squared_integral" valueReference="161" description="Integral of Y_b^2 over time since the start (the isolation rate's RMS)" causality="local" variability="continuous" initial="calculated" unit="m2.s"/>
    <Float64 name="der_bolster_displacement" valueReference="170" description="Time derivative of bolster_displacement (0 while stuck)" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="100"/>
    <Float64 name="der_bolster_velocity" valueReference="171" description="Time derivative of bolster_velocity (0 while stuck)" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="101"/>
    <Float64 name="der_friction_energy" valueReference="172" description="Friction power: time derivative of friction_energy" causality="local" variability="continuous" initial="calculated" unit="W" derivative="113"/>
    <Float64 name="der_displacement_integral" valueReference="173" description="Time derivative of displacement_integral (Y_b)" causality="local" variability="continuous" initial="calculated" unit="m" derivative="160"/>
    <Float64 name="der_displacement_squared_integral" valueReference="174" description="Time derivative of displacement_squared_integral (Y_b^2)" causality="local" variability="continuous" initial="calculated" unit="m2" derivative="161"/>
    <Float64 name="event_indicator_0" valueReference="200" description="Event indicator (Model Exchange): an event is a change of sign" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="event_indicator_1" valueReference="201" description="Event indicator (Model Exchange): an event is a change of sign" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="event_indicator_2" valueReference="202" description="Event indicator (Model Exchange): an event is a change of sign" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="event_indicator_3" valueReference="203" description="Event indicator (Model Exchange): an event is a change of sign" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="event_indicator_4" valueReference="204" description="Event indicator (Model Exchange): an event is a change of sign" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="event_indicator_5" valueReference="205" description="Event indicator (Model Exchange): an event is a change of sign" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="event_indicator_6" valueReference="206" description="Event indicator (Model Exchange): an event is a change of sign" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="event_indicator_7" valueReference="207" description="Event indicator (Model Exchange): an event is a change of sign" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="event_indicator_8" valueReference="208" description="Event indicator (Model Exchange): an event is a change of sign" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="event_indicator_9" valueReference="209" description="Event indicator (Model Exchange): an event is a change of sign" causality="local" variability="continuous" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="100"/>
    <Output valueReference="101"/>
    <Output valueReference="102"/>
    <Output valueReference="103"/>
    <Output valueReference="104"/>
    <Output valueReference="105"/>
    <Output valueReference="106"/>
    <Output valueReference="107"/>
    <Output valueReference="108"/>
    <Output valueReference="109"/>
    <Output valueReference="110"/>
    <Output valueReference="111"/>
    <Output valueReference="112"/>
    <Output valueReference="113"/>
    <Output valueReference="114"/>
    <Output valueReference="115"/>
    <Output valueReference="116"/>
    <Output valueReference="117"/>
    <Output valueReference="118"/>
    <Output valueReference="120"/>
    <Output valueReference="121"/>
    <Output valueReference="122"/>
    <Output valueReference="130"/>
    <Output valueReference="131"/>
    <ContinuousStateDerivative valueReference="170"/>
    <ContinuousStateDerivative valueReference="171"/>
    <ContinuousStateDerivative valueReference="172"/>
    <ContinuousStateDerivative valueReference="173"/>
    <ContinuousStateDerivative valueReference="174"/>
    <InitialUnknown valueReference="100"/>
    <InitialUnknown valueReference="101"/>
    <InitialUnknown valueReference="102"/>
    <InitialUnknown valueReference="103"/>
    <InitialUnknown valueReference="104"/>
    <InitialUnknown valueReference="105"/>
    <InitialUnknown valueReference="106"/>
    <InitialUnknown valueReference="107"/>
    <InitialUnknown valueReference="108"/>
    <InitialUnknown valueReference="109"/>
    <InitialUnknown valueReference="110"/>
    <InitialUnknown valueReference="111"/>
    <InitialUnknown valueReference="112"/>
    <InitialUnknown valueReference="113"/>
    <InitialUnknown valueReference="114"/>
    <InitialUnknown valueReference="115"/>
    <InitialUnknown valueReference="116"/>
    <InitialUnknown valueReference="117"/>
    <InitialUnknown valueReference="118"/>
    <InitialUnknown valueReference="120"/>
    <InitialUnknown valueReference="121"/>
    <InitialUnknown valueReference="122"/>
    <InitialUnknown valueReference="130"/>
    <InitialUnknown valueReference="131"/>
    <InitialUnknown valueReference="140"/>
    <InitialUnknown valueReference="141"/>
    <InitialUnknown valueReference="142"/>
    <InitialUnknown valueReference="143"/>
    <InitialUnknown valueReference="144"/>
    <InitialUnknown valueReference="145"/>
    <InitialUnknown valueReference="146"/>
    <InitialUnknown valueReference="147"/>
    <InitialUnknown valueReference="148"/>
    <InitialUnknown valueReference="149"/>
    <InitialUnknown valueReference="160"/>
    <InitialUnknown valueReference="161"/>
    <InitialUnknown valueReference="170"/>
    <InitialUnknown valueReference="171"/>
    <InitialUnknown valueReference="172"/>
    <InitialUnknown valueReference="173"/>
    <InitialUnknown valueReference="174"/>
    <EventIndicator valueReference="200"/>
    <EventIndicator valueReference="201"/>
    <EventIndicator valueReference="202"/>
    <EventIndicator valueReference="203"/>
    <EventIndicator valueReference="204"/>
    <EventIndicator valueReference="205"/>
    <EventIndicator valueReference="206"/>
    <EventIndicator valueReference="207"/>
    <EventIndicator valueReference="208"/>
    <EventIndicator valueReference="209"/>
  </ModelStructure>
</fmiModelDescription>
