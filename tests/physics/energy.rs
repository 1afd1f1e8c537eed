//! Physics tests, the energy balance: 2ΔE = 2W - E_f at every grid point (5 and 7 Hz, through
//! a contact loss, random parameter sets), and the simulator's friction-energy quadrature in
//! communication steps of any size against the independent quadrature.
//!
//! Every check compares against a reference computed independently in this file (or in `common`):
//! the mechanical energy of the half model, the work of the side frame and the friction power by
//! Gauss–Legendre quadrature — never against numbers printed by the code.

use crate::common::sim::{advance, base_motion, simulator};
use crate::common::{assert_close, gamma_ratio, gauss_legendre, mechanical_energy, parameter_sets};
use friction_wedge::model::{Coefficients, Parameters};
use friction_wedge::solver::Simulator;
use proptest::prelude::*;

struct EnergyRun {
    /// Largest |2ΔE - (2W - E_f)| over the grid points [J].
    max_mismatch: f64,
    friction_energy: f64,
    own_friction_energy: f64,
    events: usize,
}

/// Integrates the work of the side frame on the half model and checks the energy balance at
/// every grid point.
fn energy_balance(p: Parameters, amplitude: f64, frequency: f64, t_end: f64) -> EnergyRun {
    let mut sim = simulator(p, amplitude, frequency);
    let gam = gamma_ratio(&p);
    let (sg, cg) = p.side_frame_angle.sin_cos();
    let ca = p.wedge_angle.cos();
    let gl = gauss_legendre(8);
    let energy = |sim: &Simulator| {
        let o = sim.outputs();
        let (ys, vs, _) = base_motion(amplitude, frequency, o.time);
        mechanical_energy(&p, o.bolster_displacement, o.bolster_velocity, ys, vs)
    };
    let e0 = energy(&sim);
    // Power of the side frame on the half model, and friction power of the whole suspension,
    // at the simulator's current time; checks the vertical frame force three ways.
    let powers = |sim: &Simulator| {
        let o = sim.outputs();
        let (_, vs, as_) = base_motion(amplitude, frequency, o.time);
        let y = o.bolster_displacement;
        let f = o.forces;
        // Up-positive vertical force of the side frame on the half model: the two springs
        // (their lower ends) and the column contact on the wedge.
        let v_contact = -p.wedge_spring_stiffness * (gam * y + p.wedge_spring_offset)
            - 0.5 * p.bolster_spring_stiffness * (y + p.bolster_spring_offset)
            - f.normal_side_frame * sg
            + f.friction_side_frame * cg;
        // The same from the momentum balance of wedge + half bolster (F_ext = 0).
        let a = o.bolster_acceleration;
        let v_momentum = p.wedge_mass * (gam * a + as_ + p.gravity)
            + 0.5 * p.bolster_mass * (a + as_ + p.gravity);
        let scale = 30.0 + v_momentum.abs();
        assert_close(
            "frame force: contact vs momentum",
            v_contact,
            v_momentum,
            1e-12,
            scale,
        );
        // force_on_side_frame is the whole suspension's force on the frame, + down: 2 × the
        // up-positive force of the frame on the half model.
        assert_close(
            "force_on_side_frame",
            o.force_on_side_frame,
            2.0 * v_contact,
            1e-12,
            scale,
        );
        if o.sticking {
            assert_eq!(o.bolster_velocity, 0.0);
        }
        let v = o.bolster_velocity;
        let friction = -2.0
            * (f.friction_side_frame * gam * v / cg + f.friction_bolster * (gam - 1.0) * v / ca);
        (v_contact * vs, friction)
    };
    let dt = 2e-3;
    let n = (t_end / dt).round() as usize;
    let (mut work, mut dissipated) = (0.0, 0.0);
    let mut max_mismatch = 0.0f64;
    let mut events = 0;
    for i in 0..n {
        let (a, b) = (i as f64 * dt, (i + 1) as f64 * dt);
        // Find the events in (a, b] on a copy, to place the quadrature breakpoints.
        let mut probe = sim.clone();
        let mut cuts = vec![a];
        for e in advance(&mut probe, b) {
            if e.time > *cuts.last().unwrap() + 1e-12 && e.time < b - 1e-12 {
                cuts.push(e.time);
            }
        }
        cuts.push(b);
        for w in cuts.windows(2) {
            let (c, d) = (w[0], w[1]);
            let half = 0.5 * (d - c);
            for &(x, wt) in &gl {
                let t = c + half * (1.0 + x);
                events += advance(&mut sim, t).len();
                let (pw, pf) = powers(&sim);
                work += half * wt * pw;
                dissipated += half * wt * pf;
            }
            events += advance(&mut sim, d).len();
        }
        let fe = sim.statistics().friction_energy;
        let lhs = 2.0 * (energy(&sim) - e0);
        let rhs = 2.0 * work - fe;
        // 1e-9 of the friction energy, plus rounding of the energy terms (frictionless sets).
        let rounding = 1e-12 * (lhs.abs() + (2.0 * work).abs()) + 1e-14;
        assert!(
            (lhs - rhs).abs() <= 1e-9 * fe.abs() + rounding,
            "t = {b}: 2ΔE = {lhs:e}, 2W - E_f = {rhs:e}, E_f = {fe:e}, diff {:e}",
            lhs - rhs
        );
        assert!(
            (dissipated - fe).abs() <= 1e-9 * fe.abs() + rounding,
            "t = {b}: friction energy {fe:e} vs own quadrature {dissipated:e}"
        );
        max_mismatch = max_mismatch.max((lhs - rhs).abs());
    }
    // The same interval in one call: the simulator's own quadrature over whole slides gives
    // the same friction energy as the finely cut run checked above.
    let mut whole = simulator(p, amplitude, frequency);
    advance(&mut whole, t_end);
    let fe = sim.statistics().friction_energy;
    // Cutting the run at event times and quadrature nodes adds no events (a version before
    // commit 0ed991e reported 42 instead of 40 events at 5 Hz here).
    assert_eq!(sim.state().event_count, events as u64);
    assert_eq!(
        whole.state().event_count,
        events as u64,
        "events: cut run vs one call"
    );
    assert!(
        (whole.statistics().friction_energy - fe).abs() <= 1e-9 * fe.abs() + 1e-14,
        "one call: friction energy {} vs {fe}",
        whole.statistics().friction_energy
    );
    EnergyRun {
        max_mismatch,
        friction_energy: sim.statistics().friction_energy,
        own_friction_energy: dissipated,
        events,
    }
}

#[test]
fn energy_balance_5hz_and_7hz() {
    for frequency in [5.0, 7.0] {
        let run = energy_balance(Parameters::default(), 0.015, frequency, 2.0);
        eprintln!(
            "{frequency} Hz: {} events, friction energy {} J, own {} J, max |mismatch| {:e} J",
            run.events, run.friction_energy, run.own_friction_energy, run.max_mismatch
        );
        assert!(
            run.events > 20,
            "{frequency} Hz: only {} events",
            run.events
        );
        assert!(
            run.friction_energy > 0.1,
            "{frequency} Hz: {}",
            run.friction_energy
        );
        assert!(run.max_mismatch < 1e-9 * run.friction_energy);
        assert!((run.own_friction_energy - run.friction_energy).abs() < 1e-9 * run.friction_energy);
    }
}

#[test]
fn energy_balance_holds_through_contact_loss_at_40mm() {
    // The bilateral model stays energy-consistent with tensile normal forces: the balance holds
    // with the (then signed) friction energy.
    let run = energy_balance(Parameters::default(), 0.040, 7.0, 1.0);
    eprintln!(
        "40 mm 7 Hz: {} events, friction energy {} J, max |mismatch| {:e} J",
        run.events, run.friction_energy, run.max_mismatch
    );
    assert!(run.max_mismatch < 1e-9 * run.friction_energy);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, max_global_rejects: 100_000, failure_persistence: None, .. ProptestConfig::default() })]

    /// The energy balance on random parameter sets and excitations (γ < 0 included).
    #[test]
    fn energy_balance_random_parameter_sets(
        p in parameter_sets(),
        amplitude in 0.002f64..0.03,
        frequency in 2.0f64..15.0,
    ) {
        prop_assume!(Coefficients::for_parameters(&p).is_ok());
        // energy_balance asserts the balance at every grid point.
        let run = energy_balance(p, amplitude, frequency, 0.5);
        prop_assert!(run.max_mismatch.is_finite());
    }
}

// ---------------------------------------------------------------------------------------------
// friction-energy quadrature in communication steps

/// The friction energy after advancing in steps of `step` against the independent quadrature
/// of `energy_balance` (Gauss–Legendre 8 on ≤ 2 ms pieces cut at every event, ~1e-15).
fn stepped_friction_energy_error(
    p: Parameters,
    amplitude: f64,
    frequency: f64,
    step: f64,
    t_end: f64,
) -> f64 {
    let own = energy_balance(p, amplitude, frequency, t_end).own_friction_energy;
    let mut sim = simulator(p, amplitude, frequency);
    let mut t = 0.0;
    while t < t_end {
        t = (t + step).min(t_end);
        advance(&mut sim, t);
    }
    (sim.statistics().friction_energy - own) / own
}

#[test]
fn friction_energy_quadrature_in_1ms_and_10ms_steps() {
    for frequency in [5.0, 7.0] {
        for step in [1e-3, 1e-2, 2.0] {
            let rel =
                stepped_friction_energy_error(Parameters::default(), 0.015, frequency, step, 2.0);
            assert!(
                rel.abs() < 2e-14,
                "{frequency} Hz, steps of {step} s: relative error {rel:e}"
            );
        }
    }
}

#[test]
fn friction_energy_quadrature_is_accurate_for_any_step() {
    for (frequency, step) in [(5.0, 4e-3), (7.0, 3.5e-3), (7.0, 3.3e-3)] {
        let rel = stepped_friction_energy_error(Parameters::default(), 0.015, frequency, step, 2.0);
        assert!(
            rel.abs() < 2e-14,
            "{frequency} Hz, steps of {step} s: relative error {rel:e}"
        );
    }
    let p = Parameters {
        wedge_mass: 0.14604626373938379,
        bolster_mass: 0.2206651558792496,
        wedge_spring_stiffness: 6254.337019443943,
        bolster_spring_stiffness: 3383.380394152633,
        wedge_angle: 0.7731141229764055,
        side_frame_angle: 0.007677864140455899,
        friction_coefficient_wedge_side_frame: 0.22424284472872985,
        friction_coefficient_wedge_bolster: 0.1906087121580176,
        ..Parameters::default()
    };
    let rel = stepped_friction_energy_error(p, 0.0, 1.0, 0.015988191291981726, 0.1);
    assert!(rel.abs() < 2e-14, "random set: relative error {rel:e}");
}
