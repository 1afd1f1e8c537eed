//! The FrictionWedge FMU: the variable table (the contract with hosts) and the mapping of
//! value references onto the model and solver. The generic FMI layer drives it through
//! [`SlaveModel`].

use std::borrow::Cow;
use std::cell::OnceCell;

use serde::{Deserialize, Serialize};

use crate::model::limits;
use crate::model::{HarmonicBalance, Parameters};
use crate::solver::{
    Advance, Event, Excitation, ExcitationSource, InputTrajectory, Method, Mode, Outputs, Signal,
    Simulator, SolverOptions, SolverState, StickRule,
};
use fmi2_slave::checks::{
    bounded_input, bounded_input_derivative, restore_model_state, save_model_state,
};
use fmi2_slave::variables::{
    calculated, in_degrees, output, param, ranged, unit, var, Causality as C, Kind, ModelInfo,
    Unit, Variability as V, Variable, METRE, RADIAN,
};
use fmi2_slave::{Log, LogCategory, SlaveModel, StepOutcome};

/// Value references, grouped: parameters 1–29, inputs 30–39, outputs 100–139, calculated
/// parameters 140–159.
pub mod vr {
    #![allow(missing_docs)]
    pub const WEDGE_MASS: u32 = 1;
    pub const BOLSTER_MASS: u32 = 2;
    pub const WEDGE_SPRING_STIFFNESS: u32 = 3;
    pub const BOLSTER_SPRING_STIFFNESS: u32 = 4;
    pub const WEDGE_ANGLE: u32 = 5;
    pub const SIDE_FRAME_ANGLE: u32 = 6;
    pub const MU_WEDGE_SIDE_FRAME: u32 = 7;
    pub const MU_WEDGE_BOLSTER: u32 = 8;
    pub const WEDGE_SPRING_OFFSET: u32 = 9;
    pub const BOLSTER_SPRING_OFFSET: u32 = 10;
    pub const GRAVITY: u32 = 11;
    pub const INITIAL_BOLSTER_DISPLACEMENT: u32 = 12;
    pub const INITIAL_BOLSTER_VELOCITY: u32 = 13;
    pub const EXCITATION_AMPLITUDE: u32 = 14;
    pub const EXCITATION_FREQUENCY: u32 = 15;
    pub const BOLSTER_STATIC_LOAD: u32 = 16;
    pub const EXCITATION_SOURCE: u32 = 20;
    pub const SOLVER_METHOD: u32 = 21;
    pub const STICK_RULE: u32 = 22;
    pub const CONTACT_LOSS_ACTION: u32 = 23;
    pub const SIDE_FRAME_DISPLACEMENT: u32 = 30;
    pub const SIDE_FRAME_VELOCITY: u32 = 31;
    pub const SIDE_FRAME_ACCELERATION: u32 = 32;
    pub const BOLSTER_EXTERNAL_FORCE: u32 = 33;
    pub const BOLSTER_DISPLACEMENT: u32 = 100;
    pub const BOLSTER_VELOCITY: u32 = 101;
    pub const BOLSTER_ACCELERATION: u32 = 102;
    pub const EXCITATION_DISPLACEMENT: u32 = 103;
    pub const EXCITATION_VELOCITY: u32 = 104;
    pub const EXCITATION_ACCELERATION: u32 = 105;
    pub const WEDGE_VERTICAL_DISPLACEMENT: u32 = 106;
    pub const WEDGE_HORIZONTAL_DISPLACEMENT: u32 = 107;
    pub const NORMAL_FORCE_WEDGE_SIDE_FRAME: u32 = 108;
    pub const FRICTION_FORCE_WEDGE_SIDE_FRAME: u32 = 109;
    pub const NORMAL_FORCE_WEDGE_BOLSTER: u32 = 110;
    pub const FRICTION_FORCE_WEDGE_BOLSTER: u32 = 111;
    pub const FORCE_ON_SIDE_FRAME: u32 = 112;
    pub const FRICTION_ENERGY: u32 = 113;
    pub const ISOLATION_RATE: u32 = 114;
    pub const ISOLATION_RATE_WITH_OFFSET: u32 = 115;
    pub const BOLSTER_ABSOLUTE_DISPLACEMENT: u32 = 116;
    pub const BOLSTER_ABSOLUTE_VELOCITY: u32 = 117;
    pub const BOLSTER_ABSOLUTE_ACCELERATION: u32 = 118;
    pub const STICK_COUNT: u32 = 120;
    pub const SLIDING_DIRECTION: u32 = 121;
    pub const COMPLETED_PERIODS: u32 = 122;
    pub const STICKING: u32 = 130;
    pub const CONTACT_LOST: u32 = 131;
    pub const NATURAL_FREQUENCY: u32 = 140;
    pub const COEFFICIENT_F_UP: u32 = 141;
    pub const COEFFICIENT_H_UP: u32 = 142;
    pub const COEFFICIENT_L_UP: u32 = 143;
    pub const COEFFICIENT_F_DOWN: u32 = 144;
    pub const COEFFICIENT_H_DOWN: u32 = 145;
    pub const COEFFICIENT_L_DOWN: u32 = 146;
    pub const HB_AMPLITUDE: u32 = 147;
    pub const HB_PHASE: u32 = 148;
    pub const HB_ISOLATION_RATE: u32 = 149;
}

const INF: f64 = f64::INFINITY;

/// Every variable of the FMU, sorted by value reference. Start values equal
/// [`Parameters::default`] (checked by a test).
pub static VARIABLES: [Variable; 58] = [
    ranged(param("wedge_mass", vr::WEDGE_MASS, 0.17, Some("kg"), "Mass of each wedge M_w"), 0.0, INF),
    ranged(param("bolster_mass", vr::BOLSTER_MASS, 0.7, Some("kg"), "Mass of the bolster M_b"), 0.0, INF),
    ranged(param("wedge_spring_stiffness", vr::WEDGE_SPRING_STIFFNESS, 2550.6, Some("N/m"), "Stiffness of each wedge spring group K_w"), 0.0, INF),
    ranged(param("bolster_spring_stiffness", vr::BOLSTER_SPRING_STIFFNESS, 5101.2, Some("N/m"), "Stiffness of the bolster spring groups K_b"), 0.0, INF),
    ranged(in_degrees(param("wedge_angle", vr::WEDGE_ANGLE, 0.654_498_469_497_873_6, Some("rad"), "Wedge angle alpha between wedge-bolster face and vertical")), 0.0, std::f64::consts::FRAC_PI_2),
    ranged(in_degrees(param("side_frame_angle", vr::SIDE_FRAME_ANGLE, 0.069_813_170_079_773_18, Some("rad"), "Side-frame angle gamma between column face and vertical (not 0)")), -std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
    ranged(param("friction_coefficient_wedge_side_frame", vr::MU_WEDGE_SIDE_FRAME, 0.29, None, "Coulomb friction coefficient wedge-side frame mu_ws"), 0.0, 1.0),
    ranged(param("friction_coefficient_wedge_bolster", vr::MU_WEDGE_BOLSTER, 0.29, None, "Coulomb friction coefficient wedge-bolster mu_wb"), 0.0, 1.0),
    param("wedge_spring_offset", vr::WEDGE_SPRING_OFFSET, -0.00346, Some("m"), "Wedge spring offset Y_w0: spring force -K_w (Y_w + Y_w0)"),
    param("bolster_spring_offset", vr::BOLSTER_SPRING_OFFSET, 0.00304, Some("m"), "Bolster spring offset Y_b0: spring force -K_b/2 (Y_b + Y_b0) per half"),
    ranged(param("gravity", vr::GRAVITY, 9.81, Some("m/s2"), "Gravitational acceleration"), 0.0, INF),
    param("initial_bolster_displacement", vr::INITIAL_BOLSTER_DISPLACEMENT, 0.0, Some("m"), "Y_b at the start time"),
    param("initial_bolster_velocity", vr::INITIAL_BOLSTER_VELOCITY, 0.0, Some("m/s"), "dY_b/dt at the start time"),
    ranged(param("excitation_amplitude", vr::EXCITATION_AMPLITUDE, 0.015, Some("m"), "Amplitude A of the internal side-frame motion A cos(2 pi f t)"), 0.0, INF),
    ranged(param("excitation_frequency", vr::EXCITATION_FREQUENCY, 7.0, Some("Hz"), "Frequency f of the internal side-frame motion"), 0.0, INF),
    param("bolster_static_load", vr::BOLSTER_STATIC_LOAD, 0.0, Some("N"), "Constant load on the whole bolster, + down (e.g. the car-body share at rest): the bolster feels bolster_external_force - bolster_static_load"),
    ranged(var("excitation_source", vr::EXCITATION_SOURCE, Kind::Integer(Some(0)), C::Parameter, V::Fixed, None, "0: internal harmonic A cos(2 pi f t); 1: side-frame inputs"), 0.0, 1.0),
    ranged(var("solver_method", vr::SOLVER_METHOD, Kind::Integer(Some(0)), C::Parameter, V::Fixed, None, "0: exact piecewise closed form with certified events; 1: the paper's fixed-step RK4 (0.001 in tau)"), 0.0, 1.0),
    ranged(var("stick_rule", vr::STICK_RULE, Kind::Integer(Some(0)), C::Parameter, V::Fixed, None, "0: the paper's sticking band (eqs 20-21); 1: two-face Coulomb admissibility"), 0.0, 1.0),
    ranged(var("contact_loss_action", vr::CONTACT_LOSS_ACTION, Kind::Integer(Some(0)), C::Parameter, V::Fixed, None, "0: go on, set contact_lost and warn once per episode (fmi2Warning); 1: fmi2Discard at the exact time a normal force turns negative; 2: as 0, but the step returns fmi2OK (the message is still logged)"), 0.0, 2.0),
    var("side_frame_displacement", vr::SIDE_FRAME_DISPLACEMENT, Kind::Real(Some(0.0)), C::Input, V::Continuous, Some("m"), "Side-frame vertical displacement Y_s (used with excitation_source = 1)"),
    var("side_frame_velocity", vr::SIDE_FRAME_VELOCITY, Kind::Real(Some(0.0)), C::Input, V::Continuous, Some("m/s"), "Side-frame vertical velocity (used with excitation_source = 1)"),
    var("side_frame_acceleration", vr::SIDE_FRAME_ACCELERATION, Kind::Real(Some(0.0)), C::Input, V::Continuous, Some("m/s2"), "Side-frame vertical acceleration, drives the relative motion (used with excitation_source = 1)"),
    var("bolster_external_force", vr::BOLSTER_EXTERNAL_FORCE, Kind::Real(Some(0.0)), C::Input, V::Continuous, Some("N"), "Vertical force on the whole bolster from the car body, + up"),
    output("bolster_displacement", vr::BOLSTER_DISPLACEMENT, Some("m"), "Y_b: bolster displacement relative to the side frame"),
    output("bolster_velocity", vr::BOLSTER_VELOCITY, Some("m/s"), "dY_b/dt relative to the side frame"),
    output("bolster_acceleration", vr::BOLSTER_ACCELERATION, Some("m/s2"), "d2Y_b/dt2 relative to the side frame (0 while stuck)"),
    output("excitation_displacement", vr::EXCITATION_DISPLACEMENT, Some("m"), "Side-frame displacement Y_s"),
    output("excitation_velocity", vr::EXCITATION_VELOCITY, Some("m/s"), "Side-frame velocity"),
    output("excitation_acceleration", vr::EXCITATION_ACCELERATION, Some("m/s2"), "Side-frame acceleration"),
    output("wedge_vertical_displacement", vr::WEDGE_VERTICAL_DISPLACEMENT, Some("m"), "Y_w = Gamma Y_b relative to the side frame"),
    output("wedge_horizontal_displacement", vr::WEDGE_HORIZONTAL_DISPLACEMENT, Some("m"), "X_w = tan(gamma) Y_w"),
    output("normal_force_wedge_side_frame", vr::NORMAL_FORCE_WEDGE_SIDE_FRAME, Some("N"), "Normal force N_s between each wedge and the side frame (+ pressing)"),
    output("friction_force_wedge_side_frame", vr::FRICTION_FORCE_WEDGE_SIDE_FRAME, Some("N"), "Friction on each wedge from the side frame, along the column face upwards"),
    output("normal_force_wedge_bolster", vr::NORMAL_FORCE_WEDGE_BOLSTER, Some("N"), "Normal force N_b between each wedge and the bolster (+ pressing)"),
    output("friction_force_wedge_bolster", vr::FRICTION_FORCE_WEDGE_BOLSTER, Some("N"), "Friction on each wedge from the bolster, along the bolster face upwards"),
    output("force_on_side_frame", vr::FORCE_ON_SIDE_FRAME, Some("N"), "Vertical force of the whole suspension on the side frame, + down"),
    output("friction_energy", vr::FRICTION_ENERGY, Some("J"), "Energy dissipated by friction on all faces since the start"),
    var("isolation_rate", vr::ISOLATION_RATE, Kind::Real(None), C::Output, V::Discrete, Some("dB"), "Vibration isolation rate (eq 22) over the completed excitation periods, RMS about the mean"),
    var("isolation_rate_with_offset", vr::ISOLATION_RATE_WITH_OFFSET, Kind::Real(None), C::Output, V::Discrete, Some("dB"), "Vibration isolation rate (eq 22) over the completed excitation periods, RMS with the static offset"),
    output("bolster_absolute_displacement", vr::BOLSTER_ABSOLUTE_DISPLACEMENT, Some("m"), "Y_s + Y_b: bolster displacement in the inertial frame, + up"),
    output("bolster_absolute_velocity", vr::BOLSTER_ABSOLUTE_VELOCITY, Some("m/s"), "Bolster velocity in the inertial frame"),
    output("bolster_absolute_acceleration", vr::BOLSTER_ABSOLUTE_ACCELERATION, Some("m/s2"), "Bolster acceleration in the inertial frame"),
    var("stick_count", vr::STICK_COUNT, Kind::Integer(None), C::Output, V::Discrete, None, "Stick intervals entered since the start"),
    var("sliding_direction", vr::SLIDING_DIRECTION, Kind::Integer(None), C::Output, V::Discrete, None, "+1 sliding up, -1 sliding down, 0 stuck"),
    var("completed_periods", vr::COMPLETED_PERIODS, Kind::Integer(None), C::Output, V::Discrete, None, "Excitation periods completed since the start"),
    var("sticking", vr::STICKING, Kind::Boolean(None), C::Output, V::Discrete, None, "Both wedge faces stuck"),
    var("contact_lost", vr::CONTACT_LOST, Kind::Boolean(None), C::Output, V::Discrete, None, "A normal force is negative: the bilateral contact model is invalid"),
    calculated("natural_frequency", vr::NATURAL_FREQUENCY, Some("Hz"), "omega_0/(2 pi) = sqrt(K_b/M_b)/(2 pi) (eq 9)"),
    calculated("coefficient_f_up", vr::COEFFICIENT_F_UP, None, "Nondimensional f+ of eq 12 (sliding up)"),
    calculated("coefficient_h_up", vr::COEFFICIENT_H_UP, None, "Nondimensional h+ of eq 12 (constant term)"),
    calculated("coefficient_l_up", vr::COEFFICIENT_L_UP, None, "Nondimensional l+ of eq 12 (factor of 1 - a psi^2 cos)"),
    calculated("coefficient_f_down", vr::COEFFICIENT_F_DOWN, None, "Nondimensional f- of eq 12 (sliding down)"),
    calculated("coefficient_h_down", vr::COEFFICIENT_H_DOWN, None, "Nondimensional h- of eq 12"),
    calculated("coefficient_l_down", vr::COEFFICIENT_L_DOWN, None, "Nondimensional l- of eq 12"),
    calculated("harmonic_balance_amplitude", vr::HB_AMPLITUDE, Some("m"), "Amplitude of Y_b by first-order harmonic balance (eq 19a); 0 where it has no solution"),
    calculated("harmonic_balance_phase", vr::HB_PHASE, Some("rad"), "Phase theta of the harmonic-balance solution (eq 19b, sign corrected)"),
    calculated("harmonic_balance_isolation_rate", vr::HB_ISOLATION_RATE, Some("dB"), "Isolation rate (eq 22) of the harmonic-balance solution; 0 where it has no solution"),
];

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
    description: "Vertical stick-slip dynamics of a three-piece bogie friction-wedge suspension (Lyu et al. 2021), exact at its events",
    version: env!("CARGO_PKG_VERSION"),
    variables: &VARIABLES,
    units: &UNITS,
    default_experiment: (0.0, 2.0, 0.001),
    max_output_derivative_order: 2,
    events_description: "Every stick/slip mode switch, with its time, kind and bolster displacement",
    generation_tool: fmi2_slave::generation_tool!(),
};

/// Format version of the model part of the FMU state.
const MODEL_STATE_VERSION: u16 = 3;

/// The FrictionWedge model as an FMI slave.
#[derive(Debug, Clone)]
pub struct FrictionWedge {
    settings: Settings,
    sim: Option<Simulator>,
    harmonic_balance: Option<HarmonicBalance>,
    contact_loss_episode: bool,
    /// Inputs (or their derivatives) set since the last step or initialization: the simulator
    /// has not seen them yet. The mode at an instant is decided once, from all inputs of that
    /// instant, when they are used (the next `fmi2DoStep`, or a read of the outputs), so it
    /// never depends on the order or grouping of the set calls.
    inputs_pending: bool,
    /// The outputs now (with the pending inputs applied), computed when first read after a
    /// step or a set of an input: a step costs nothing for outputs nobody reads.
    outputs: OnceCell<Outputs>,
    /// No input set since the last step, whose inputs were constants: the next step's are
    /// the same constants (`!inputs_pending` and constant simulator inputs, kept at hand).
    steady_inputs: bool,
}

/// Parameters, choices and inputs: everything the host sets.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Settings {
    params: Parameters,
    excitation: Excitation,
    initial_displacement: f64,
    initial_velocity: f64,
    excitation_source: i32,
    solver_method: i32,
    stick_rule: i32,
    contact_loss_action: i32,
    /// bolster_static_load [N], + down.
    static_load: f64,
    /// side_frame_displacement, _velocity, _acceleration, bolster_external_force.
    inputs: [f64; 4],
    /// Their derivatives of order 1..3 for the coming step.
    input_derivatives: [[f64; 3]; 4],
}

#[derive(Serialize, Deserialize)]
struct SavedModel {
    settings: Settings,
    state: Option<SolverState>,
    contact_loss_episode: bool,
    inputs_pending: bool,
}

/// Each input slot's name, largest |value| and unit; the bound of its `k`-th derivative is the
/// value's times ω_max^k.
const INPUT_BOUNDS: [(&str, f64, &str); 4] = [
    ("side_frame_displacement", limits::MAX_LENGTH, "m"),
    ("side_frame_velocity", limits::MAX_VELOCITY, "m/s"),
    ("side_frame_acceleration", limits::MAX_ACCELERATION, "m/s2"),
    ("bolster_external_force", limits::MAX_FORCE, "N"),
];

/// The bound of the `order`-th derivative of input slot `k`.
fn derivative_bound(k: usize, order: usize) -> f64 {
    INPUT_BOUNDS[k].1 * limits::ANGULAR_FREQUENCY.1.powi(order as i32)
}

fn input_index(r: u32) -> Option<usize> {
    match r {
        vr::SIDE_FRAME_DISPLACEMENT => Some(0),
        vr::SIDE_FRAME_VELOCITY => Some(1),
        vr::SIDE_FRAME_ACCELERATION => Some(2),
        vr::BOLSTER_EXTERNAL_FORCE => Some(3),
        _ => None,
    }
}

impl Settings {
    fn options(&self) -> Result<SolverOptions, String> {
        let method = Method::from_code(self.solver_method).ok_or_else(|| {
            format!(
                "solver_method = {} is invalid: valid is 0 (exact) or 1 (paper RK4)",
                self.solver_method
            )
        })?;
        let stick_rule = StickRule::from_code(self.stick_rule).ok_or_else(|| {
            format!(
                "stick_rule = {} is invalid: valid is 0 (band) or 1 (Coulomb)",
                self.stick_rule
            )
        })?;
        if !(0..=2).contains(&self.contact_loss_action) {
            return Err(format!(
                "contact_loss_action = {} is invalid: valid is 0 (continue and warn), 1 \
                 (discard) or 2 (continue, log, return fmi2OK)",
                self.contact_loss_action
            ));
        }
        Ok(SolverOptions {
            method,
            stick_rule,
            track_statistics: true,
            stop_at_contact_loss: true,
        })
    }

    fn excitation(&self) -> Result<Excitation, String> {
        let source = match self.excitation_source {
            0 => ExcitationSource::InternalHarmonic,
            1 => ExcitationSource::Inputs,
            s => {
                return Err(format!(
                "excitation_source = {s} is invalid: valid is 0 (internal harmonic) or 1 (inputs)"
            ))
            }
        };
        Ok(Excitation {
            source,
            ..self.excitation
        })
    }

    fn simulator(&self) -> Result<Simulator, String> {
        limits::magnitude(
            "bolster_static_load",
            self.static_load,
            limits::MAX_FORCE,
            "N",
        )
        .map_err(|e| e.message)?;
        // Inputs are checked when set; a restored state is checked here too.
        for (k, (name, bound, unit)) in INPUT_BOUNDS.into_iter().enumerate() {
            limits::magnitude(name, self.inputs[k], bound, unit).map_err(|e| e.message)?;
            for (j, d) in self.input_derivatives[k].iter().enumerate() {
                limits::magnitude(name, *d, derivative_bound(k, j + 1), "")
                    .map_err(|e| format!("the derivative of order {} of {}", j + 1, e.message))?;
            }
        }
        let mut sim = Simulator::new(
            self.params,
            self.excitation()?,
            self.options()?,
            self.initial_displacement,
            self.initial_velocity,
        )
        .map_err(|e| e.message)?;
        sim.set_inputs(self.trajectory(0.0));
        sim.start_at(0.0).map_err(|e| e.message)?;
        Ok(sim)
    }

    /// The inputs as polynomials about `t` (value + derivatives set for the coming step).
    fn trajectory(&self, t: f64) -> InputTrajectory {
        let sig = |k: usize| {
            let [d1, d2, d3] = self.input_derivatives[k];
            // The force input is taken relative to the static load (+ down).
            let offset = if k == 3 { self.static_load } else { 0.0 };
            Signal {
                poly: [self.inputs[k] - offset, d1, 0.5 * d2, d3 / 6.0],
                ..Signal::default()
            }
        };
        InputTrajectory {
            reference_time: t,
            side_frame_displacement: sig(0),
            side_frame_velocity: sig(1),
            side_frame_acceleration: sig(2),
            bolster_external_force: sig(3),
        }
    }
}

impl FrictionWedge {
    fn provisional(&self) -> Result<Simulator, String> {
        self.settings.simulator()
    }

    /// Records that an input changed; the simulator sees it when it is used.
    fn mark_inputs_pending(&mut self) {
        if self.sim.is_some() {
            self.inputs_pending = true;
            self.steady_inputs = false;
            self.outputs = OnceCell::new();
        }
    }

    /// Recomputes [`FrictionWedge::steady_inputs`] after the simulator's inputs changed.
    fn update_steady_inputs(&mut self) {
        self.steady_inputs = !self.inputs_pending
            && self
                .sim
                .as_ref()
                .is_some_and(|sim| sim.state().inputs.is_constant());
    }

    /// The simulator with every input set so far applied (the stick rule decides at rest).
    fn settled(&self) -> Option<Cow<'_, Simulator>> {
        let sim = self.sim.as_ref()?;
        if !self.inputs_pending {
            return Some(Cow::Borrowed(sim));
        }
        let mut s = sim.clone();
        s.set_inputs(self.settings.trajectory(s.state().time));
        Some(Cow::Owned(s))
    }

    /// `read` of the outputs now (computed once after each change).
    fn with_outputs<T>(&self, read: impl FnOnce(&Outputs) -> T) -> Result<T, String> {
        if let Some(o) = self.outputs.get() {
            return Ok(read(o));
        }
        match (&self.sim, self.inputs_pending) {
            // Without pending inputs, straight from the simulator (no `Cow` to move).
            (Some(sim), false) => Ok(read(self.outputs.get_or_init(|| sim.outputs()))),
            (Some(_), true) => {
                let outputs = self.settled().map(|sim| sim.outputs());
                Ok(read(
                    self.outputs.get_or_init(|| outputs.unwrap_or_default()),
                ))
            }
            (None, _) => Ok(read(&self.provisional()?.outputs())),
        }
    }

    fn real_output(o: &Outputs, r: u32) -> Option<f64> {
        Some(match r {
            vr::BOLSTER_DISPLACEMENT => o.bolster_displacement,
            vr::BOLSTER_VELOCITY => o.bolster_velocity,
            vr::BOLSTER_ACCELERATION => o.bolster_acceleration,
            vr::EXCITATION_DISPLACEMENT => o.excitation_displacement,
            vr::EXCITATION_VELOCITY => o.excitation_velocity,
            vr::EXCITATION_ACCELERATION => o.excitation_acceleration,
            vr::WEDGE_VERTICAL_DISPLACEMENT => o.wedge_vertical_displacement,
            vr::WEDGE_HORIZONTAL_DISPLACEMENT => o.wedge_horizontal_displacement,
            vr::NORMAL_FORCE_WEDGE_SIDE_FRAME => o.forces.normal_side_frame,
            vr::FRICTION_FORCE_WEDGE_SIDE_FRAME => o.forces.friction_side_frame,
            vr::NORMAL_FORCE_WEDGE_BOLSTER => o.forces.normal_bolster,
            vr::FRICTION_FORCE_WEDGE_BOLSTER => o.forces.friction_bolster,
            vr::FORCE_ON_SIDE_FRAME => o.force_on_side_frame,
            vr::FRICTION_ENERGY => o.friction_energy,
            vr::ISOLATION_RATE => o.isolation_rate,
            vr::ISOLATION_RATE_WITH_OFFSET => o.isolation_rate_with_offset,
            vr::BOLSTER_ABSOLUTE_DISPLACEMENT => o.excitation_displacement + o.bolster_displacement,
            vr::BOLSTER_ABSOLUTE_VELOCITY => o.excitation_velocity + o.bolster_velocity,
            vr::BOLSTER_ABSOLUTE_ACCELERATION => o.excitation_acceleration + o.bolster_acceleration,
            _ => return None,
        })
    }

    fn calculated(&self, r: u32) -> Result<f64, String> {
        let sim = match &self.sim {
            Some(s) => s.clone(),
            None => self.provisional()?,
        };
        let p = sim.parameters();
        let c = sim.coefficients();
        let hb = match &self.sim {
            Some(_) => self.harmonic_balance,
            None => harmonic_balance(&sim),
        };
        Ok(match r {
            vr::NATURAL_FREQUENCY => p.natural_angular_frequency() / (2.0 * std::f64::consts::PI),
            vr::COEFFICIENT_F_UP => c.up.nondimensional(p).0,
            vr::COEFFICIENT_H_UP => c.up.nondimensional(p).1,
            vr::COEFFICIENT_L_UP => c.up.nondimensional(p).2,
            vr::COEFFICIENT_F_DOWN => c.down.nondimensional(p).0,
            vr::COEFFICIENT_H_DOWN => c.down.nondimensional(p).1,
            vr::COEFFICIENT_L_DOWN => c.down.nondimensional(p).2,
            vr::HB_AMPLITUDE => hb.map_or(0.0, |h| h.amplitude_m),
            vr::HB_PHASE => hb.map_or(0.0, |h| h.phase),
            vr::HB_ISOLATION_RATE => hb.map_or(0.0, |h| h.isolation_rate_db),
            _ => return Err(format!("value reference {r} is not a calculated parameter")),
        })
    }

    /// A step on the certified grid path, when it applies: the inputs the same functions of
    /// time as in the last step, no loss of contact going on, `tc + h` within the horizon of
    /// the cached closed form. Nothing can go wrong there but a state beyond its bound, and
    /// then everything is put back. `None`, with nothing done, otherwise.
    #[inline(always)]
    fn grid_step(&mut self, h: f64) -> Option<Result<(), String>> {
        if self.contact_loss_episode {
            return None;
        }
        let sim = self.sim.as_mut()?;
        if !sim.options().stop_at_contact_loss {
            return None;
        }
        let t0 = sim.state().time;
        // Nothing set since a step with constant inputs: the same constants (no new
        // trajectory to build and compare).
        debug_assert_eq!(
            self.steady_inputs,
            !self.inputs_pending && sim.state().inputs.is_constant()
        );
        let inputs = if self.steady_inputs {
            None
        } else {
            let inputs = self.settings.trajectory(t0);
            if !sim.state().inputs.same_function(&inputs) {
                return None;
            }
            Some(inputs)
        };
        let done = sim.try_grid_advance(t0 + h, |state| {
            state
                .check_bounded()
                .map_err(|e| format!("the step is refused: {}", e.message))
        })?;
        if done.is_ok() {
            if let Some(inputs) = inputs {
                // The same functions: this only moves their reference time.
                sim.set_inputs(inputs);
                self.inputs_pending = false;
                self.settings.input_derivatives = [[0.0; 3]; 4];
                self.update_steady_inputs();
            }
            self.outputs = OnceCell::new();
        }
        Some(done)
    }

    /// A step through events, searches and contact losses (`self` is a copy the caller
    /// drops when this fails).
    fn step_through(&mut self, h: f64, log: Log) -> Result<StepOutcome, String> {
        let discard = self.settings.contact_loss_action == 1;
        let quiet = self.settings.contact_loss_action == 2;
        let Some(sim) = self.sim.as_mut() else {
            return Err("the simulation is not initialized".into());
        };
        let t0 = sim.state().time;
        let t_end = t0 + h;
        sim.set_inputs(self.settings.trajectory(t0));
        self.inputs_pending = false;
        self.outputs = OnceCell::new();
        // Stop at a loss of contact unless one is already going on (and being tolerated).
        let mut opts = *sim.options();
        opts.stop_at_contact_loss = discard || !self.contact_loss_episode;
        sim.set_options(opts);
        let mut warned = false;
        let events_on = log.enabled(LogCategory::Events);
        let mut on_event = |e: &Event| {
            if events_on {
                log.log(LogCategory::Events, &describe(e));
            }
        };
        loop {
            match sim.advance_to(t_end, &mut on_event) {
                // `do_step` drops this copy of the model.
                Err(e) => return Err(e.message),
                Ok(Advance::Completed) => break,
                Ok(Advance::ContactLost { time }) if discard => {
                    self.settings.input_derivatives = [[0.0; 3]; 4];
                    self.update_steady_inputs();
                    log.log(
                        LogCategory::Warning,
                        &format!(
                            "t = {time:.15} s: a normal force turned negative, the bilateral contact \
                             model is invalid (contact_loss_action = 1: fmi2Discard)"
                        ),
                    );
                    return Ok(StepOutcome::Discarded {
                        last_successful_time: time,
                    });
                }
                Ok(Advance::ContactLost { time }) => {
                    log.log(
                        if quiet {
                            LogCategory::Notice
                        } else {
                            LogCategory::Warning
                        },
                        &format!(
                            "t = {time:.15} s: contact lost (a normal force turned negative); the \
                             bilateral model is invalid while contact_lost = true (warned once per \
                             episode)"
                        ),
                    );
                    self.contact_loss_episode = true;
                    warned = !quiet;
                    let mut opts = *sim.options();
                    opts.stop_at_contact_loss = false;
                    sim.set_options(opts);
                }
            }
        }
        // The inputs keep this step's polynomials until the host sets new values, so the
        // outputs at tc + h are those of the trajectory just integrated.
        self.settings.input_derivatives = [[0.0; 3]; 4];
        // An episode ends when every normal force presses again (without one, the step
        // stopped at any loss of contact).
        if self.contact_loss_episode && !self.with_outputs(|o| o.contact_lost)? {
            self.contact_loss_episode = false;
        }
        self.update_steady_inputs();
        Ok(if warned {
            StepOutcome::CompletedWithWarning
        } else {
            StepOutcome::Completed
        })
    }
}

fn harmonic_balance(sim: &Simulator) -> Option<HarmonicBalance> {
    let p = sim.parameters();
    let e = sim.excitation();
    let w0 = p.natural_angular_frequency();
    let a = w0 * w0 / p.gravity * e.amplitude;
    HarmonicBalance::solve(p, sim.coefficients(), a, e.angular_frequency() / w0)
}

fn describe(e: &Event) -> String {
    let mode = |m: Mode| match m {
        Mode::Stick => "stick",
        Mode::Slide(crate::model::SlidingDirection::Up) => "slide up",
        Mode::Slide(crate::model::SlidingDirection::Down) => "slide down",
    };
    format!(
        "t = {:.15} s: {} -> {} ({:?}) at bolster_displacement = {:.9e} m",
        e.time,
        mode(e.from),
        mode(e.to),
        e.kind,
        e.bolster_displacement
    )
}

impl SlaveModel for FrictionWedge {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        Self {
            settings: Settings {
                params: Parameters::default(),
                excitation: Excitation::default(),
                initial_displacement: 0.0,
                initial_velocity: 0.0,
                excitation_source: 0,
                solver_method: 0,
                stick_rule: 0,
                contact_loss_action: 0,
                static_load: 0.0,
                inputs: [0.0; 4],
                input_derivatives: [[0.0; 3]; 4],
            },
            sim: None,
            harmonic_balance: None,
            contact_loss_episode: false,
            inputs_pending: false,
            outputs: OnceCell::new(),
            steady_inputs: false,
        }
    }

    fn get_real(&self, r: u32) -> Result<f64, String> {
        let s = &self.settings;
        let p = &s.params;
        Ok(match r {
            vr::WEDGE_MASS => p.wedge_mass,
            vr::BOLSTER_MASS => p.bolster_mass,
            vr::WEDGE_SPRING_STIFFNESS => p.wedge_spring_stiffness,
            vr::BOLSTER_SPRING_STIFFNESS => p.bolster_spring_stiffness,
            vr::WEDGE_ANGLE => p.wedge_angle,
            vr::SIDE_FRAME_ANGLE => p.side_frame_angle,
            vr::MU_WEDGE_SIDE_FRAME => p.friction_coefficient_wedge_side_frame,
            vr::MU_WEDGE_BOLSTER => p.friction_coefficient_wedge_bolster,
            vr::WEDGE_SPRING_OFFSET => p.wedge_spring_offset,
            vr::BOLSTER_SPRING_OFFSET => p.bolster_spring_offset,
            vr::GRAVITY => p.gravity,
            vr::INITIAL_BOLSTER_DISPLACEMENT => s.initial_displacement,
            vr::INITIAL_BOLSTER_VELOCITY => s.initial_velocity,
            vr::EXCITATION_AMPLITUDE => s.excitation.amplitude,
            vr::EXCITATION_FREQUENCY => s.excitation.frequency,
            vr::BOLSTER_STATIC_LOAD => s.static_load,
            r if input_index(r).is_some() => input_index(r).map_or(0.0, |k| s.inputs[k]),
            r if (140..160).contains(&r) => self.calculated(r)?,
            // Pending inputs change the mode and forces at once, never the state.
            vr::BOLSTER_DISPLACEMENT | vr::BOLSTER_VELOCITY if self.sim.is_some() => {
                let state = self.sim.as_ref().map(|sim| sim.state());
                match (r, state) {
                    (vr::BOLSTER_DISPLACEMENT, Some(st)) => st.bolster_displacement,
                    (_, Some(st)) => st.bolster_velocity,
                    _ => 0.0,
                }
            }
            r => self
                .with_outputs(|o| Self::real_output(o, r))?
                .ok_or_else(|| format!("no Real variable with value reference {r}"))?,
        })
    }

    fn get_integer(&self, r: u32) -> Result<i32, String> {
        let s = &self.settings;
        Ok(match r {
            vr::EXCITATION_SOURCE => s.excitation_source,
            vr::SOLVER_METHOD => s.solver_method,
            vr::STICK_RULE => s.stick_rule,
            vr::CONTACT_LOSS_ACTION => s.contact_loss_action,
            vr::STICK_COUNT => self.with_outputs(|o| o.stick_count.min(i32::MAX as u64) as i32)?,
            vr::SLIDING_DIRECTION => self.with_outputs(|o| o.sliding_direction)?,
            vr::COMPLETED_PERIODS => {
                self.with_outputs(|o| o.completed_periods.min(i32::MAX as u64) as i32)?
            }
            _ => return Err(format!("no Integer variable with value reference {r}")),
        })
    }

    fn get_boolean(&self, r: u32) -> Result<bool, String> {
        Ok(match r {
            vr::STICKING => self.with_outputs(|o| o.sticking)?,
            vr::CONTACT_LOST => self.with_outputs(|o| o.contact_lost)?,
            _ => return Err(format!("no Boolean variable with value reference {r}")),
        })
    }

    fn set_real(&mut self, r: u32, v: f64) -> Result<(), String> {
        if let Some(k) = input_index(r) {
            let (_, bound, unit) = INPUT_BOUNDS[k];
            self.settings.inputs[k] = bounded_input(v, bound, unit)?;
            self.mark_inputs_pending();
            return Ok(());
        }
        let s = &mut self.settings;
        let p = &mut s.params;
        let slot = match r {
            vr::WEDGE_MASS => &mut p.wedge_mass,
            vr::BOLSTER_MASS => &mut p.bolster_mass,
            vr::WEDGE_SPRING_STIFFNESS => &mut p.wedge_spring_stiffness,
            vr::BOLSTER_SPRING_STIFFNESS => &mut p.bolster_spring_stiffness,
            vr::WEDGE_ANGLE => &mut p.wedge_angle,
            vr::SIDE_FRAME_ANGLE => &mut p.side_frame_angle,
            vr::MU_WEDGE_SIDE_FRAME => &mut p.friction_coefficient_wedge_side_frame,
            vr::MU_WEDGE_BOLSTER => &mut p.friction_coefficient_wedge_bolster,
            vr::WEDGE_SPRING_OFFSET => &mut p.wedge_spring_offset,
            vr::BOLSTER_SPRING_OFFSET => &mut p.bolster_spring_offset,
            vr::GRAVITY => &mut p.gravity,
            vr::INITIAL_BOLSTER_DISPLACEMENT => &mut s.initial_displacement,
            vr::INITIAL_BOLSTER_VELOCITY => &mut s.initial_velocity,
            vr::EXCITATION_AMPLITUDE => &mut s.excitation.amplitude,
            vr::EXCITATION_FREQUENCY => &mut s.excitation.frequency,
            vr::BOLSTER_STATIC_LOAD => &mut s.static_load,
            _ => return Err(format!("value reference {r} cannot be set")),
        };
        *slot = v;
        Ok(())
    }

    fn set_integer(&mut self, r: u32, v: i32) -> Result<(), String> {
        let s = &mut self.settings;
        let slot = match r {
            vr::EXCITATION_SOURCE => &mut s.excitation_source,
            vr::SOLVER_METHOD => &mut s.solver_method,
            vr::STICK_RULE => &mut s.stick_rule,
            vr::CONTACT_LOSS_ACTION => &mut s.contact_loss_action,
            _ => return Err(format!("value reference {r} cannot be set")),
        };
        *slot = v;
        Ok(())
    }

    fn set_boolean(&mut self, r: u32, _v: bool) -> Result<(), String> {
        Err(format!("value reference {r} cannot be set"))
    }

    fn set_real_input_derivative(&mut self, r: u32, order: i32, v: f64) -> Result<(), String> {
        let k = input_index(r).ok_or_else(|| format!("value reference {r} is not an input"))?;
        let (slot, v) = bounded_input_derivative(order, 3, v, |n| derivative_bound(k, n))?;
        self.settings.input_derivatives[k][slot] = v;
        self.mark_inputs_pending();
        Ok(())
    }

    fn real_output_derivative(&self, r: u32, order: i32) -> Result<f64, String> {
        let sim = self.settled().ok_or("the simulation is not initialized")?;
        let sim = sim.as_ref();
        let o = &sim.outputs();
        let k = order as usize;
        let p = sim.parameters();
        let gam = p.wedge_displacement_ratio();
        let bolster = sim.bolster_jet();
        let exc = sim.excitation_jets();
        let exact = match r {
            vr::BOLSTER_DISPLACEMENT => Some(bolster[k]),
            vr::BOLSTER_VELOCITY => Some(bolster[k + 1]),
            vr::WEDGE_VERTICAL_DISPLACEMENT => Some(gam * bolster[k]),
            vr::WEDGE_HORIZONTAL_DISPLACEMENT => Some(p.side_frame_angle.tan() * gam * bolster[k]),
            vr::EXCITATION_DISPLACEMENT => Some(exc[0][k]),
            vr::EXCITATION_VELOCITY => Some(exc[1][k]),
            vr::EXCITATION_ACCELERATION => Some(exc[2][k]),
            vr::FRICTION_ENERGY if order == 1 => {
                Some(o.forces.friction_power(p, o.bolster_velocity))
            }
            vr::BOLSTER_ACCELERATION if order == 1 => Some(bolster[3]),
            vr::BOLSTER_ABSOLUTE_DISPLACEMENT => Some(bolster[k] + exc[0][k]),
            vr::BOLSTER_ABSOLUTE_VELOCITY => Some(bolster[k + 1] + exc[1][k]),
            vr::BOLSTER_ABSOLUTE_ACCELERATION if order == 1 => Some(bolster[3] + exc[2][1]),
            _ => None,
        };
        if let Some(x) = exact {
            return Ok(x);
        }
        // One-sided differences along the exact future trajectory (inputs extrapolated with
        // the polynomials of the last step): second-order accurate.
        let base = Self::real_output(o, r)
            .ok_or_else(|| format!("value reference {r} is not a Real output"))?;
        let t = sim.state().time;
        // Step balancing truncation ((ω dt)² ~ 1e-10 / 1e-6) against rounding.
        let fastest = limits::fastest_angular_frequency(
            sim.coefficients(),
            sim.excitation().angular_frequency(),
        );
        let dt = if order == 1 { 1e-5 } else { 1e-3 } / fastest;
        let at = |k: f64| -> Result<f64, String> {
            let mut c = sim.clone();
            let mut opts = *c.options();
            opts.stop_at_contact_loss = false;
            c.set_options(opts);
            c.advance_to(t + k * dt, &mut |_| {})
                .map_err(|e| e.message)?;
            Self::real_output(&c.outputs(), r).ok_or_else(|| "no such output".to_string())
        };
        let (f1, f2) = (at(1.0)?, at(2.0)?);
        Ok(match order {
            1 => (-3.0 * base + 4.0 * f1 - f2) / (2.0 * dt),
            _ => {
                let f3 = at(3.0)?;
                (2.0 * base - 5.0 * f1 + 4.0 * f2 - f3) / (dt * dt)
            }
        })
    }

    fn initialize(&mut self, start_time: f64, log: Log) -> Result<(), String> {
        let mut sim = self.settings.simulator()?;
        sim.start_at(start_time).map_err(|e| e.message)?;
        self.harmonic_balance = harmonic_balance(&sim);
        self.outputs = OnceCell::new();
        if sim.outputs().contact_lost {
            log.log(
                if self.settings.contact_loss_action == 2 {
                    LogCategory::Notice
                } else {
                    LogCategory::Warning
                },
                "contact lost at the start: a normal force is negative, the bilateral model is invalid",
            );
            self.contact_loss_episode = true;
        }
        self.sim = Some(sim);
        self.update_steady_inputs();
        Ok(())
    }

    fn time(&self) -> f64 {
        self.sim.as_ref().map_or(0.0, |s| s.state().time)
    }

    fn do_step(&mut self, h: f64, log: Log) -> Result<StepOutcome, String> {
        if let Some(done) = self.grid_step(h) {
            return done.map(|()| StepOutcome::Completed);
        }
        // Off the grid path a step may fail anywhere: it runs on a copy that replaces the
        // model only when it succeeds.
        let mut next = self.clone();
        let outcome = next.step_through(h, log)?;
        next.check_outputs()
            .map_err(|e| format!("the step is refused: {e}"))?;
        *self = next;
        Ok(outcome)
    }

    fn check_outputs(&self) -> Result<(), String> {
        // Every output is finite while the state is bounded (`SolverState::check_bounded`).
        match &self.sim {
            Some(sim) => sim.state().check_bounded().map_err(|e| e.message),
            None => Ok(()),
        }
    }

    fn save(&self) -> Vec<u8> {
        let saved = SavedModel {
            settings: self.settings,
            state: self.sim.as_ref().map(|s| *s.state()),
            contact_loss_episode: self.contact_loss_episode,
            inputs_pending: self.inputs_pending,
        };
        save_model_state(MODEL_STATE_VERSION, &saved)
    }

    fn restore(bytes: &[u8]) -> Result<Self, String> {
        let saved: SavedModel = restore_model_state(MODEL_STATE_VERSION, bytes)?;
        let mut m = Self::new();
        m.settings = saved.settings;
        m.contact_loss_episode = saved.contact_loss_episode;
        if let Some(state) = saved.state {
            m.inputs_pending = saved.inputs_pending;
            let mut sim = m.settings.simulator()?;
            sim.set_state(state).map_err(|e| e.message)?;
            m.harmonic_balance = harmonic_balance(&sim);
            m.sim = Some(sim);
            m.update_steady_inputs();
        }
        Ok(m)
    }
}
