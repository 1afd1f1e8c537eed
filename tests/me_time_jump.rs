//! Regression (found by the fuzzer, tests/fuzz_fmi.rs, with its default seed): a Model
//! Exchange host that jumps the time far ahead (fmi2SetTime(1e9) in event mode, then
//! fmi2NewDiscreteStates) made the event iteration count the 7e9 excitation periods crossed
//! one by one, seconds of work in one call (at larger jumps or start times an endless loop).
//! Now the count is set at once, exact as before, and the next time event is always ahead.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::time::{Duration, Instant};

use friction_wedge::model::Parameters;
use friction_wedge::solver::{Excitation, Simulator, SolverOptions};

fn simulator(start: f64) -> Simulator {
    let mut sim = Simulator::new(
        Parameters::default(),
        Excitation::default(),
        SolverOptions::default(),
        0.0,
        0.0,
    )
    .unwrap();
    sim.start_at(start).unwrap();
    sim
}

/// The periods counted after a jump to `t` are the periods that ended by then, counted
/// exactly like a host that stops at every boundary.
#[test]
fn a_time_jump_counts_the_crossed_periods_at_once() {
    let f = Excitation::default().frequency;
    for (start, t) in [
        (0.0, 1e9),
        (0.0, 1e11),
        (1.0, 0.9e12),
        (0.0, 3.0 / f + 1e-12),
    ] {
        let mut sim = simulator(start);
        let x = sim.me_states();
        sim.me_set(t, &x).unwrap();
        let t0 = Instant::now();
        let u = sim.me_update();
        assert!(
            t0.elapsed() < Duration::from_millis(50),
            "fmi2NewDiscreteStates after a jump to {t} s took {:?}",
            t0.elapsed()
        );
        let n = sim.state().completed_periods;
        assert_eq!(u.periods, n, "start {start}, t = {t}");
        // Every boundary up to t has passed, the next one is ahead.
        let last = start + n as f64 / f;
        let next = sim.me_next_event_time().expect("a next time event");
        assert!(
            last <= t + 1e-9 && next > t,
            "start {start}, t = {t}: {n} periods, next {next}"
        );
        assert_eq!(next, start + (n + 1) as f64 / f);
        // A second iteration at the same instant finds nothing to do.
        assert_eq!(sim.me_update().periods, 0);
    }
}

/// A start time so large that a period does not change it: the boundaries never pass (the
/// statistics stop, as in Co-Simulation), the iteration ends, no time event in the past.
#[test]
fn at_a_huge_start_time_the_iteration_ends_and_no_time_event_is_in_the_past() {
    for start in [1e20, 1e60, 1e99] {
        let mut sim = simulator(start);
        let t0 = Instant::now();
        sim.me_update();
        assert!(t0.elapsed() < Duration::from_millis(50), "start {start}");
        if let Some(next) = sim.me_next_event_time() {
            assert!(
                next > sim.state().time,
                "start {start}: next time event {next}"
            );
        }
    }
}
