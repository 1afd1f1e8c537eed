//! The variables of the FrictionWedge FMU, each declared once with the way the model reads
//! and writes it (the contract with hosts: names and value references never change
//! silently), the code tables of its Integer choices, and the rest of its interface. Value
//! references: parameters 1–29, inputs 30–39, outputs 100–139, calculated parameters 140–159.

use std::f64::consts::{FRAC_PI_2, PI};

use fmi_core::variables::{unit, IntegerEnum, ModelInfo, Unit, METRE, RADIAN};

use super::FrictionWedge;
use crate::model::limits;
use crate::solver::{ExcitationSource, Method, StickRule};

const INF: f64 = f64::INFINITY;

fmi_core::variables! {
    impl FrictionWedge;

    // Parameters: the model's (start values `Parameters::default()`, Table 1), the initial
    // state, the internal excitation, the static load.
    wedge_mass: Float64(0.17) = 1, Parameter unit("kg") range(0.0, INF)
        about("Mass of each wedge M_w")
        => field(settings.params.wedge_mass);
    bolster_mass: Float64(0.7) = 2, Parameter unit("kg") range(0.0, INF)
        about("Mass of the bolster M_b")
        => field(settings.params.bolster_mass);
    wedge_spring_stiffness: Float64(2550.6) = 3, Parameter unit("N/m") range(0.0, INF)
        about("Stiffness of each wedge spring group K_w")
        => field(settings.params.wedge_spring_stiffness);
    bolster_spring_stiffness: Float64(5101.2) = 4, Parameter unit("N/m") range(0.0, INF)
        about("Stiffness of the bolster spring groups K_b")
        => field(settings.params.bolster_spring_stiffness);
    wedge_angle: Float64(0.654_498_469_497_873_6) = 5, Parameter unit("rad") display("deg")
        range(0.0, FRAC_PI_2)
        about("Wedge angle alpha between wedge-bolster face and vertical")
        => field(settings.params.wedge_angle);
    side_frame_angle: Float64(0.069_813_170_079_773_18) = 6, Parameter unit("rad") display("deg")
        range(-FRAC_PI_2, FRAC_PI_2)
        about("Side-frame angle gamma between column face and vertical (not 0)")
        => field(settings.params.side_frame_angle);
    friction_coefficient_wedge_side_frame: Float64(0.29) = 7, Parameter range(0.0, 1.0)
        about("Coulomb friction coefficient wedge-side frame mu_ws")
        => field(settings.params.friction_coefficient_wedge_side_frame);
    friction_coefficient_wedge_bolster: Float64(0.29) = 8, Parameter range(0.0, 1.0)
        about("Coulomb friction coefficient wedge-bolster mu_wb")
        => field(settings.params.friction_coefficient_wedge_bolster);
    wedge_spring_offset: Float64(-0.00346) = 9, Parameter unit("m")
        about("Wedge spring offset Y_w0: spring force -K_w (Y_w + Y_w0)")
        => field(settings.params.wedge_spring_offset);
    bolster_spring_offset: Float64(0.00304) = 10, Parameter unit("m")
        about("Bolster spring offset Y_b0: spring force -K_b/2 (Y_b + Y_b0) per half")
        => field(settings.params.bolster_spring_offset);
    gravity: Float64(9.81) = 11, Parameter unit("m/s2") range(0.0, INF)
        about("Gravitational acceleration")
        => field(settings.params.gravity);
    initial_bolster_displacement: Float64(0.0) = 12, Parameter unit("m")
        about("Y_b at the start time")
        => field(settings.initial_displacement);
    initial_bolster_velocity: Float64(0.0) = 13, Parameter unit("m/s")
        about("dY_b/dt at the start time")
        => field(settings.initial_velocity);
    excitation_amplitude: Float64(0.015) = 14, Parameter unit("m") range(0.0, INF)
        about("Amplitude A of the internal side-frame motion A cos(2 pi f t)")
        => field(settings.excitation.amplitude);
    excitation_frequency: Float64(7.0) = 15, Parameter unit("Hz") range(0.0, INF)
        about("Frequency f of the internal side-frame motion")
        => field(settings.excitation.frequency);
    bolster_static_load: Float64(0.0) = 16, Parameter unit("N")
        about("Constant load on the whole bolster, + down (e.g. the car-body share at rest): \
               the bolster feels bolster_external_force - bolster_static_load")
        => field(settings.static_load);

    // Choices: each selects a variant of an enumeration by its code (the tables below).
    excitation_source: Int32 = 20, Parameter codes(ExcitationSource::CODES)
        => field(settings.excitation_source);
    solver_method: Int32 = 21, Parameter codes(Method::CODES)
        => field(settings.solver_method);
    stick_rule: Int32 = 22, Parameter codes(StickRule::CODES)
        => field(settings.stick_rule);
    contact_loss_action: Int32 = 23, Parameter codes(ContactLossAction::CODES)
        => field(settings.contact_loss_action);

    // Inputs: |value| within the model's limits, the derivative of order n within that bound
    // times the largest angular frequency to the n.
    side_frame_displacement: Float64(0.0) = 30, Input unit("m")
        about("Side-frame vertical displacement Y_s (used with excitation_source = 1)")
        => input(settings.inputs.side_frame_displacement, limits::MAX_LENGTH);
    side_frame_velocity: Float64(0.0) = 31, Input unit("m/s")
        about("Side-frame vertical velocity (used with excitation_source = 1)")
        => input(settings.inputs.side_frame_velocity, limits::MAX_VELOCITY);
    side_frame_acceleration: Float64(0.0) = 32, Input unit("m/s2")
        about("Side-frame vertical acceleration, drives the relative motion (used with \
               excitation_source = 1)")
        => input(settings.inputs.side_frame_acceleration, limits::MAX_ACCELERATION);
    bolster_external_force: Float64(0.0) = 33, Input unit("N")
        about("Vertical force on the whole bolster from the car body, + up")
        => input(settings.inputs.bolster_external_force, limits::MAX_FORCE);

    // Outputs, with the inputs set so far applied, computed once when first read after a
    // change; the bolster's state straight from the simulator.
    bolster_displacement: Float64 = 100, Output unit("m")
        about("Y_b: bolster displacement relative to the side frame")
        => get(|m| m.state_or_output(|s| s.bolster_displacement, |o| o.bolster_displacement));
    bolster_velocity: Float64 = 101, Output unit("m/s")
        about("dY_b/dt relative to the side frame")
        => get(|m| m.state_or_output(|s| s.bolster_velocity, |o| o.bolster_velocity));
    bolster_acceleration: Float64 = 102, Output unit("m/s2")
        about("d2Y_b/dt2 relative to the side frame (0 while stuck)")
        => get(|m| m.with_outputs(|o| o.bolster_acceleration));
    excitation_displacement: Float64 = 103, Output unit("m")
        about("Side-frame displacement Y_s")
        => get(|m| m.with_outputs(|o| o.excitation_displacement));
    excitation_velocity: Float64 = 104, Output unit("m/s")
        about("Side-frame velocity")
        => get(|m| m.with_outputs(|o| o.excitation_velocity));
    excitation_acceleration: Float64 = 105, Output unit("m/s2")
        about("Side-frame acceleration")
        => get(|m| m.with_outputs(|o| o.excitation_acceleration));
    wedge_vertical_displacement: Float64 = 106, Output unit("m")
        about("Y_w = Gamma Y_b relative to the side frame")
        => get(|m| m.with_outputs(|o| o.wedge_vertical_displacement));
    wedge_horizontal_displacement: Float64 = 107, Output unit("m")
        about("X_w = tan(gamma) Y_w")
        => get(|m| m.with_outputs(|o| o.wedge_horizontal_displacement));
    normal_force_wedge_side_frame: Float64 = 108, Output unit("N")
        about("Normal force N_s between each wedge and the side frame (+ pressing)")
        => get(|m| m.with_outputs(|o| o.forces.normal_side_frame));
    friction_force_wedge_side_frame: Float64 = 109, Output unit("N")
        about("Friction on each wedge from the side frame, along the column face upwards")
        => get(|m| m.with_outputs(|o| o.forces.friction_side_frame));
    normal_force_wedge_bolster: Float64 = 110, Output unit("N")
        about("Normal force N_b between each wedge and the bolster (+ pressing)")
        => get(|m| m.with_outputs(|o| o.forces.normal_bolster));
    friction_force_wedge_bolster: Float64 = 111, Output unit("N")
        about("Friction on each wedge from the bolster, along the bolster face upwards")
        => get(|m| m.with_outputs(|o| o.forces.friction_bolster));
    force_on_side_frame: Float64 = 112, Output unit("N")
        about("Vertical force of the whole suspension on the side frame, + down")
        => get(|m| m.with_outputs(|o| o.force_on_side_frame));
    friction_energy: Float64 = 113, Output unit("J")
        about("Energy dissipated by friction on all faces since the start")
        => get(|m| m.with_outputs(|o| o.friction_energy));
    isolation_rate: Float64 = 114, Output discrete() unit("dB")
        about("Vibration isolation rate (eq 22) over the completed excitation periods, RMS \
               about the mean")
        => get(|m| m.with_outputs(|o| o.isolation_rate));
    isolation_rate_with_offset: Float64 = 115, Output discrete() unit("dB")
        about("Vibration isolation rate (eq 22) over the completed excitation periods, RMS \
               with the static offset")
        => get(|m| m.with_outputs(|o| o.isolation_rate_with_offset));
    bolster_absolute_displacement: Float64 = 116, Output unit("m")
        about("Y_s + Y_b: bolster displacement in the inertial frame, + up")
        => get(|m| m.with_outputs(|o| o.excitation_displacement + o.bolster_displacement));
    bolster_absolute_velocity: Float64 = 117, Output unit("m/s")
        about("Bolster velocity in the inertial frame")
        => get(|m| m.with_outputs(|o| o.excitation_velocity + o.bolster_velocity));
    bolster_absolute_acceleration: Float64 = 118, Output unit("m/s2")
        about("Bolster acceleration in the inertial frame")
        => get(|m| m.with_outputs(|o| o.excitation_acceleration + o.bolster_acceleration));
    stick_count: Int32 = 120, Output
        about("Stick intervals entered since the start")
        => get(|m| m.with_outputs(|o| saturated(o.stick_count)));
    sliding_direction: Int32 = 121, Output
        about("+1 sliding up, -1 sliding down, 0 stuck")
        => get(|m| m.with_outputs(|o| o.sliding_direction));
    completed_periods: Int32 = 122, Output
        about("Excitation periods completed since the start")
        => get(|m| m.with_outputs(|o| saturated(o.completed_periods)));
    sticking: Boolean = 130, Output
        about("Both wedge faces stuck")
        => get(|m| m.with_outputs(|o| o.sticking));
    contact_lost: Boolean = 131, Output
        about("A normal force is negative: the bilateral contact model is invalid")
        => get(|m| m.with_outputs(|o| o.contact_lost));

    // Calculated parameters: from the parameters, the coefficients of eq 12 and the
    // harmonic balance (eq 19).
    natural_frequency: Float64 = 140, CalculatedParameter unit("Hz")
        about("omega_0/(2 pi) = sqrt(K_b/M_b)/(2 pi) (eq 9)")
        => get(|m| m.calculated(|p, _, _| p.natural_angular_frequency() / (2.0 * PI)));
    coefficient_f_up: Float64 = 141, CalculatedParameter
        about("Nondimensional f+ of eq 12 (sliding up)")
        => get(|m| m.calculated(|p, c, _| c.up.nondimensional(p).0));
    coefficient_h_up: Float64 = 142, CalculatedParameter
        about("Nondimensional h+ of eq 12 (constant term)")
        => get(|m| m.calculated(|p, c, _| c.up.nondimensional(p).1));
    coefficient_l_up: Float64 = 143, CalculatedParameter
        about("Nondimensional l+ of eq 12 (factor of 1 - a psi^2 cos)")
        => get(|m| m.calculated(|p, c, _| c.up.nondimensional(p).2));
    coefficient_f_down: Float64 = 144, CalculatedParameter
        about("Nondimensional f- of eq 12 (sliding down)")
        => get(|m| m.calculated(|p, c, _| c.down.nondimensional(p).0));
    coefficient_h_down: Float64 = 145, CalculatedParameter
        about("Nondimensional h- of eq 12")
        => get(|m| m.calculated(|p, c, _| c.down.nondimensional(p).1));
    coefficient_l_down: Float64 = 146, CalculatedParameter
        about("Nondimensional l- of eq 12")
        => get(|m| m.calculated(|p, c, _| c.down.nondimensional(p).2));
    harmonic_balance_amplitude: Float64 = 147, CalculatedParameter unit("m")
        about("Amplitude of Y_b by first-order harmonic balance (eq 19a); 0 where it has no \
               solution")
        => get(|m| m.calculated(|_, _, hb| hb.map_or(0.0, |h| h.amplitude_m)));
    harmonic_balance_phase: Float64 = 148, CalculatedParameter unit("rad")
        about("Phase theta of the harmonic-balance solution (eq 19b, sign corrected)")
        => get(|m| m.calculated(|_, _, hb| hb.map_or(0.0, |h| h.phase)));
    harmonic_balance_isolation_rate: Float64 = 149, CalculatedParameter unit("dB")
        about("Isolation rate (eq 22) of the harmonic-balance solution; 0 where it has no \
               solution")
        => get(|m| m.calculated(|_, _, hb| hb.map_or(0.0, |h| h.isolation_rate_db)));
}

/// A count as an fmi2Integer (saturated at `i32::MAX`).
fn saturated(n: u64) -> i32 {
    n.min(i32::MAX as u64) as i32
}

/// What the FMU does when a normal force turns negative (`contact_loss_action`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactLossAction {
    /// Go on, set `contact_lost` and warn once per episode.
    Warn,
    /// End the step with fmi2Discard at the time of the loss.
    Discard,
    /// As `Warn`, but the step returns fmi2OK (the message is logged as a notice).
    Notice,
}

fmi_core::integer_codes! {
    impl ExcitationSource {
        0 => InternalHarmonic("internal harmonic"): "internal harmonic A cos(2 pi f t)",
        1 => Inputs("inputs"): "side-frame inputs",
    }
}

fmi_core::integer_codes! {
    impl Method {
        0 => Exact("exact"): "exact piecewise closed form with certified events",
        1 => PaperRk4("paper RK4"): "the paper's fixed-step RK4 (0.001 in tau)",
    }
}

fmi_core::integer_codes! {
    impl StickRule {
        0 => Band("band"): "the paper's sticking band (eqs 20-21)",
        1 => Coulomb("Coulomb"): "two-face Coulomb admissibility",
    }
}

fmi_core::integer_codes! {
    impl ContactLossAction {
        0 => Warn("continue and warn"):
            "go on, set contact_lost and warn once per episode (fmi2Warning)",
        1 => Discard("discard"): "fmi2Discard at the exact time a normal force turns negative",
        2 => Notice("continue, log, return fmi2OK"):
            "as 0, but the step returns fmi2OK (the message is still logged)",
    }
}

static UNITS: [Unit; 12] = [
    unit("kg", (1, 0, 0)),
    METRE,
    unit("m/s", (0, 1, -1)),
    unit("m/s2", (0, 1, -2)),
    unit("N", (1, 1, -2)),
    unit("N/m", (1, 0, -2)),
    unit("J", (1, 2, -2)),
    unit("Hz", (0, 0, -1)),
    RADIAN,
    unit("s", (0, 0, 1)),
    unit("dB", (0, 0, 0)),
    unit("1", (0, 0, 0)),
];

/// Identity and interface of the FrictionWedge FMU.
pub static INFO: ModelInfo = ModelInfo {
    model_identifier: "FrictionWedge",
    description: "Vertical stick-slip dynamics of a three-piece bogie friction-wedge \
                  suspension (Lyu et al. 2021), exact at its events",
    version: env!("CARGO_PKG_VERSION"),
    variables: VARIABLES,
    units: &UNITS,
    default_experiment: (0.0, 2.0, 0.001),
    max_output_derivative_order: 2,
    events_description: "Every stick/slip mode switch, with its time, kind and bolster \
                         displacement",
    generation_tool: fmi_core::generation_tool!(),
};
