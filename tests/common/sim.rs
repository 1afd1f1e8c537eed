//! Helpers shared by the physics test files: the simulator with the internal harmonic
//! excitation, advancing while collecting the events, the side-frame motion written out, the
//! friction pattern derived from the kinematics.

use std::f64::consts::PI;

use friction_wedge::model::{FrictionPattern, Parameters, SlidingDirection};
use friction_wedge::solver::{Event, Excitation, ExcitationSource, Simulator, SolverOptions};

use super::sliding_signs;

pub fn harmonic(amplitude: f64, frequency: f64) -> Excitation {
    Excitation {
        source: ExcitationSource::InternalHarmonic,
        amplitude,
        frequency,
    }
}

pub fn simulator(p: Parameters, amplitude: f64, frequency: f64) -> Simulator {
    Simulator::new(
        p,
        harmonic(amplitude, frequency),
        SolverOptions::default(),
        0.0,
        0.0,
    )
    .unwrap()
}

/// Advances to `t` and returns the events met on the way.
pub fn advance(sim: &mut Simulator, t: f64) -> Vec<Event> {
    let mut events = Vec::new();
    sim.advance_to(t, &mut |e: &Event| events.push(*e)).unwrap();
    events
}

/// Side-frame motion (Y_s, Ẏ_s, Ÿ_s) of `A cos 2πft`, written here.
pub fn base_motion(amplitude: f64, frequency: f64, t: f64) -> (f64, f64, f64) {
    let w = 2.0 * PI * frequency;
    (
        amplitude * (w * t).cos(),
        -amplitude * w * (w * t).sin(),
        -amplitude * w * w * (w * t).cos(),
    )
}

pub fn pattern_for(p: &Parameters, dir: SlidingDirection) -> FrictionPattern {
    let (s_side, s_bolster) = sliding_signs(p, dir.sign());
    FrictionPattern {
        side_frame_sliding_sign: s_side,
        bolster_sliding_sign: s_bolster,
    }
}
