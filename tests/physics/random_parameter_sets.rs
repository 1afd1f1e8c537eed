//! Physics tests, random parameter sets: runs are clean (no panic, finite outputs, consistent
//! events and counts, the friction energy monotone while the contacts are compressive); the
//! friction energy decreases only while contact is lost.
//!
//! Every check compares against a reference computed independently in this file (or in `common`):
//! the invariants of the model (zero velocity while stuck, monotone friction energy with
//! compressive contacts) — never against numbers printed by the code.

use crate::common::parameter_sets;
use crate::common::sim::{advance, harmonic, simulator};
use friction_wedge::model::{Coefficients, Parameters};
use friction_wedge::solver::{Advance, Event, Simulator, SolverOptions};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, max_global_rejects: 100_000, failure_persistence: None, .. ProptestConfig::default() })]

    /// No panic, finite outputs, zero velocity while stuck, consistent event counts; the
    /// friction energy never decreases while both contacts are compressive (the run stops at
    /// the exact time of a contact loss, then goes on with the monotonicity check off — see
    /// `friction_energy_never_decreases_even_after_contact_loss`).
    #[test]
    fn random_parameter_sets_run_cleanly(
        p in parameter_sets(),
        amplitude in 0.0f64..0.030,
        frequency in 1.0f64..15.0,
    ) {
        prop_assume!(Coefficients::for_parameters(&p).is_ok());
        let options = SolverOptions { stop_at_contact_loss: true, ..SolverOptions::default() };
        let mut sim = Simulator::new(p, harmonic(amplitude, frequency), options, 0.0, 0.0).unwrap();
        let mut last_energy = 0.0;
        let mut last_count = 0;
        let mut contact_ok = true;
        for i in 1..=500 {
            let t = i as f64 * 2e-3;
            let mut events = Vec::new();
            loop {
                let r = sim.advance_to(t, &mut |e: &Event| events.push(*e));
                match r {
                    Ok(Advance::Completed) => break,
                    Ok(Advance::ContactLost { time }) => {
                        prop_assert_eq!(sim.state().time, time);
                        prop_assert!(time <= t);
                        prop_assert!(sim.outputs().friction_energy >= last_energy);
                        contact_ok = false;
                        sim.set_options(SolverOptions::default());
                    }
                    Err(e) => prop_assert!(false, "advance_to({t}) failed: {e:?}"),
                }
            }
            let o = sim.outputs();
            let values = [
                o.time, o.bolster_displacement, o.bolster_velocity, o.bolster_acceleration,
                o.wedge_vertical_displacement, o.wedge_horizontal_displacement,
                o.forces.normal_side_frame, o.forces.friction_side_frame,
                o.forces.normal_bolster, o.forces.friction_bolster, o.force_on_side_frame,
                o.friction_energy, o.excitation_displacement, o.excitation_velocity,
                o.excitation_acceleration, o.isolation_rate, o.isolation_rate_with_offset,
            ];
            prop_assert!(values.iter().all(|v| v.is_finite()), "non-finite output {o:?}");
            prop_assert_eq!(o.time, t);
            if o.sticking {
                prop_assert_eq!(o.bolster_velocity, 0.0);
                prop_assert_eq!(o.bolster_acceleration, 0.0);
                prop_assert_eq!(o.sliding_direction, 0);
            } else {
                prop_assert!(f64::from(o.sliding_direction) * o.bolster_velocity >= 0.0, "{o:?}");
            }
            if contact_ok {
                prop_assert!(
                    o.friction_energy >= last_energy,
                    "friction energy {} < {} at t = {t}", o.friction_energy, last_energy
                );
            }
            last_energy = o.friction_energy;
            prop_assert_eq!(sim.state().event_count, last_count + events.len() as u64);
            last_count = sim.state().event_count;
            for e in &events {
                prop_assert!(e.time.is_finite() && e.bolster_displacement.is_finite());
                prop_assert!(e.time <= t && e.time >= t - 2e-3);
            }
        }
    }
}

#[test]
/// Documented: with a tensile normal force (contact lost) the bilateral model's friction may
/// do positive work and `friction_energy`, the work of the model's friction forces, may then
/// decrease — but only then.
fn friction_energy_decreases_only_while_contact_is_lost() {
    for (amplitude, frequency) in [(0.040, 7.0), (0.015, 10.0)] {
        let mut sim = simulator(Parameters::default(), amplitude, frequency);
        let mut last = 0.0;
        let mut lost_before = false;
        for i in 1..=4000 {
            let t = i as f64 * 5e-4;
            advance(&mut sim, t);
            let o = sim.outputs();
            assert!(
                o.friction_energy >= last || o.contact_lost || lost_before,
                "{amplitude} m, {frequency} Hz, t = {t}: friction energy {} < {last} \
                 (contact lost: {}, N_s = {}, N_b = {})",
                o.friction_energy,
                o.contact_lost,
                o.forces.normal_side_frame,
                o.forces.normal_bolster
            );
            last = o.friction_energy;
            lost_before = o.contact_lost;
        }
    }
}
