//! Physics tests, event times vs closed form: the free motion under constant inputs, from rest,
//! event by event (times, modes, displacements) and between events.
//!
//! Every check compares against a reference computed independently in this file (or in `common`):
//! the closed-form chain of half-cycles of the free motion with the paper's band rule — never
//! against numbers printed by the code.

use std::f64::consts::PI;

use crate::common::sim::{advance, harmonic, pattern_for};
use crate::common::{assert_close, parameter_sets};
use friction_wedge::model::{ClosedForm, Coefficients, Parameters, SlidingDirection};
use friction_wedge::solver::{
    Event, EventKind, Excitation, ExcitationSource, InputTrajectory, Mode, Signal, Simulator,
    SolverOptions,
};
use proptest::prelude::*;

/// The chain of half-cycles of the motion from rest at `y_start` under a constant apparent
/// gravity `q = g + Ÿ_s` and a constant external force `force`, up to `t_end`: (time, from, to,
/// y) of each velocity zero, from y'' + f y = -h - l q + F/m_eff in each direction, with the
/// paper's band rule (slide up below y0+, down above y0-, else stick).
fn free_chain(
    p: &Parameters,
    y_start: f64,
    q: f64,
    force: f64,
    t_end: f64,
) -> Vec<(f64, Mode, Mode, f64)> {
    let law = |dir: SlidingDirection| {
        let cf = ClosedForm::new(p, pattern_for(p, dir));
        let eq = (-cf.h - cf.l * q + force / cf.effective_mass) / cf.f;
        (cf.f.sqrt(), eq)
    };
    let (w_up, y_up) = law(SlidingDirection::Up);
    let (w_down, y_down) = law(SlidingDirection::Down);
    let decide = |y: f64| {
        if y < y_up {
            Mode::Slide(SlidingDirection::Up)
        } else if y > y_down {
            Mode::Slide(SlidingDirection::Down)
        } else {
            Mode::Stick
        }
    };
    let mut out = Vec::new();
    let (mut t, mut y) = (0.0, y_start);
    let mut mode = decide(y);
    while let Mode::Slide(dir) = mode {
        let (w, eq) = match dir {
            SlidingDirection::Up => (w_up, y_up),
            SlidingDirection::Down => (w_down, y_down),
        };
        // y(τ) = eq + (y - eq) cos wτ: next velocity zero at τ = π/w, y = 2 eq - y.
        t += PI / w;
        if t > t_end {
            break;
        }
        y = 2.0 * eq - y;
        let next = decide(y);
        out.push((t, mode, next, y));
        mode = next;
    }
    out
}

/// Runs the simulator from rest at `y_start` with constant inputs and compares its events with
/// the closed-form chain.
fn check_free_chain(p: &Parameters, y_start: f64, base_acc: f64, force: f64, t_end: f64) -> usize {
    let chain = free_chain(p, y_start, p.gravity + base_acc, force, t_end);
    let excitation = Excitation {
        source: ExcitationSource::Inputs,
        amplitude: 0.0,
        frequency: 0.0,
    };
    let mut sim = Simulator::new(*p, excitation, SolverOptions::default(), y_start, 0.0).unwrap();
    sim.set_inputs(InputTrajectory {
        side_frame_acceleration: Signal::constant(base_acc),
        bolster_external_force: Signal::constant(force),
        ..InputTrajectory::default()
    });
    // The initial mode is decided again with the inputs in place (as the FMU does).
    sim.start_at(0.0).unwrap();
    let events = advance(&mut sim, t_end);
    assert_events_follow_chain(&events, &chain, y_start, 1e-12, y_start.abs().max(1e-3));
    events.len()
}

/// The simulator's events are the closed-form chain: same count, velocity zeros with the
/// same mode changes, times to 1e-12 s and displacements to `tol` relative to `amplitude`.
fn assert_events_follow_chain(
    events: &[Event],
    chain: &[(f64, Mode, Mode, f64)],
    y_start: f64,
    tol: f64,
    amplitude: f64,
) {
    assert_eq!(
        events.len(),
        chain.len(),
        "y0 = {y_start}: {events:?} vs {chain:?}"
    );
    for (e, &(t, from, to, y)) in events.iter().zip(chain) {
        assert_eq!(e.kind, EventKind::VelocityZero);
        assert_eq!((e.from, e.to), (from, to), "{e:?}");
        assert!(
            (e.time - t).abs() < 1e-12,
            "event time {} vs {t}, diff {:e}",
            e.time,
            e.time - t
        );
        assert_close(
            "event displacement",
            e.bolster_displacement,
            y,
            tol,
            amplitude,
        );
    }
}

#[test]
fn free_vibration_with_constant_inputs_matches_closed_form() {
    let p = Parameters::default();
    for (y_start, base_acc, force) in [
        (-0.02, 0.0, 0.0),
        (-0.02, 4.0, 0.0),
        (0.018, -3.0, 6.0),
        (-0.03, 0.0, -4.0),
    ] {
        let n = check_free_chain(&p, y_start, base_acc, force, 2.0);
        assert!(n >= 3, "{n}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, max_global_rejects: 100_000, failure_persistence: None, .. ProptestConfig::default() })]

    /// Event times and displacements of the free motion on random parameter sets.
    #[test]
    fn free_vibration_random_parameter_sets(
        p in parameter_sets(),
        offset in 0.002f64..0.03,
        above in any::<bool>(),
        base_acc in -4.0f64..4.0,
        force in -5.0f64..5.0,
    ) {
        prop_assume!(Coefficients::for_parameters(&p).is_ok());
        let c = Coefficients::for_parameters(&p).unwrap();
        let q = p.gravity + base_acc;
        let y_up = (-c.up.h - c.up.l * q + c.up.e * force) / c.up.f;
        let y_down = (-c.down.h - c.down.l * q + c.down.e * force) / c.down.f;
        let y_start = if above { y_down + offset } else { y_up - offset };
        check_free_chain(&p, y_start, base_acc, force, 1.0);
    }
}

#[test]
fn free_vibration_event_times_match_closed_form() {
    let p = Parameters::default();
    let cf_up = ClosedForm::new(&p, pattern_for(&p, SlidingDirection::Up));
    for (y_start, frequency) in [(-0.02, 0.0), (-0.02, 7.0), (0.015, 0.0), (-0.0421, 3.3)] {
        let chain = free_chain(&p, y_start, p.gravity, 0.0, 2.0);
        assert!(chain.len() >= 3, "{chain:?}");
        let mut sim = Simulator::new(
            p,
            harmonic(0.0, frequency),
            SolverOptions::default(),
            y_start,
            0.0,
        )
        .unwrap();
        let events = advance(&mut sim, 2.0);
        if y_start < 0.0 {
            // The first velocity zero of the up slide from rest is at π/√f+ exactly.
            let t1 = PI / cf_up.f.sqrt();
            assert!(
                (events[0].time - t1).abs() < 1e-12,
                "{} vs {t1}",
                events[0].time
            );
        }
        let amplitude = y_start.abs();
        assert_events_follow_chain(&events, &chain, y_start, 1e-13, amplitude);
        // Stuck for good (no excitation), at the last event's displacement.
        assert!(sim.outputs().sticking);
        assert!(advance(&mut sim, 5.0).is_empty());
        let y_last = chain.last().unwrap().3;
        assert_close(
            "stuck displacement",
            sim.state().bolster_displacement,
            y_last,
            1e-13,
            amplitude,
        );
    }
}

#[test]
fn free_vibration_position_between_events_matches_closed_form() {
    // Between t = 0 and the first event the motion is y = y+ + (y0 - y+) cos(√f+ t).
    let p = Parameters::default();
    let cf = ClosedForm::new(&p, pattern_for(&p, SlidingDirection::Up));
    let w = cf.f.sqrt();
    let eq = -(cf.h + cf.l * p.gravity) / cf.f;
    let y0 = -0.02;
    let mut sim = Simulator::new(p, harmonic(0.0, 0.0), SolverOptions::default(), y0, 0.0).unwrap();
    for i in 1..100 {
        let t = PI / w * i as f64 / 100.0;
        assert!(advance(&mut sim, t).is_empty());
        let o = sim.outputs();
        let y = eq + (y0 - eq) * (w * t).cos();
        let v = -(y0 - eq) * w * (w * t).sin();
        assert_close("y", o.bolster_displacement, y, 1e-13, y0.abs());
        assert_close("v", o.bolster_velocity, v, 1e-13, y0.abs() * w);
        assert_close(
            "a",
            o.bolster_acceleration,
            -cf.f * (y - eq),
            1e-12,
            y0.abs() * w * w,
        );
        assert_eq!(o.sliding_direction, 1);
    }
}
