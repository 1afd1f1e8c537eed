//! The TrackIrregularity FMU: a source with no inputs whose outputs are the vertical
//! displacement, velocity and acceleration of the four side frames (exact time derivatives up
//! to order 3 through fmi2GetRealOutputDerivatives).

use std::cell::Cell;

use serde::{Deserialize, Serialize};

use crate::common::UNITS;
use crate::track::{Track, TrackParameters, MAX_ORDER, SIDE_FRAMES};
use fmi2_slave::checks::{restore_model_state, save_model_state};
use fmi2_slave::variables::{
    calculated, output, param, ranged, var, Causality as C, Kind, ModelInfo, Variability as V,
    Variable,
};
use fmi2_slave::{Log, SlaveModel, StepOutcome};

/// Value references: parameters 1–29, outputs 100–139, calculated 140–159.
pub mod vr {
    #![allow(missing_docs)]
    pub const SPEED: u32 = 1;
    pub const BOGIE_HALF_SPACING: u32 = 2;
    pub const HALF_WHEELBASE: u32 = 3;
    pub const SHORTEST_WAVELENGTH: u32 = 4;
    pub const LONGEST_WAVELENGTH: u32 = 5;
    pub const FADE_IN_DISTANCE: u32 = 6;
    pub const TRACK_CLASS: u32 = 20;
    pub const SEED: u32 = 21;
    pub const COMPONENT_COUNT: u32 = 22;
    /// Side frame k (0..4), quantity q (0 displacement, 1 velocity, 2 acceleration): 100 + 3k + q.
    pub const FIRST_OUTPUT: u32 = 100;
    pub const PROFILE_STANDARD_DEVIATION: u32 = 140;
}

const INF: f64 = f64::INFINITY;

const fn int_param(
    name: &'static str,
    r: u32,
    start: i32,
    lo: f64,
    hi: f64,
    d: &'static str,
) -> Variable {
    ranged(
        var(
            name,
            r,
            Kind::Integer(Some(start)),
            C::Parameter,
            V::Fixed,
            None,
            d,
        ),
        lo,
        hi,
    )
}

#[rustfmt::skip]
static VARIABLES: [Variable; 22] = [
    ranged(param("speed", vr::SPEED, 60.0 / 3.6, Some("m/s"), "Running speed V (default 60 km/h)"), 0.0, INF),
    ranged(param("bogie_half_spacing", vr::BOGIE_HALF_SPACING, 2.705, Some("m"), "Half the bogie center distance l: the rear bogie sees the front bogie's track 2l/V later"), 0.0, INF),
    ranged(param("half_wheelbase", vr::HALF_WHEELBASE, 0.914, Some("m"), "Half the bogie wheelbase a: a side frame moves with the mean rail height under its two axles"), 0.0, INF),
    ranged(param("shortest_wavelength", vr::SHORTEST_WAVELENGTH, 1.0, Some("m"), "Shortest wavelength of the profile"), 0.0, INF),
    ranged(param("longest_wavelength", vr::LONGEST_WAVELENGTH, 100.0, Some("m"), "Longest wavelength of the profile"), 0.0, INF),
    ranged(param("fade_in_distance", vr::FADE_IN_DISTANCE, 20.0, Some("m"), "Length of the C3 fade-in of the profile at the start (everything starts at rest)"), 0.0, INF),
    int_param("track_class", vr::TRACK_CLASS, 4, 1.0, 6.0, "FRA track class 1..6 of the vertical-profile PSD"),
    int_param("seed", vr::SEED, 1, -2_147_483_648.0, 2_147_483_647.0, "Seed of the random phases (SplitMix64)"),
    int_param("component_count", vr::COMPONENT_COUNT, 512, 1.0, 100_000.0, "Number of cosines per rail"),
    output("front_left_side_frame_displacement", 100, Some("m"), "Vertical displacement of the front-left side frame, + up"),
    output("front_left_side_frame_velocity", 101, Some("m/s"), "Vertical velocity of the front-left side frame"),
    output("front_left_side_frame_acceleration", 102, Some("m/s2"), "Vertical acceleration of the front-left side frame"),
    output("front_right_side_frame_displacement", 103, Some("m"), "Vertical displacement of the front-right side frame, + up"),
    output("front_right_side_frame_velocity", 104, Some("m/s"), "Vertical velocity of the front-right side frame"),
    output("front_right_side_frame_acceleration", 105, Some("m/s2"), "Vertical acceleration of the front-right side frame"),
    output("rear_left_side_frame_displacement", 106, Some("m"), "Vertical displacement of the rear-left side frame, + up"),
    output("rear_left_side_frame_velocity", 107, Some("m/s"), "Vertical velocity of the rear-left side frame"),
    output("rear_left_side_frame_acceleration", 108, Some("m/s2"), "Vertical acceleration of the rear-left side frame"),
    output("rear_right_side_frame_displacement", 109, Some("m"), "Vertical displacement of the rear-right side frame, + up"),
    output("rear_right_side_frame_velocity", 110, Some("m/s"), "Vertical velocity of the rear-right side frame"),
    output("rear_right_side_frame_acceleration", 111, Some("m/s2"), "Vertical acceleration of the rear-right side frame"),
    calculated("profile_standard_deviation", vr::PROFILE_STANDARD_DEVIATION, Some("m"), "Standard deviation of each rail's profile after the fade-in, sqrt(sum a_n^2/2)"),
];

/// Identity and interface of the TrackIrregularity FMU.
pub static INFO: ModelInfo = ModelInfo {
    model_identifier: "TrackIrregularity",
    description: "Vertical track irregularity (FRA track-class PSD, seeded random phases) under the four side frames of a wagon on two bogies, with the wheelbase and bogie-spacing delays",
    version: env!("CARGO_PKG_VERSION"),
    variables: &VARIABLES,
    units: &UNITS,
    default_experiment: (0.0, 10.0, 0.001),
    max_output_derivative_order: 3,
    events_description: "Discrete events (the track model has none)",
    generation_tool: fmi2_slave::generation_tool!(),
};

const STATE_VERSION: u16 = 1;

#[derive(Serialize, Deserialize)]
struct Saved {
    params: TrackParameters,
    start_time: f64,
    time: Option<f64>,
}

/// The TrackIrregularity FMU model.
#[derive(Debug, Clone)]
pub struct TrackFmu {
    params: TrackParameters,
    start_time: f64,
    /// The drawn track and the current time, after initialization.
    running: Option<(Track, f64)>,
    /// Each side frame's jet at the time it was last evaluated: every output of a side frame
    /// at one instant comes from one evaluation of its cosine sums.
    jets: Cell<[Option<(f64, Jet)>; 4]>,
}

/// Value and time derivatives of one side frame's displacement.
type Jet = [f64; MAX_ORDER + 1];

impl TrackFmu {
    fn value(&self, r: u32, order: usize) -> Result<f64, String> {
        let k = (r - vr::FIRST_OUTPUT) as usize / 3;
        let q = (r - vr::FIRST_OUTPUT) as usize % 3;
        if k >= SIDE_FRAMES.len() || q + order > MAX_ORDER {
            return Err(format!("no Real output with value reference {r}"));
        }
        let jet = match &self.running {
            Some((track, t)) => {
                let mut cache = self.jets.get();
                match cache[k] {
                    Some((at, jet)) if at.to_bits() == t.to_bits() => jet,
                    _ => {
                        let jet = track.side_frame_jet(k, t - self.start_time);
                        cache[k] = Some((*t, jet));
                        self.jets.set(cache);
                        jet
                    }
                }
            }
            None => Track::new(self.params)?.side_frame_jet(k, 0.0),
        };
        Ok(jet[q + order])
    }

    /// Every output evaluated (the generic layer's default check, done where the parameters
    /// first apply).
    fn check_all_outputs(&self) -> Result<(), String> {
        for r in vr::FIRST_OUTPUT..vr::FIRST_OUTPUT + 12 {
            let x = self.value(r, 0)?;
            if !x.is_finite() {
                return Err(format!("output {r} would be {x}"));
            }
        }
        Ok(())
    }

    fn standard_deviation(&self) -> Result<f64, String> {
        Ok(match &self.running {
            Some((t, _)) => t.standard_deviation(),
            None => Track::new(self.params)?.standard_deviation(),
        })
    }
}

impl SlaveModel for TrackFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        Self {
            params: TrackParameters::default(),
            start_time: 0.0,
            running: None,
            jets: Cell::new([None; 4]),
        }
    }

    fn get_real(&self, r: u32) -> Result<f64, String> {
        let p = &self.params;
        Ok(match r {
            vr::SPEED => p.speed,
            vr::BOGIE_HALF_SPACING => p.bogie_half_spacing,
            vr::HALF_WHEELBASE => p.half_wheelbase,
            vr::SHORTEST_WAVELENGTH => p.shortest_wavelength,
            vr::LONGEST_WAVELENGTH => p.longest_wavelength,
            vr::FADE_IN_DISTANCE => p.fade_in_distance,
            vr::PROFILE_STANDARD_DEVIATION => self.standard_deviation()?,
            r if (vr::FIRST_OUTPUT..vr::FIRST_OUTPUT + 12).contains(&r) => self.value(r, 0)?,
            r => return Err(format!("no Real variable with value reference {r}")),
        })
    }

    fn get_integer(&self, r: u32) -> Result<i32, String> {
        Ok(match r {
            vr::TRACK_CLASS => self.params.track_class,
            vr::SEED => self.params.seed,
            vr::COMPONENT_COUNT => self.params.component_count,
            r => return Err(format!("no Integer variable with value reference {r}")),
        })
    }

    fn get_boolean(&self, r: u32) -> Result<bool, String> {
        Err(format!("no Boolean variable with value reference {r}"))
    }

    fn set_real(&mut self, r: u32, v: f64) -> Result<(), String> {
        let p = &mut self.params;
        let slot = match r {
            vr::SPEED => &mut p.speed,
            vr::BOGIE_HALF_SPACING => &mut p.bogie_half_spacing,
            vr::HALF_WHEELBASE => &mut p.half_wheelbase,
            vr::SHORTEST_WAVELENGTH => &mut p.shortest_wavelength,
            vr::LONGEST_WAVELENGTH => &mut p.longest_wavelength,
            vr::FADE_IN_DISTANCE => &mut p.fade_in_distance,
            _ => return Err(format!("value reference {r} cannot be set")),
        };
        *slot = v;
        Ok(())
    }

    fn set_integer(&mut self, r: u32, v: i32) -> Result<(), String> {
        let p = &mut self.params;
        let slot = match r {
            vr::TRACK_CLASS => &mut p.track_class,
            vr::SEED => &mut p.seed,
            vr::COMPONENT_COUNT => &mut p.component_count,
            _ => return Err(format!("value reference {r} cannot be set")),
        };
        *slot = v;
        Ok(())
    }

    fn set_boolean(&mut self, r: u32, _v: bool) -> Result<(), String> {
        Err(format!("value reference {r} cannot be set"))
    }

    fn set_real_input_derivative(&mut self, r: u32, _order: i32, _v: f64) -> Result<(), String> {
        Err(format!("value reference {r} is not an input"))
    }

    fn real_output_derivative(&self, r: u32, order: i32) -> Result<f64, String> {
        if !(1..=3).contains(&order) {
            return Err(format!(
                "derivative order {order} is not supported: valid is 1..=3"
            ));
        }
        if !(vr::FIRST_OUTPUT..vr::FIRST_OUTPUT + 12).contains(&r) {
            return Err(format!("value reference {r} is not a Real output"));
        }
        self.value(r, order as usize)
    }

    fn initialize(&mut self, start_time: f64, _log: Log) -> Result<(), String> {
        let track = Track::new(self.params)?;
        self.start_time = start_time;
        self.running = Some((track, start_time));
        self.jets.set([None; 4]);
        self.check_all_outputs()
    }

    fn time(&self) -> f64 {
        self.running.as_ref().map_or(self.start_time, |(_, t)| *t)
    }

    fn do_step(&mut self, h: f64, _log: Log) -> Result<StepOutcome, String> {
        fmi2_slave::transactional_step(self, |m| {
            let (_, t) = m
                .running
                .as_mut()
                .ok_or("the simulation is not initialized")?;
            *t += h;
            Ok(StepOutcome::Completed)
        })
    }

    fn check_outputs(&self) -> Result<(), String> {
        // The outputs are sums of cosines with finite amplitudes times a polynomial fade-in
        // (valid parameters, checked with a full evaluation at initialization and restore):
        // finite exactly when the time is.
        match &self.running {
            Some((_, t)) if !(t - self.start_time).is_finite() => Err(format!(
                "the time {t} s from the start {} s is not finite",
                self.start_time
            )),
            _ => Ok(()),
        }
    }

    fn save(&self) -> Vec<u8> {
        let saved = Saved {
            params: self.params,
            start_time: self.start_time,
            time: self.running.as_ref().map(|(_, t)| *t),
        };
        save_model_state(STATE_VERSION, &saved)
    }

    fn restore(bytes: &[u8]) -> Result<Self, String> {
        let saved: Saved = restore_model_state(STATE_VERSION, bytes)?;
        let running = match saved.time {
            Some(t) => Some((Track::new(saved.params)?, t)),
            None => None,
        };
        let m = Self {
            params: saved.params,
            start_time: saved.start_time,
            running,
            jets: Cell::new([None; 4]),
        };
        if m.running.is_some() {
            m.check_all_outputs()?;
        }
        Ok(m)
    }
}
