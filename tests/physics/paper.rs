//! Physics tests, the paper's results: the qualitative stick/slide results (Table 1,
//! A = 15 mm), the 339 events of 10 s at 7 Hz, the paper's RK4 and its convergence order, the
//! harmonic balance (eqs 18a, 18b).
//!
//! Every check compares against a reference computed independently in this file (or in `common`):
//! the paper's qualitative results, the independent chain of tests/python/test_events.py, the exact
//! solver, the Galerkin equations — never against numbers printed by the code.

use std::f64::consts::PI;

use crate::common::assert_close;
use crate::common::sim::{advance, harmonic, simulator};
use friction_wedge::model::{Coefficients, HarmonicBalance, Parameters, SlidingDirection};
use friction_wedge::solver::{Event, Method, Mode, Simulator, SolverOptions};

// ---------------------------------------------------------------------------------------------
// the paper's qualitative results (Table 1, A = 15 mm)

#[test]
fn permanent_stick_at_2hz() {
    let mut sim = simulator(Parameters::default(), 0.015, 2.0);
    let early = advance(&mut sim, 2.0);
    assert!(!early.is_empty());
    assert!(early.last().unwrap().to == Mode::Stick);
    let y = sim.state().bolster_displacement;
    for i in 1..=400 {
        let t = 2.0 + 4.0 * i as f64 / 400.0;
        let ev = advance(&mut sim, t);
        assert!(ev.is_empty(), "event after 2 s: {ev:?}");
        let o = sim.outputs();
        assert!(o.sticking && o.bolster_velocity == 0.0 && o.bolster_displacement == y);
    }
}

/// Events of `periods` steady-state periods from `t0`, grouped per period, with the extreme
/// displacements of each period from a dense sampling.
fn steady_periods(
    amplitude: f64,
    frequency: f64,
    t0: f64,
    periods: usize,
) -> Vec<(Vec<Event>, f64, f64)> {
    let mut sim = simulator(Parameters::default(), amplitude, frequency);
    advance(&mut sim, t0);
    let period = 1.0 / frequency;
    let mut out = Vec::new();
    for k in 0..periods {
        let mut events = Vec::new();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 1..=500 {
            let t = t0 + period * (k as f64 + i as f64 / 500.0);
            events.extend(advance(&mut sim, t));
            let y = sim.state().bolster_displacement;
            lo = lo.min(y);
            hi = hi.max(y);
        }
        for e in &events {
            lo = lo.min(e.bolster_displacement);
            hi = hi.max(e.bolster_displacement);
        }
        out.push((events, lo, hi));
    }
    out
}

fn sticks_at(events: &[Event], from: SlidingDirection, y: f64) -> bool {
    events.iter().any(|e| {
        e.from == Mode::Slide(from)
            && e.to == Mode::Stick
            && (e.bolster_displacement - y).abs() < 1e-12
    })
}

#[test]
fn sticks_at_peak_and_trough_at_5hz() {
    for (events, lo, hi) in steady_periods(0.015, 5.0, 3.0, 5) {
        assert!(
            sticks_at(&events, SlidingDirection::Up, hi),
            "no stick at the peak {hi}: {events:?}"
        );
        assert!(
            sticks_at(&events, SlidingDirection::Down, lo),
            "no stick at the trough {lo}: {events:?}"
        );
        assert!(hi - lo > 1e-3);
    }
}

#[test]
fn sticks_only_at_the_trough_at_7hz() {
    for (events, lo, hi) in steady_periods(0.015, 7.0, 3.0, 7) {
        assert!(
            sticks_at(&events, SlidingDirection::Down, lo),
            "no stick at the trough {lo}: {events:?}"
        );
        assert!(
            !events
                .iter()
                .any(|e| e.from == Mode::Slide(SlidingDirection::Up) && e.to == Mode::Stick),
            "stick at a peak: {events:?}"
        );
        // The peak is a direct reversal.
        assert!(events
            .iter()
            .any(|e| e.from == Mode::Slide(SlidingDirection::Up)
                && e.to == Mode::Slide(SlidingDirection::Down)
                && (e.bolster_displacement - hi).abs() < 1e-12));
    }
}

#[test]
fn no_stick_at_7hz_40mm_in_steady_state() {
    for (events, lo, hi) in steady_periods(0.040, 7.0, 3.0, 7) {
        assert!(
            !events.iter().any(|e| e.to == Mode::Stick),
            "stick: {events:?}"
        );
        assert_eq!(events.len(), 2, "{events:?}");
        assert!(hi - lo > 0.02);
    }
}

#[test]
/// The count is an independent reference: tests/python/test_events.py
/// (`test_every_event_of_10_s_at_7hz_is_the_independent_chain`) integrates this case piece
/// by piece in closed form (fwtools.PiecewiseExact, written from docs/model.md, not from this
/// code), and its 339 events equal the FMU's one by one (kinds, modes, times to 5e-14 s).
fn the_339_events_of_10s_at_7hz_are_ordered_and_alternate() {
    let mut sim = simulator(Parameters::default(), 0.015, 7.0);
    let initially_stuck = u64::from(sim.state().mode == Mode::Stick);
    let events = advance(&mut sim, 10.0);
    eprintln!("7 Hz, 15 mm, 10 s: {} events", events.len());
    assert_eq!(events.len() as u64, sim.state().event_count);
    assert_eq!(events.len(), 339, "the independent chain has 339 events");
    // Events are strictly ordered in time, and stick/slide alternate consistently.
    for w in events.windows(2) {
        assert!(w[1].time > w[0].time, "{:?}", w);
        assert_eq!(w[0].to, w[1].from);
    }
    let sticks = events.iter().filter(|e| e.to == Mode::Stick).count() as u64;
    assert_eq!(sim.state().stick_count, sticks + initially_stuck);
}

// ---------------------------------------------------------------------------------------------
// the paper's RK4

/// The largest |ΔY_b| between the paper's RK4 and the exact solver at the 1 ms points of 1 s
/// (15 mm, `frequency`), the RK4 advanced on a grid of `h` (< 0.001/ω0: its step is then h).
fn rk4_error(frequency: f64, h: f64) -> f64 {
    let p = Parameters::default();
    let rk4_options = SolverOptions {
        method: Method::PaperRk4,
        ..SolverOptions::default()
    };
    let per_ms = (1e-3 / h).round() as usize;
    let mut exact = simulator(p, 0.015, frequency);
    let mut rk4 = Simulator::new(p, harmonic(0.015, frequency), rk4_options, 0.0, 0.0).unwrap();
    let mut max_diff = 0.0f64;
    for i in 1..=1000 * per_ms {
        let t = i as f64 * h;
        advance(&mut rk4, t);
        if i % per_ms == 0 {
            advance(&mut exact, t);
            let d = exact.state().bolster_displacement - rk4.state().bolster_displacement;
            max_diff = max_diff.max(d.abs());
        }
    }
    max_diff
}

#[test]
/// The paper's RK4 (`solver_method = 1`) sets the velocity to 0 at the end of the step in
/// which it changes sign (docs/numerics.md §8). Its step is the largest that divides the span
/// between two `advance_to` targets into pieces of at most 0.001/ω0 = 1.17e-5 s, so on grids
/// finer than that its step is the grid step h = 8, 4, 2, 1 µs. Between events it is fourth
/// order ((ωh)^4 ~ 1e-12, negligible), so the error is made at the events:
/// - a velocity zero where the slide reverses restarts the new slide up to h late from rest,
///   while the true motion already has a velocity a·h: first order (7 Hz, 12 Hz);
/// - where every velocity zero ends in a stick (5 Hz, sticks at peaks and troughs), the
///   position frozen at the step end is off by (a h)·h/2 only, and a stick ends at a step
///   start up to h late but from rest with zero acceleration: second order.
///
/// Measured (commit cfd4a0d, 2026-12-16), fitted orders over h = 8…1 µs: 0.968 (7 Hz,
/// 1.3e-6 … 1.7e-7 m), 0.997 (12 Hz, 8.2e-5 … 9.9e-6 m), 2.027 (5 Hz, 1.9e-10 … 3.0e-12 m).
fn paper_rk4_converges_with_order_one_at_reversals_and_two_at_sticks() {
    let steps: [f64; 4] = [8e-6, 4e-6, 2e-6, 1e-6];
    for (frequency, order) in [(7.0, 1.0), (12.0, 1.0), (5.0, 2.0)] {
        let errors: Vec<f64> = steps.iter().map(|&h| rk4_error(frequency, h)).collect();
        // Least-squares slope of ln(error) against ln(h).
        let x: Vec<f64> = steps.iter().map(|h| h.ln()).collect();
        let y: Vec<f64> = errors.iter().map(|e| e.ln()).collect();
        let (mx, my) = (x.iter().sum::<f64>() / 4.0, y.iter().sum::<f64>() / 4.0);
        let slope = x
            .iter()
            .zip(&y)
            .map(|(a, b)| (a - mx) * (b - my))
            .sum::<f64>()
            / x.iter().map(|a| (a - mx).powi(2)).sum::<f64>();
        let shown: Vec<String> = errors.iter().map(|e| format!("{e:.3e}")).collect();
        eprintln!(
            "RK4 vs exact, {frequency} Hz, 1 s, h = 8, 4, 2, 1 µs: max |ΔY_b| = {shown:?} m, \
             fitted order {slope:.3}"
        );
        assert!(
            (slope - order).abs() < 0.25,
            "{frequency} Hz: fitted order {slope:.3}, expected {order}: {shown:?}"
        );
        assert!(
            errors[3] > 1e-13,
            "{frequency} Hz: {shown:?} is rounding, not RK4 error"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// harmonic balance (eqs 18a, 18b)

#[test]
fn harmonic_balance_satisfies_the_galerkin_equations() {
    let p = Parameters::default();
    let c = Coefficients::for_parameters(&p).unwrap();
    let w02 = p.bolster_spring_stiffness / p.bolster_mass;
    let (fp, hp, lp) = (c.up.f / w02, c.up.h / p.gravity, c.up.l);
    let (fm, hm, lm) = (c.down.f / w02, c.down.h / p.gravity, c.down.l);
    let mut solved = 0;
    for &a_m in &[0.015, 0.04] {
        for &freq in &[3.0, 5.0, 7.0, 10.0, 14.0, 20.0] {
            let a = a_m * w02 / p.gravity;
            let psi = 2.0 * PI * freq / w02.sqrt();
            let Some(hb) = HarmonicBalance::solve(&p, &c, a, psi) else {
                continue;
            };
            solved += 1;
            let (y, th) = (hb.amplitude, hb.phase);
            assert!(y >= 0.0);
            // Y (f+ + f- - 2ψ²) = a ψ² (l+ + l-) cos θ
            let r1 = y * (fp + fm - 2.0 * psi * psi) - a * psi * psi * (lp + lm) * th.cos();
            // a ψ² π (l+ + l-) sin θ = -4 (l+ - l- + h+ - h-)
            let r2 = a * psi * psi * PI * (lp + lm) * th.sin() + 4.0 * (lp - lm + hp - hm);
            let scale = a * psi * psi * (lp + lm) * PI;
            assert!(
                r1.abs() < 1e-12 * scale && r2.abs() < 1e-12 * scale,
                "{a_m} m {freq} Hz: {r1:e} {r2:e}"
            );
            assert_close(
                "amplitude_m",
                hb.amplitude_m,
                y * p.gravity / w02,
                1e-14,
                hb.amplitude_m,
            );
        }
    }
    assert!(solved >= 6, "{solved}");
}
