//! Physics tests, step independence: many communication steps vs one call (1 ms steps, random
//! steps on random parameter sets).
//!
//! Every check compares against a reference computed independently in this file (or in `common`):
//! the same run in one call — never against numbers printed by the code.

use crate::common::parameter_sets;
use crate::common::sim::{advance, harmonic, simulator};
use friction_wedge::model::{Coefficients, Parameters};
use friction_wedge::solver::{Advance, Event, Simulator, SolverOptions};
use proptest::prelude::*;

#[test]
fn step_independence_1ms_vs_one_call() {
    for frequency in [5.0, 7.0] {
        let mut one = simulator(Parameters::default(), 0.015, frequency);
        let ev_one = advance(&mut one, 2.0);
        let mut stepped = simulator(Parameters::default(), 0.015, frequency);
        let mut ev_stepped = Vec::new();
        for i in 1..=2000 {
            ev_stepped.extend(advance(&mut stepped, i as f64 * 1e-3));
        }
        let (a, b) = (one.state(), stepped.state());
        assert_eq!(a.time, b.time);
        assert_eq!(a.mode, b.mode);
        assert_eq!(a.event_count, b.event_count);
        assert_eq!(a.stick_count, b.stick_count);
        assert_eq!(ev_one.len(), ev_stepped.len());
        // Each event is located to ROOT_TOLERANCE = 1e-14 s from wherever its search started,
        // so two runs may differ by twice that. Measured (commit cfd4a0d, 2026-12-16,
        // 5 Hz / 7 Hz): event times 0 / 2.2e-16 s, event Y_b 0 / 8.7e-19 m, final Y_b 0 /
        // 1.0e-17 m, v 0 / 4.3e-16 m/s, friction energy 6.1e-16 / 1.3e-15 J.
        for (x, y) in ev_one.iter().zip(&ev_stepped) {
            assert_eq!((x.from, x.to, x.kind), (y.from, y.to, y.kind));
            assert!((x.time - y.time).abs() <= 2e-14, "{x:?} vs {y:?}");
            assert!((x.bolster_displacement - y.bolster_displacement).abs() <= 1e-15);
        }
        let dy = (a.bolster_displacement - b.bolster_displacement).abs();
        let dv = (a.bolster_velocity - b.bolster_velocity).abs();
        let de = (a.friction_energy - b.friction_energy).abs();
        assert!(dy <= 1e-15, "{frequency} Hz: |ΔY_b| = {dy:e} m");
        assert!(dv <= 1e-13, "{frequency} Hz: |Δv| = {dv:e} m/s");
        assert!(de <= 5e-14, "{frequency} Hz: |ΔE_f| = {de:e} J");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, max_global_rejects: 100_000, failure_persistence: None, .. ProptestConfig::default() })]

    /// Random communication steps vs one call on random parameter sets.
    #[test]
    fn step_independence_random_parameter_sets(
        p in parameter_sets(),
        amplitude in 0.0f64..0.03,
        frequency in 1.0f64..15.0,
        step in 3e-4f64..2e-2,
    ) {
        prop_assume!(Coefficients::for_parameters(&p).is_ok());
        // The friction energy is compared to 1e-11 only: the simulator's quadrature is good to
        // ~1e-12 for some step sizes (see `friction_energy_quadrature_is_accurate_for_any_step`).
        // After a contact loss it is no longer monotone (tensile normal forces) and can cancel:
        // looser still then.
        let stop = SolverOptions { stop_at_contact_loss: true, ..SolverOptions::default() };
        let mut probe = Simulator::new(p, harmonic(amplitude, frequency), stop, 0.0, 0.0).unwrap();
        let lost = matches!(probe.advance_to(1.0, &mut |_: &Event| {}), Ok(Advance::ContactLost { .. }));
        // (relative, absolute [J]): with contact loss the net energy can cancel to ~0.
        let (energy_rel, energy_abs) = if lost { (1e-8, 1e-10) } else { (1e-11, 1e-14) };
        let mut one = simulator(p, amplitude, frequency);
        let ev_one = advance(&mut one, 1.0);
        let mut stepped = simulator(p, amplitude, frequency);
        let mut ev_stepped = Vec::new();
        let mut t = 0.0;
        while t < 1.0 {
            t = (t + step).min(1.0);
            ev_stepped.extend(advance(&mut stepped, t));
        }
        let (a, b) = (one.state(), stepped.state());
        prop_assert_eq!(a.mode, b.mode);
        prop_assert_eq!(ev_one.len(), ev_stepped.len());
        for (x, y) in ev_one.iter().zip(&ev_stepped) {
            prop_assert_eq!((x.from, x.to), (y.from, y.to));
            prop_assert!((x.time - y.time).abs() < 1e-12, "{:?} vs {:?}", x, y);
        }
        let scale = 1e-2f64.max(a.bolster_displacement.abs());
        prop_assert!((a.bolster_displacement - b.bolster_displacement).abs() <= 1e-12 * scale);
        prop_assert!((a.bolster_velocity - b.bolster_velocity).abs() <= 1e-12 * scale * 100.0);
        prop_assert!(
            (a.friction_energy - b.friction_energy).abs() <= energy_rel * a.friction_energy.abs() + energy_abs,
            "friction energy {} vs {} (contact lost: {})", a.friction_energy, b.friction_energy, lost
        );
    }
}
