//! Unit tests of the simulator.

use super::*;

/// A state saved at any communication point continues bit-identically, also in the middle
/// of a slide whose event was certified by a search started before the save.
#[test]
fn restored_states_continue_bit_identically_everywhere() -> Result<(), ModelError> {
    let opts = SolverOptions {
        stop_at_contact_loss: true,
        ..SolverOptions::default()
    };
    let new = || Simulator::new(Parameters::default(), Excitation::default(), opts, 0.0, 0.0);
    let (n, run) = (1000, 40);
    let mut sim = new()?;
    let mut states = Vec::with_capacity(n);
    let mut trace = Vec::with_capacity(n);
    // The friction energy as read (the state holds it at its mark, the closed form since).
    let bits = |sim: &Simulator| {
        let s = sim.state();
        (
            s.bolster_displacement.to_bits(),
            s.bolster_velocity.to_bits(),
            sim.statistics().friction_energy.to_bits(),
        )
    };
    for k in 1..=n {
        states.push(*sim.state());
        sim.advance_to(k as f64 * 1e-3, &mut |_| {})?;
        trace.push(bits(&sim));
    }
    for start in (0..n - run).step_by(3) {
        let mut restored = new()?;
        restored.set_state(states[start])?;
        for k in start + 1..=start + run {
            restored.advance_to(k as f64 * 1e-3, &mut |_| {})?;
            assert_eq!(
                bits(&restored),
                trace[k - 1],
                "restored at step {start}, differs after step {k}"
            );
        }
    }
    Ok(())
}

/// The deferred statistics (a mark, the closed form added where the mode ends) against the
/// same closed form added at every step, and ∫Y_b, ∫Y_b² against Simpson's rule on a 20 µs
/// grid of the motion (an independent reference, to its own error).
#[test]
fn deferred_statistics_match_per_step_sums_and_simpson() -> Result<(), ModelError> {
    let new = || {
        Simulator::new(
            Parameters::default(),
            Excitation::default(),
            SolverOptions::default(),
            0.0,
            0.0,
        )
    };
    let (mut deferred, mut stepwise, mut fine) = (new()?, new()?, new()?);
    let (steps, sub) = (2000, 50);
    let (mut simpson_y, mut simpson_y2) = (0.0, 0.0);
    let h = 1e-3 / sub as f64;
    let mut y0 = fine.state().bolster_displacement;
    for k in 1..=steps {
        deferred.advance_to(k as f64 * 1e-3, &mut |_| {})?;
        stepwise.advance_to(k as f64 * 1e-3, &mut |_| {})?;
        // The former arithmetic: each step's integrals added at once, marked again.
        stepwise.settle_statistics();
        stepwise.arm();
        for j in (2..=sub).step_by(2) {
            let t = |i: usize| ((k - 1) * sub + i) as f64 * h;
            fine.advance_to(t(j - 1), &mut |_| {})?;
            let y1 = fine.state().bolster_displacement;
            fine.advance_to(t(j), &mut |_| {})?;
            let y2 = fine.state().bolster_displacement;
            simpson_y += h / 3.0 * (y0 + 4.0 * y1 + y2);
            simpson_y2 += h / 3.0 * (y0 * y0 + 4.0 * y1 * y1 + y2 * y2);
            y0 = y2;
        }
    }
    let (a, b) = (deferred.statistics(), stepwise.statistics());
    let pairs = [
        (a.friction_energy, b.friction_energy),
        (a.integral_displacement, b.integral_displacement),
        (
            a.integral_displacement_squared,
            b.integral_displacement_squared,
        ),
    ];
    for (x, y) in pairs {
        assert!((x - y).abs() <= 1e-13 * y.abs(), "{x:e} vs {y:e} per step");
    }
    let rel = |x: f64, r: f64| (x - r).abs() / r.abs();
    assert!(
        rel(a.integral_displacement, simpson_y) < 1e-10,
        "{a:?} vs {simpson_y:e}"
    );
    assert!(
        rel(a.integral_displacement_squared, simpson_y2) < 1e-10,
        "{a:?} vs {simpson_y2:e}"
    );
    Ok(())
}

/// A restored state's statistics mark must be bounded and fit its mode; a rejected state
/// changes nothing.
#[test]
fn a_statistics_mark_that_does_not_fit_the_mode_is_refused() -> Result<(), ModelError> {
    let mut sim = Simulator::new(
        Parameters::default(),
        Excitation::default(),
        SolverOptions::default(),
        0.0,
        0.0,
    )?;
    sim.advance_to(0.0105, &mut |_| {})?;
    let before = *sim.state();
    assert!(matches!(before.mode, Mode::Slide(_)), "{:?}", before.mode);
    assert!(matches!(
        before.statistics_mark,
        StatisticsMark::Slide { .. }
    ));
    let mut misfit = before;
    misfit.statistics_mark = StatisticsMark::Stick { time: 0.01 };
    assert!(sim.set_state(misfit).is_err());
    assert_eq!(*sim.state(), before);
    let mut unbounded = before;
    if let StatisticsMark::Slide { ref mut sin, .. } = unbounded.statistics_mark {
        sin[0] = f64::NAN;
    }
    assert!(sim.set_state(unbounded).is_err());
    assert_eq!(*sim.state(), before);
    sim.set_state(before)?;
    assert_eq!(*sim.state(), before);
    Ok(())
}

/// The grid path skips the state's bound check only where arming certified it for the whole
/// span: at the paper's case, and not for a motion whose amplitude reaches half the bound
/// (there a grid step is still checked and undone when it fails).
#[test]
fn a_grid_span_is_certified_bounded_only_within_half_the_state_bound() -> Result<(), ModelError> {
    let opts = SolverOptions::default();
    let mut sim = Simulator::new(Parameters::default(), Excitation::default(), opts, 0.0, 0.0)?;
    let mut seen = (0, 0);
    for k in 1..=300 {
        sim.advance_to(k as f64 * 1e-3, &mut |_| {})?;
        if sim.grid.limit > f64::NEG_INFINITY {
            seen.0 += 1;
            seen.1 += usize::from(sim.grid.bounded);
        }
    }
    assert!(
        seen.0 > 100 && seen.1 == seen.0,
        "armed {} times, bounded {}",
        seen.0,
        seen.1
    );
    // A slide whose direct form reaches beyond half the bound, or a span whose end time does,
    // keeps the check.
    let dir = SlidingDirection::Up;
    let (r, _, _) = sim.mode_forcing(dir, 0.0);
    let f = sim.coefficients.mode(dir).f;
    let form = |y0: f64| SlideSegment::new(f, r, y0, 0.1).direct_form();
    let (Some(small), Some(big)) = (form(1e-3), form(0.75 * limits::MAX_STATE)) else {
        return Err(ModelError::other(
            "test",
            "no direct form at the paper's parameters",
        ));
    };
    assert!(sim.grid_span_bounded(GridKind::Direct, &small, 0.0, 1.0));
    assert!(!sim.grid_span_bounded(GridKind::Direct, &big, 0.0, 1.0));
    assert!(!sim.grid_span_bounded(GridKind::Stick, &small, 0.0, limits::MAX_STATE));
    assert!(!sim.grid_span_bounded(GridKind::General, &small, 0.0, 1.0));
    Ok(())
}
