//! The band rule's decision at rest when both sliding laws accelerate the bolster their own way,
//! which only a tensile normal force (contact lost) allows: the stronger acceleration wins.
//! The two candidate accelerations come from the model layer's affine laws; the decision from
//! the solver.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use friction_wedge::model::{Coefficients, Parameters, SlidingDirection};
use friction_wedge::solver::{
    Excitation, ExcitationSource, InputTrajectory, Mode, Signal, Simulator, SolverOptions,
};

/// Ÿ_b at rest at `y` under `force` by the law of `dir` (affine in [Y_b, g + Ÿ_s, F, 1]).
fn acceleration_at_rest(
    c: &Coefficients,
    p: &Parameters,
    dir: SlidingDirection,
    y: f64,
    force: f64,
) -> f64 {
    let a = c.mode(dir).acceleration;
    a[0] * y + a[1] * p.gravity + a[2] * force + a[3]
}

fn decided_mode(p: &Parameters, y: f64, force: f64) -> Mode {
    let excitation = Excitation {
        source: ExcitationSource::Inputs,
        amplitude: 0.0,
        frequency: 0.0,
    };
    let mut sim = Simulator::new(*p, excitation, SolverOptions::default(), y, 0.0).unwrap();
    sim.set_inputs(InputTrajectory {
        bolster_external_force: Signal::constant(force),
        ..InputTrajectory::default()
    });
    sim.start_at(0.0).unwrap();
    sim.state().mode
}

#[test]
fn at_contact_loss_both_laws_admissible_the_stronger_acceleration_wins() {
    let p = Parameters::default();
    let c = Coefficients::for_parameters(&p).unwrap();
    let mut seen = [false; 2];
    // Scan the initial displacement [m] and the external force [N, + up]: both laws admissible
    // at rest needs the bolster high up and pushed up hard (the normal forces then pull).
    for y in [0.005, 0.01, 0.02] {
        for k in 0..=8000 {
            let force = f64::from(k) * 0.05;
            let up = acceleration_at_rest(&c, &p, SlidingDirection::Up, y, force);
            let down = acceleration_at_rest(&c, &p, SlidingDirection::Down, y, force);
            if !(up > 1e-9 && down < -1e-9) || (up.abs() - down.abs()).abs() < 1e-9 {
                continue;
            }
            let expected = if up.abs() > down.abs() {
                SlidingDirection::Up
            } else {
                SlidingDirection::Down
            };
            seen[usize::from(expected == SlidingDirection::Up)] = true;
            assert_eq!(
                decided_mode(&p, y, force),
                Mode::Slide(expected),
                "Y_b = {y} m, F = {force} N: up law {up} m/s2, down law {down} m/s2"
            );
        }
    }
    assert!(
        seen[0] && seen[1],
        "the scan must reach both outcomes of the tie-break (seen down, up: {seen:?})"
    );
}
