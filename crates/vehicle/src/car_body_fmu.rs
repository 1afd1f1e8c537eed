//! The CarBody FMU: its variables, each declared once with the way the model reads and
//! writes it (a contract with hosts), and the mapping onto [`CarBody`]. Value references:
//! parameters 1–29, inputs 30–39, outputs 100–139, calculated parameters 140–159.

use std::borrow::Cow;

use serde::{Deserialize, Serialize};

use crate::car_body::{BodyState, CarBody, CarBodyParameters, CarBodyState, InputJets};
use crate::common::limits;
use crate::common::UNITS;
use fmi_core::checks::{bounded_input, restore_model_state, save_model_state};
use fmi_core::variables::{InputRules, ModelInfo, RealInput};
use fmi_core::{CoSimulation, Experiment, Interface, Log, Model, StepReport, StepStop};

const INF: f64 = f64::INFINITY;

fmi_core::variables! {
    impl CarBodyFmu;

    car_body_mass: Float64(138_547.5) = 1, Parameter unit("kg") range(0.0, INF)
        about("Loaded car-body mass M")
        => field(settings.params.mass);
    car_body_pitch_inertia: Float64(942_567.5) = 2, Parameter unit("kg.m2") range(0.0, INF)
        about("Pitch moment of inertia J about the center of mass")
        => field(settings.params.pitch_inertia);
    bogie_half_spacing: Float64(2.705) = 3, Parameter unit("m") range(0.0, INF)
        about("Half the bogie center distance l: center plates at x = +l (front) and -l (rear)")
        => field(settings.params.bogie_half_spacing);
    center_plate_stiffness: Float64(875.634e6) = 4, Parameter unit("N/m") range(0.0, INF)
        about("Vertical stiffness k of each center plate")
        => field(settings.params.center_plate_stiffness);
    center_plate_damping: Float64(0.0) = 5, Parameter unit("N.s/m") range(0.0, INF)
        about("Vertical damping c of each center plate")
        => field(settings.params.center_plate_damping);
    gravity: Float64(9.81) = 6, Parameter unit("m/s2") range(0.0, INF)
        about("Gravitational acceleration")
        => field(settings.params.gravity);
    initial_bounce_displacement: Float64(0.0) = 7, Parameter unit("m")
        about("z at the start, from the static equilibrium")
        => field(settings.initial.bounce_displacement);
    initial_bounce_velocity: Float64(0.0) = 8, Parameter unit("m/s")
        about("dz/dt at the start")
        => field(settings.initial.bounce_velocity);
    initial_pitch_angle: Float64(0.0) = 9, Parameter unit("rad")
        about("theta at the start (front end up)")
        => field(settings.initial.pitch_angle);
    initial_pitch_velocity: Float64(0.0) = 10, Parameter unit("rad/s")
        about("dtheta/dt at the start")
        => field(settings.initial.pitch_velocity);

    // Inputs: the absolute motion of each bolster end; the center plate follows the mean of
    // the two ends of its bolster.
    front_left_bolster_displacement: Float64(0.0) = 30, Input unit("m")
        about("Absolute vertical displacement of the front bolster's left end, + up (the \
               center plate follows the mean of both ends)")
        => input(settings.inputs.front_left.displacement, limits::LENGTH.1);
    front_left_bolster_velocity: Float64(0.0) = 31, Input unit("m/s")
        about("Absolute vertical velocity of the front bolster's left end")
        => input(settings.inputs.front_left.velocity, limits::MAX_VELOCITY);
    front_right_bolster_displacement: Float64(0.0) = 32, Input unit("m")
        about("Absolute vertical displacement of the front bolster's right end, + up")
        => input(settings.inputs.front_right.displacement, limits::LENGTH.1);
    front_right_bolster_velocity: Float64(0.0) = 33, Input unit("m/s")
        about("Absolute vertical velocity of the front bolster's right end")
        => input(settings.inputs.front_right.velocity, limits::MAX_VELOCITY);
    rear_left_bolster_displacement: Float64(0.0) = 34, Input unit("m")
        about("Absolute vertical displacement of the rear bolster's left end, + up")
        => input(settings.inputs.rear_left.displacement, limits::LENGTH.1);
    rear_left_bolster_velocity: Float64(0.0) = 35, Input unit("m/s")
        about("Absolute vertical velocity of the rear bolster's left end")
        => input(settings.inputs.rear_left.velocity, limits::MAX_VELOCITY);
    rear_right_bolster_displacement: Float64(0.0) = 36, Input unit("m")
        about("Absolute vertical displacement of the rear bolster's right end, + up")
        => input(settings.inputs.rear_right.displacement, limits::LENGTH.1);
    rear_right_bolster_velocity: Float64(0.0) = 37, Input unit("m/s")
        about("Absolute vertical velocity of the rear bolster's right end")
        => input(settings.inputs.rear_right.velocity, limits::MAX_VELOCITY);

    // Outputs, of the body state and the bolster centers now (`u`).
    front_center_plate_force: Float64 = 100, Output unit("N")
        about("Force of the front bolster on the car body, + up (compressive): Mg/2 + k delta \
               + c d(delta)/dt")
        => get(|m| m.output(|b, u| b.center_plate_forces(u)[0]));
    rear_center_plate_force: Float64 = 101, Output unit("N")
        about("Force of the rear bolster on the car body, + up (compressive)")
        => get(|m| m.output(|b, u| b.center_plate_forces(u)[1]));
    bounce_displacement: Float64 = 102, Output unit("m")
        about("z: center-of-mass displacement from the static equilibrium, + up")
        => get(|m| m.output(|b, _| b.body()[0]));
    bounce_velocity: Float64 = 103, Output unit("m/s")
        about("dz/dt")
        => get(|m| m.output(|b, _| b.body()[1]));
    bounce_acceleration: Float64 = 104, Output unit("m/s2")
        about("d2z/dt2 with the current inputs")
        => get(|m| m.output(|b, u| b.accelerations(u)[0]));
    pitch_angle: Float64 = 105, Output unit("rad")
        about("theta, front end up")
        => get(|m| m.output(|b, _| b.body()[2]));
    pitch_velocity: Float64 = 106, Output unit("rad/s")
        about("dtheta/dt")
        => get(|m| m.output(|b, _| b.body()[3]));
    pitch_acceleration: Float64 = 107, Output unit("rad/s2")
        about("d2theta/dt2 with the current inputs")
        => get(|m| m.output(|b, u| b.accelerations(u)[1]));
    front_acceleration: Float64 = 108, Output unit("m/s2")
        about("Vertical acceleration of the car body above the front center plate")
        => get(|m| m.output(|b, u| {
            let a = b.accelerations(u);
            a[0] + b.params().bogie_half_spacing * a[1]
        }));
    rear_acceleration: Float64 = 109, Output unit("m/s2")
        about("Vertical acceleration of the car body above the rear center plate")
        => get(|m| m.output(|b, u| {
            let a = b.accelerations(u);
            a[0] - b.params().bogie_half_spacing * a[1]
        }));
    kinetic_energy: Float64 = 110, Output unit("J")
        about("Kinetic energy of the car body")
        => get(|m| m.output(|b, _| b.kinetic_energy()));
    potential_energy: Float64 = 111, Output unit("J")
        about("Gravity M g z plus center-plate springs sum(P delta + k delta^2/2) with the \
               current inputs")
        => get(|m| m.output(|b, u| b.potential_energy(u)));
    center_plate_work: Float64 = 112, Output unit("J")
        about("Work of the bolsters on car body + center plates since the start (exact over \
               each step)")
        => get(|m| m.output(|b, _| b.center_plate_work()));
    damping_energy: Float64 = 113, Output unit("J")
        about("Energy dissipated in the center-plate dampers since the start")
        => get(|m| m.output(|b, _| b.damping_energy()));
    front_bolster_force_per_side: Float64 = 114, Output unit("N")
        about("Force of the car body on each end of the front bolster beyond the static load, \
               + up: -(front_center_plate_force - Mg/2)/2")
        => get(|m| m.output(|b, u| {
            -0.5 * (b.center_plate_forces(u)[0] - b.params().static_center_plate_load())
        }));
    rear_bolster_force_per_side: Float64 = 115, Output unit("N")
        about("Force of the car body on each end of the rear bolster beyond the static load, \
               + up")
        => get(|m| m.output(|b, u| {
            -0.5 * (b.center_plate_forces(u)[1] - b.params().static_center_plate_load())
        }));

    // Calculated parameters.
    bounce_frequency: Float64 = 140, CalculatedParameter unit("Hz")
        about("sqrt(2k/M)/(2 pi): bounce on rigid bolsters")
        => get(|m| Ok(m.settings.params.bounce_frequency()));
    pitch_frequency: Float64 = 141, CalculatedParameter unit("Hz")
        about("sqrt(2k l^2/J)/(2 pi): pitch on rigid bolsters")
        => get(|m| Ok(m.settings.params.pitch_frequency()));
    static_center_plate_load: Float64 = 142, CalculatedParameter unit("N")
        about("P = M g/2 on each center plate")
        => get(|m| Ok(m.settings.params.static_center_plate_load()));
}

/// Identity and interface of the CarBody FMU.
pub static INFO: ModelInfo = ModelInfo {
    model_identifier: "CarBody",
    description: "Rigid freight-wagon car body in bounce and pitch on front and rear \
                  center-plate spring-dampers, integrated exactly (matrix exponential) over \
                  polynomial bolster inputs",
    version: env!("CARGO_PKG_VERSION"),
    variables: VARIABLES,
    units: &UNITS,
    default_experiment: (0.0, 10.0, 0.001),
    max_output_derivative_order: 0,
    events_description: "Discrete events (the car-body model has none)",
    generation_tool: fmi_core::generation_tool!(),
};

const STATE_VERSION: u16 = 3;

/// Parameters and inputs as the host set them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Settings {
    params: CarBodyParameters,
    initial: InitialMotion,
    inputs: BolsterInputs,
}

/// The motion at the start.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
struct InitialMotion {
    bounce_displacement: f64,
    bounce_velocity: f64,
    pitch_angle: f64,
    pitch_velocity: f64,
}

impl InitialMotion {
    fn state(&self) -> BodyState {
        [
            self.bounce_displacement,
            self.bounce_velocity,
            self.pitch_angle,
            self.pitch_velocity,
        ]
    }
}

/// The motion of each end of the two bolsters.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
struct BolsterInputs {
    front_left: BolsterEnd,
    front_right: BolsterEnd,
    rear_left: BolsterEnd,
    rear_right: BolsterEnd,
}

/// The absolute vertical motion of one bolster end.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
struct BolsterEnd {
    displacement: RealInput,
    velocity: RealInput,
}

impl BolsterInputs {
    /// Forgets the derivatives after a step: the inputs keep their values until set again.
    fn clear_derivatives(&mut self) {
        for end in [
            &mut self.front_left,
            &mut self.front_right,
            &mut self.rear_left,
            &mut self.rear_right,
        ] {
            end.displacement.derivatives = [0.0; 3];
            end.velocity.derivatives = [0.0; 3];
        }
    }
}

impl Settings {
    /// Bolster-center jets (front displacement, velocity, rear displacement, velocity): the
    /// mean of the two ends.
    fn jets(&self) -> InputJets {
        let mean = |left: &RealInput, right: &RealInput| {
            let mut jet = [0.5 * (left.value + right.value), 0.0, 0.0, 0.0];
            for o in 0..3 {
                jet[o + 1] = 0.5 * (left.derivatives[o] + right.derivatives[o]);
            }
            jet
        };
        let (front_l, front_r) = (&self.inputs.front_left, &self.inputs.front_right);
        let (rear_l, rear_r) = (&self.inputs.rear_left, &self.inputs.rear_right);
        [
            mean(&front_l.displacement, &front_r.displacement),
            mean(&front_l.velocity, &front_r.velocity),
            mean(&rear_l.displacement, &rear_r.displacement),
            mean(&rear_l.velocity, &rear_r.velocity),
        ]
    }

    /// Current bolster-center values (front displacement, velocity, rear displacement, velocity).
    fn centers(&self) -> [f64; 4] {
        let j = self.jets();
        [j[0][0], j[1][0], j[2][0], j[3][0]]
    }
}

#[derive(Serialize, Deserialize)]
struct Saved {
    settings: Settings,
    body: Option<CarBodyState>,
}

/// The CarBody FMU model.
#[derive(Debug, Clone)]
pub struct CarBodyFmu {
    settings: Settings,
    body: Option<CarBody>,
}

impl InputRules for CarBodyFmu {
    const DERIVATIVE_RATE: f64 = limits::MAX_RATE;
}

impl CarBodyFmu {
    /// `value` of the car body (as it would start, before initialization) and the
    /// bolster-center values now.
    fn output(&self, value: impl FnOnce(&CarBody, &[f64; 4]) -> f64) -> Result<f64, String> {
        let body = match &self.body {
            Some(b) => Cow::Borrowed(b),
            None => Cow::Owned(CarBody::new(
                self.settings.params,
                0.0,
                self.settings.initial.state(),
            )?),
        };
        Ok(value(&body, &self.settings.centers()))
    }
}

impl Model for CarBodyFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new(_interface: Interface) -> Self {
        Self {
            settings: Settings {
                params: CarBodyParameters::default(),
                initial: InitialMotion::default(),
                inputs: BolsterInputs::default(),
            },
            body: None,
        }
    }

    fmi_core::variable_methods!();

    fn initialize(&mut self, experiment: &Experiment, _log: Log) -> Result<(), String> {
        let start_time = experiment.start_time;
        self.body = Some(CarBody::new(
            self.settings.params,
            start_time,
            self.settings.initial.state(),
        )?);
        Ok(())
    }

    fn time(&self) -> f64 {
        self.body.as_ref().map_or(0.0, |b| b.time())
    }

    fn check_outputs(&self) -> Result<(), String> {
        // With valid parameters and bounded inputs every output is a sum of products of the
        // state and the inputs: finite while the state is within its bound.
        match &self.body {
            Some(b) => CarBody::check_state(&b.state()),
            None => Ok(()),
        }
    }

    fn save(&self) -> Vec<u8> {
        let saved = Saved {
            settings: self.settings,
            body: self.body.as_ref().map(|b| b.state()),
        };
        save_model_state(STATE_VERSION, &saved)
    }

    fn restore(bytes: &[u8]) -> Result<Self, String> {
        let saved: Saved = restore_model_state(STATE_VERSION, bytes)?;
        // The inputs of a restored state pass the checks of fmi2SetReal and
        // fmi2SetRealInputDerivatives.
        let unstarted = Self {
            settings: saved.settings,
            body: None,
        };
        unstarted.each_input(|_, unit, input, max| {
            bounded_input(input.value, max, unit)?;
            for (n, d) in input.derivatives.iter().enumerate() {
                bounded_input(*d, max * Self::DERIVATIVE_RATE.powi(n as i32 + 1), "")?;
            }
            Ok(())
        })?;
        Ok(Self {
            settings: saved.settings,
            body: saved.body.as_ref().map(CarBody::from_state).transpose()?,
        })
    }
}

impl CoSimulation for CarBodyFmu {
    fn do_step(&mut self, h: f64, _stop: StepStop, _log: Log) -> Result<StepReport, String> {
        // No events: every step reaches its end, whatever `stop` asks.
        fmi_core::transactional_step(self, |m| {
            let jets = m.settings.jets();
            let body = m.body.as_mut().ok_or("the simulation is not initialized")?;
            body.step(h, &jets)?;
            m.settings.inputs.clear_derivatives();
            Ok(StepReport::REACHED)
        })
    }

    fmi_core::input_derivative_method!();

    fn output_derivative(&self, r: u32, order: i32) -> Result<f64, String> {
        Err(format!(
            "output derivatives are not provided (value reference {r}, order {order})"
        ))
    }
}
