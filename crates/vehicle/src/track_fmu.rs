//! The TrackIrregularity FMU: a source with no inputs whose outputs are the vertical
//! displacement, velocity and acceleration of the four side frames (exact time derivatives up
//! to order 3 through fmi2GetRealOutputDerivatives).

use std::cell::Cell;

use serde::{Deserialize, Serialize};

use crate::common::UNITS;
use crate::track::{Track, TrackParameters, MAX_ORDER, SIDE_FRAMES};
use fmi_core::checks::{restore_model_state, save_model_state};
use fmi_core::variables::{Causality, ModelInfo};
use fmi_core::{CoSimulation, Experiment, Interface, Log, Model, StepReport, StepStop};

const INF: f64 = f64::INFINITY;

// The side frames, in the order of `SIDE_FRAMES`.
const FRONT_LEFT: usize = 0;
const FRONT_RIGHT: usize = 1;
const REAR_LEFT: usize = 2;
const REAR_RIGHT: usize = 3;

fmi_core::variables! {
    impl TrackFmu;

    speed: Float64(60.0 / 3.6) = 1, Parameter unit("m/s") range(0.0, INF)
        about("Running speed V (default 60 km/h)")
        => field(params.speed);
    bogie_half_spacing: Float64(2.705) = 2, Parameter unit("m") range(0.0, INF)
        about("Half the bogie center distance l: the rear bogie sees the front bogie's track \
               2l/V later")
        => field(params.bogie_half_spacing);
    half_wheelbase: Float64(0.914) = 3, Parameter unit("m") range(0.0, INF)
        about("Half the bogie wheelbase a: a side frame moves with the mean rail height under \
               its two axles")
        => field(params.half_wheelbase);
    shortest_wavelength: Float64(1.0) = 4, Parameter unit("m") range(0.0, INF)
        about("Shortest wavelength of the profile")
        => field(params.shortest_wavelength);
    longest_wavelength: Float64(100.0) = 5, Parameter unit("m") range(0.0, INF)
        about("Longest wavelength of the profile")
        => field(params.longest_wavelength);
    fade_in_distance: Float64(20.0) = 6, Parameter unit("m") range(0.0, INF)
        about("Length of the C3 fade-in of the profile at the start (everything starts at \
               rest)")
        => field(params.fade_in_distance);
    track_class: Int32(4) = 20, Parameter range(1.0, 6.0)
        about("FRA track class 1..6 of the vertical-profile PSD")
        => field(params.track_class);
    seed: Int32(1) = 21, Parameter range(-2_147_483_648.0, 2_147_483_647.0)
        about("Seed of the random phases (SplitMix64)")
        => field(params.seed);
    component_count: Int32(512) = 22, Parameter range(1.0, 100_000.0)
        about("Number of cosines per rail")
        => field(params.component_count);

    // Outputs: the jet of each side frame's displacement at the current time (derivatives
    // through fmi2GetRealOutputDerivatives).
    front_left_side_frame_displacement: Float64 = 100, Output unit("m")
        about("Vertical displacement of the front-left side frame, + up")
        => jet(|m, n| m.side_frame(FRONT_LEFT, n));
    front_left_side_frame_velocity: Float64 = 101, Output unit("m/s")
        about("Vertical velocity of the front-left side frame")
        => jet(|m, n| m.side_frame(FRONT_LEFT, n + 1));
    front_left_side_frame_acceleration: Float64 = 102, Output unit("m/s2")
        about("Vertical acceleration of the front-left side frame")
        => jet(|m, n| m.side_frame(FRONT_LEFT, n + 2));
    front_right_side_frame_displacement: Float64 = 103, Output unit("m")
        about("Vertical displacement of the front-right side frame, + up")
        => jet(|m, n| m.side_frame(FRONT_RIGHT, n));
    front_right_side_frame_velocity: Float64 = 104, Output unit("m/s")
        about("Vertical velocity of the front-right side frame")
        => jet(|m, n| m.side_frame(FRONT_RIGHT, n + 1));
    front_right_side_frame_acceleration: Float64 = 105, Output unit("m/s2")
        about("Vertical acceleration of the front-right side frame")
        => jet(|m, n| m.side_frame(FRONT_RIGHT, n + 2));
    rear_left_side_frame_displacement: Float64 = 106, Output unit("m")
        about("Vertical displacement of the rear-left side frame, + up")
        => jet(|m, n| m.side_frame(REAR_LEFT, n));
    rear_left_side_frame_velocity: Float64 = 107, Output unit("m/s")
        about("Vertical velocity of the rear-left side frame")
        => jet(|m, n| m.side_frame(REAR_LEFT, n + 1));
    rear_left_side_frame_acceleration: Float64 = 108, Output unit("m/s2")
        about("Vertical acceleration of the rear-left side frame")
        => jet(|m, n| m.side_frame(REAR_LEFT, n + 2));
    rear_right_side_frame_displacement: Float64 = 109, Output unit("m")
        about("Vertical displacement of the rear-right side frame, + up")
        => jet(|m, n| m.side_frame(REAR_RIGHT, n));
    rear_right_side_frame_velocity: Float64 = 110, Output unit("m/s")
        about("Vertical velocity of the rear-right side frame")
        => jet(|m, n| m.side_frame(REAR_RIGHT, n + 1));
    rear_right_side_frame_acceleration: Float64 = 111, Output unit("m/s2")
        about("Vertical acceleration of the rear-right side frame")
        => jet(|m, n| m.side_frame(REAR_RIGHT, n + 2));

    profile_standard_deviation: Float64 = 140, CalculatedParameter unit("m")
        about("Standard deviation of each rail's profile after the fade-in, sqrt(sum a_n^2/2)")
        => get(|m| m.standard_deviation());
}

/// Identity and interface of the TrackIrregularity FMU.
pub static INFO: ModelInfo = ModelInfo {
    model_identifier: "TrackIrregularity",
    description: "Vertical track irregularity (FRA track-class PSD, seeded random phases) under \
                  the four side frames of a wagon on two bogies, with the wheelbase and \
                  bogie-spacing delays",
    version: env!("CARGO_PKG_VERSION"),
    variables: VARIABLES,
    units: &UNITS,
    default_experiment: (0.0, 10.0, 0.001),
    max_output_derivative_order: 3,
    events_description: "Discrete events (the track model has none)",
    generation_tool: fmi_core::generation_tool!(),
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
    /// The time derivative of order `order` of side frame `k`'s displacement now.
    fn side_frame(&self, k: usize, order: usize) -> Result<f64, String> {
        if k >= SIDE_FRAMES.len() || order > MAX_ORDER {
            return Err(format!(
                "no derivative of order {order} of side frame {k} (valid: orders 0..={MAX_ORDER})"
            ));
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
        Ok(jet[order])
    }

    /// Every output evaluated (the generic layer's default check, done where the parameters
    /// first apply).
    fn check_all_outputs(&self) -> Result<(), String> {
        for v in VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Output)
        {
            let r = v.value_reference;
            let x = self.read_float64(r)?;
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

impl Model for TrackFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new(_interface: Interface) -> Self {
        Self {
            params: TrackParameters::default(),
            start_time: 0.0,
            running: None,
            jets: Cell::new([None; 4]),
        }
    }

    fmi_core::variable_methods!();

    fn initialize(&mut self, experiment: &Experiment, _log: Log) -> Result<(), String> {
        let start_time = experiment.start_time;
        let track = Track::new(self.params)?;
        self.start_time = start_time;
        self.running = Some((track, start_time));
        self.jets.set([None; 4]);
        self.check_all_outputs()
    }

    fn time(&self) -> f64 {
        self.running.as_ref().map_or(self.start_time, |(_, t)| *t)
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

impl CoSimulation for TrackFmu {
    fn do_step(&mut self, h: f64, _stop: StepStop, _log: Log) -> Result<StepReport, String> {
        // No events: every step reaches its end, whatever `stop` asks.
        fmi_core::transactional_step(self, |m| {
            let (_, t) = m
                .running
                .as_mut()
                .ok_or("the simulation is not initialized")?;
            *t += h;
            Ok(StepReport::REACHED)
        })
    }

    fmi_core::input_derivative_method!();

    fn output_derivative(&self, r: u32, order: i32) -> Result<f64, String> {
        if !(1..=3).contains(&order) {
            return Err(format!(
                "derivative order {order} is not supported: valid is 1..=3"
            ));
        }
        self.read_float64_derivative(r, order as usize)
    }
}
