//! The CarBody FMU: variable table (a contract with hosts) and the mapping onto [`CarBody`].

use serde::{Deserialize, Serialize};

use crate::car_body::{BodyState, CarBody, CarBodyParameters, CarBodyState, InputJets};
use crate::common::limits;
use crate::common::UNITS;
use fmi2_slave::checks::{
    bounded_input, bounded_input_derivative, restore_model_state, save_model_state,
};
use fmi2_slave::variables::{
    calculated, output, param, ranged, var, Causality as C, Kind, ModelInfo, Variability as V,
    Variable,
};
use fmi2_slave::{Log, SlaveModel, StepOutcome};

/// Value references: parameters 1–29, inputs 30–39, outputs 100–139, calculated 140–159.
pub mod vr {
    #![allow(missing_docs)]
    pub const MASS: u32 = 1;
    pub const PITCH_INERTIA: u32 = 2;
    pub const BOGIE_HALF_SPACING: u32 = 3;
    pub const CENTER_PLATE_STIFFNESS: u32 = 4;
    pub const CENTER_PLATE_DAMPING: u32 = 5;
    pub const GRAVITY: u32 = 6;
    pub const INITIAL_BOUNCE_DISPLACEMENT: u32 = 7;
    pub const INITIAL_BOUNCE_VELOCITY: u32 = 8;
    pub const INITIAL_PITCH_ANGLE: u32 = 9;
    pub const INITIAL_PITCH_VELOCITY: u32 = 10;
    /// Side k (front-left, front-right, rear-left, rear-right): displacement 30 + 2k,
    /// velocity 31 + 2k.
    pub const FIRST_INPUT: u32 = 30;
    pub const LAST_INPUT: u32 = 37;
    pub const FRONT_CENTER_PLATE_FORCE: u32 = 100;
    pub const REAR_CENTER_PLATE_FORCE: u32 = 101;
    pub const BOUNCE_DISPLACEMENT: u32 = 102;
    pub const BOUNCE_VELOCITY: u32 = 103;
    pub const BOUNCE_ACCELERATION: u32 = 104;
    pub const PITCH_ANGLE: u32 = 105;
    pub const PITCH_VELOCITY: u32 = 106;
    pub const PITCH_ACCELERATION: u32 = 107;
    pub const FRONT_ACCELERATION: u32 = 108;
    pub const REAR_ACCELERATION: u32 = 109;
    pub const KINETIC_ENERGY: u32 = 110;
    pub const POTENTIAL_ENERGY: u32 = 111;
    pub const CENTER_PLATE_WORK: u32 = 112;
    pub const DAMPING_ENERGY: u32 = 113;
    pub const FRONT_BOLSTER_FORCE_PER_SIDE: u32 = 114;
    pub const REAR_BOLSTER_FORCE_PER_SIDE: u32 = 115;
    pub const BOUNCE_FREQUENCY: u32 = 140;
    pub const PITCH_FREQUENCY: u32 = 141;
    pub const STATIC_CENTER_PLATE_LOAD: u32 = 142;
}

const INF: f64 = f64::INFINITY;

const fn input(name: &'static str, r: u32, unit: &'static str, d: &'static str) -> Variable {
    var(
        name,
        r,
        Kind::Real(Some(0.0)),
        C::Input,
        V::Continuous,
        Some(unit),
        d,
    )
}

#[rustfmt::skip]
static VARIABLES: [Variable; 37] = [
    ranged(param("car_body_mass", vr::MASS, 138_547.5, Some("kg"), "Loaded car-body mass M"), 0.0, INF),
    ranged(param("car_body_pitch_inertia", vr::PITCH_INERTIA, 942_567.5, Some("kg.m2"), "Pitch moment of inertia J about the center of mass"), 0.0, INF),
    ranged(param("bogie_half_spacing", vr::BOGIE_HALF_SPACING, 2.705, Some("m"), "Half the bogie center distance l: center plates at x = +l (front) and -l (rear)"), 0.0, INF),
    ranged(param("center_plate_stiffness", vr::CENTER_PLATE_STIFFNESS, 875.634e6, Some("N/m"), "Vertical stiffness k of each center plate"), 0.0, INF),
    ranged(param("center_plate_damping", vr::CENTER_PLATE_DAMPING, 0.0, Some("N.s/m"), "Vertical damping c of each center plate"), 0.0, INF),
    ranged(param("gravity", vr::GRAVITY, 9.81, Some("m/s2"), "Gravitational acceleration"), 0.0, INF),
    param("initial_bounce_displacement", vr::INITIAL_BOUNCE_DISPLACEMENT, 0.0, Some("m"), "z at the start, from the static equilibrium"),
    param("initial_bounce_velocity", vr::INITIAL_BOUNCE_VELOCITY, 0.0, Some("m/s"), "dz/dt at the start"),
    param("initial_pitch_angle", vr::INITIAL_PITCH_ANGLE, 0.0, Some("rad"), "theta at the start (front end up)"),
    param("initial_pitch_velocity", vr::INITIAL_PITCH_VELOCITY, 0.0, Some("rad/s"), "dtheta/dt at the start"),
    input("front_left_bolster_displacement", 30, "m", "Absolute vertical displacement of the front bolster's left end, + up (the center plate follows the mean of both ends)"),
    input("front_left_bolster_velocity", 31, "m/s", "Absolute vertical velocity of the front bolster's left end"),
    input("front_right_bolster_displacement", 32, "m", "Absolute vertical displacement of the front bolster's right end, + up"),
    input("front_right_bolster_velocity", 33, "m/s", "Absolute vertical velocity of the front bolster's right end"),
    input("rear_left_bolster_displacement", 34, "m", "Absolute vertical displacement of the rear bolster's left end, + up"),
    input("rear_left_bolster_velocity", 35, "m/s", "Absolute vertical velocity of the rear bolster's left end"),
    input("rear_right_bolster_displacement", 36, "m", "Absolute vertical displacement of the rear bolster's right end, + up"),
    input("rear_right_bolster_velocity", 37, "m/s", "Absolute vertical velocity of the rear bolster's right end"),
    output("front_center_plate_force", vr::FRONT_CENTER_PLATE_FORCE, Some("N"), "Force of the front bolster on the car body, + up (compressive): Mg/2 + k delta + c d(delta)/dt"),
    output("rear_center_plate_force", vr::REAR_CENTER_PLATE_FORCE, Some("N"), "Force of the rear bolster on the car body, + up (compressive)"),
    output("bounce_displacement", vr::BOUNCE_DISPLACEMENT, Some("m"), "z: center-of-mass displacement from the static equilibrium, + up"),
    output("bounce_velocity", vr::BOUNCE_VELOCITY, Some("m/s"), "dz/dt"),
    output("bounce_acceleration", vr::BOUNCE_ACCELERATION, Some("m/s2"), "d2z/dt2 with the current inputs"),
    output("pitch_angle", vr::PITCH_ANGLE, Some("rad"), "theta, front end up"),
    output("pitch_velocity", vr::PITCH_VELOCITY, Some("rad/s"), "dtheta/dt"),
    output("pitch_acceleration", vr::PITCH_ACCELERATION, Some("rad/s2"), "d2theta/dt2 with the current inputs"),
    output("front_acceleration", vr::FRONT_ACCELERATION, Some("m/s2"), "Vertical acceleration of the car body above the front center plate"),
    output("rear_acceleration", vr::REAR_ACCELERATION, Some("m/s2"), "Vertical acceleration of the car body above the rear center plate"),
    output("kinetic_energy", vr::KINETIC_ENERGY, Some("J"), "Kinetic energy of the car body"),
    output("potential_energy", vr::POTENTIAL_ENERGY, Some("J"), "Gravity M g z plus center-plate springs sum(P delta + k delta^2/2) with the current inputs"),
    output("center_plate_work", vr::CENTER_PLATE_WORK, Some("J"), "Work of the bolsters on car body + center plates since the start (exact over each step)"),
    output("damping_energy", vr::DAMPING_ENERGY, Some("J"), "Energy dissipated in the center-plate dampers since the start"),
    output("front_bolster_force_per_side", vr::FRONT_BOLSTER_FORCE_PER_SIDE, Some("N"), "Force of the car body on each end of the front bolster beyond the static load, + up: -(front_center_plate_force - Mg/2)/2"),
    output("rear_bolster_force_per_side", vr::REAR_BOLSTER_FORCE_PER_SIDE, Some("N"), "Force of the car body on each end of the rear bolster beyond the static load, + up"),
    calculated("bounce_frequency", vr::BOUNCE_FREQUENCY, Some("Hz"), "sqrt(2k/M)/(2 pi): bounce on rigid bolsters"),
    calculated("pitch_frequency", vr::PITCH_FREQUENCY, Some("Hz"), "sqrt(2k l^2/J)/(2 pi): pitch on rigid bolsters"),
    calculated("static_center_plate_load", vr::STATIC_CENTER_PLATE_LOAD, Some("N"), "P = M g/2 on each center plate"),
];

/// Identity and interface of the CarBody FMU.
pub static INFO: ModelInfo = ModelInfo {
    model_identifier: "CarBody",
    description: "Rigid freight-wagon car body in bounce and pitch on front and rear center-plate spring-dampers, integrated exactly (matrix exponential) over polynomial bolster inputs",
    version: env!("CARGO_PKG_VERSION"),
    variables: &VARIABLES,
    units: &UNITS,
    default_experiment: (0.0, 10.0, 0.001),
    max_output_derivative_order: 0,
    events_description: "Discrete events (the car-body model has none)",
    generation_tool: fmi2_slave::generation_tool!(),
};

const STATE_VERSION: u16 = 2;

/// Parameters and inputs as the host set them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Settings {
    params: CarBodyParameters,
    initial: BodyState,
    inputs: [f64; 8],
    derivatives: [[f64; 3]; 8],
}

impl Settings {
    /// Bolster-center jets: the mean of the two ends (front: sides 0, 1; rear: 2, 3).
    fn jets(&self) -> InputJets {
        let mut j = [[0.0; 4]; 4];
        for (k, jet) in j.iter_mut().enumerate() {
            // k: 0 front displacement, 1 front velocity, 2 rear displacement, 3 rear velocity.
            let (bogie, quantity) = (k / 2, k % 2);
            let ends = [2 * (2 * bogie) + quantity, 2 * (2 * bogie + 1) + quantity];
            jet[0] = 0.5 * (self.inputs[ends[0]] + self.inputs[ends[1]]);
            for o in 0..3 {
                jet[o + 1] = 0.5 * (self.derivatives[ends[0]][o] + self.derivatives[ends[1]][o]);
            }
        }
        j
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

fn input_index(r: u32) -> Option<usize> {
    (vr::FIRST_INPUT..=vr::LAST_INPUT)
        .contains(&r)
        .then(|| (r - vr::FIRST_INPUT) as usize)
}

/// The largest |value| of input `k` (even: displacement, odd: velocity) and its unit; the
/// `n`-th derivative's bound is this times MAX_RATE^n.
fn input_bound(k: usize) -> (f64, &'static str) {
    if k.is_multiple_of(2) {
        (limits::LENGTH.1, "m")
    } else {
        (limits::MAX_VELOCITY, "m/s")
    }
}

impl CarBodyFmu {
    fn body(&self) -> Result<CarBody, String> {
        match &self.body {
            Some(b) => Ok(b.clone()),
            None => CarBody::new(self.settings.params, 0.0, self.settings.initial),
        }
    }
}

impl SlaveModel for CarBodyFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        Self {
            settings: Settings {
                params: CarBodyParameters::default(),
                initial: [0.0; 4],
                inputs: [0.0; 8],
                derivatives: [[0.0; 3]; 8],
            },
            body: None,
        }
    }

    fn get_real(&self, r: u32) -> Result<f64, String> {
        let s = &self.settings;
        let p = &s.params;
        if let Some(k) = input_index(r) {
            return Ok(s.inputs[k]);
        }
        Ok(match r {
            vr::MASS => p.mass,
            vr::PITCH_INERTIA => p.pitch_inertia,
            vr::BOGIE_HALF_SPACING => p.bogie_half_spacing,
            vr::CENTER_PLATE_STIFFNESS => p.center_plate_stiffness,
            vr::CENTER_PLATE_DAMPING => p.center_plate_damping,
            vr::GRAVITY => p.gravity,
            vr::INITIAL_BOUNCE_DISPLACEMENT => s.initial[0],
            vr::INITIAL_BOUNCE_VELOCITY => s.initial[1],
            vr::INITIAL_PITCH_ANGLE => s.initial[2],
            vr::INITIAL_PITCH_VELOCITY => s.initial[3],
            vr::BOUNCE_FREQUENCY => p.bounce_frequency(),
            vr::PITCH_FREQUENCY => p.pitch_frequency(),
            vr::STATIC_CENTER_PLATE_LOAD => p.static_center_plate_load(),
            r => {
                let b = match &self.body {
                    Some(b) => std::borrow::Cow::Borrowed(b),
                    None => std::borrow::Cow::Owned(self.body()?),
                };
                let u = &s.centers();
                let p_static = b.params().static_center_plate_load();
                let [z, zd, th, thd] = *b.body();
                let l = b.params().bogie_half_spacing;
                match r {
                    vr::FRONT_CENTER_PLATE_FORCE => b.center_plate_forces(u)[0],
                    vr::REAR_CENTER_PLATE_FORCE => b.center_plate_forces(u)[1],
                    vr::BOUNCE_DISPLACEMENT => z,
                    vr::BOUNCE_VELOCITY => zd,
                    vr::BOUNCE_ACCELERATION => b.accelerations(u)[0],
                    vr::PITCH_ANGLE => th,
                    vr::PITCH_VELOCITY => thd,
                    vr::PITCH_ACCELERATION => b.accelerations(u)[1],
                    vr::FRONT_ACCELERATION => {
                        let a = b.accelerations(u);
                        a[0] + l * a[1]
                    }
                    vr::REAR_ACCELERATION => {
                        let a = b.accelerations(u);
                        a[0] - l * a[1]
                    }
                    vr::KINETIC_ENERGY => b.kinetic_energy(),
                    vr::POTENTIAL_ENERGY => b.potential_energy(u),
                    vr::CENTER_PLATE_WORK => b.center_plate_work(),
                    vr::DAMPING_ENERGY => b.damping_energy(),
                    vr::FRONT_BOLSTER_FORCE_PER_SIDE => {
                        -0.5 * (b.center_plate_forces(u)[0] - p_static)
                    }
                    vr::REAR_BOLSTER_FORCE_PER_SIDE => {
                        -0.5 * (b.center_plate_forces(u)[1] - p_static)
                    }
                    _ => return Err(format!("no Real variable with value reference {r}")),
                }
            }
        })
    }

    fn get_integer(&self, r: u32) -> Result<i32, String> {
        Err(format!("no Integer variable with value reference {r}"))
    }

    fn get_boolean(&self, r: u32) -> Result<bool, String> {
        Err(format!("no Boolean variable with value reference {r}"))
    }

    fn set_real(&mut self, r: u32, v: f64) -> Result<(), String> {
        if let Some(k) = input_index(r) {
            let (bound, unit) = input_bound(k);
            self.settings.inputs[k] = bounded_input(v, bound, unit)?;
            return Ok(());
        }
        let s = &mut self.settings;
        let p = &mut s.params;
        let slot = match r {
            vr::MASS => &mut p.mass,
            vr::PITCH_INERTIA => &mut p.pitch_inertia,
            vr::BOGIE_HALF_SPACING => &mut p.bogie_half_spacing,
            vr::CENTER_PLATE_STIFFNESS => &mut p.center_plate_stiffness,
            vr::CENTER_PLATE_DAMPING => &mut p.center_plate_damping,
            vr::GRAVITY => &mut p.gravity,
            vr::INITIAL_BOUNCE_DISPLACEMENT => &mut s.initial[0],
            vr::INITIAL_BOUNCE_VELOCITY => &mut s.initial[1],
            vr::INITIAL_PITCH_ANGLE => &mut s.initial[2],
            vr::INITIAL_PITCH_VELOCITY => &mut s.initial[3],
            _ => return Err(format!("value reference {r} cannot be set")),
        };
        *slot = v;
        Ok(())
    }

    fn set_integer(&mut self, r: u32, _v: i32) -> Result<(), String> {
        Err(format!("value reference {r} cannot be set"))
    }

    fn set_boolean(&mut self, r: u32, _v: bool) -> Result<(), String> {
        Err(format!("value reference {r} cannot be set"))
    }

    fn set_real_input_derivative(&mut self, r: u32, order: i32, v: f64) -> Result<(), String> {
        let k = input_index(r).ok_or_else(|| format!("value reference {r} is not an input"))?;
        let bound = |order: usize| input_bound(k).0 * limits::MAX_RATE.powi(order as i32);
        let (slot, v) = bounded_input_derivative(order, 3, v, bound)?;
        self.settings.derivatives[k][slot] = v;
        Ok(())
    }

    fn real_output_derivative(&self, r: u32, order: i32) -> Result<f64, String> {
        Err(format!(
            "output derivatives are not provided (value reference {r}, order {order})"
        ))
    }

    fn initialize(&mut self, start_time: f64, _log: Log) -> Result<(), String> {
        self.body = Some(CarBody::new(
            self.settings.params,
            start_time,
            self.settings.initial,
        )?);
        Ok(())
    }

    fn time(&self) -> f64 {
        self.body.as_ref().map_or(0.0, |b| b.time())
    }

    fn do_step(&mut self, h: f64, _log: Log) -> Result<StepOutcome, String> {
        fmi2_slave::transactional_step(self, |m| {
            let jets = m.settings.jets();
            let body = m.body.as_mut().ok_or("the simulation is not initialized")?;
            body.step(h, &jets)?;
            m.settings.derivatives = [[0.0; 3]; 8];
            Ok(StepOutcome::Completed)
        })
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
        for (k, (value, derivatives)) in saved
            .settings
            .inputs
            .iter()
            .zip(&saved.settings.derivatives)
            .enumerate()
        {
            let (bound, unit) = input_bound(k);
            bounded_input(*value, bound, unit)?;
            for (n, d) in derivatives.iter().enumerate() {
                bounded_input(*d, bound * limits::MAX_RATE.powi(n as i32 + 1), "")?;
            }
        }
        Ok(Self {
            settings: saved.settings,
            body: saved.body.as_ref().map(CarBody::from_state).transpose()?,
        })
    }
}
