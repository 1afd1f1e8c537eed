//! Physics tests, the statics of the stuck wedge: the stuck forces satisfy the balances and the
//! Coulomb inequalities (paper's and Coulomb stick rules), the static line is the family of
//! static equilibria, every displacement of the stick band is Coulomb-admissible.
//!
//! Every check compares against a reference computed independently in this file (or in `common`):
//! the raw force balances written out by hand, the Coulomb inequalities — never against numbers
//! printed by the code.

use crate::common::sim::{advance, base_motion, harmonic, simulator};
use crate::common::{assert_close, balance_residuals, Contact, Kin};
use friction_wedge::model::{Coefficients, Loading, Parameters, StaticLine};
use friction_wedge::solver::{Simulator, SolverOptions, StickRule};

fn check_stuck_forces(
    p: &Parameters,
    y_b: f64,
    a_s: f64,
    f_ext: f64,
    f: &friction_wedge::model::ContactForces,
) {
    let k = Kin {
        y_b,
        a_b: 0.0,
        a_s,
        f_ext,
    };
    let c = Contact {
        ns: f.normal_side_frame,
        fs: f.friction_side_frame,
        nb: f.normal_bolster,
        fb: f.friction_bolster,
    };
    let res = balance_residuals(p, &k, &c);
    for (name, r) in ["wedge x", "wedge y", "half bolster y"].iter().zip(res) {
        assert!(
            r.abs() < 1e-9,
            "stuck {name} residual {r:e} N at Y_b = {y_b}, Ÿ_s = {a_s}: {f:?}"
        );
    }
    let tol = 1e-9;
    assert!(c.ns >= -tol && c.nb >= -tol, "tensile normal force {f:?}");
    assert!(
        c.fs.abs() <= p.friction_coefficient_wedge_side_frame * c.ns + tol,
        "|F_s| > μ N_s: {f:?}"
    );
    assert!(
        c.fb.abs() <= p.friction_coefficient_wedge_bolster * c.nb + tol,
        "|F_b| > μ N_b: {f:?}"
    );
}

#[test]
fn stuck_forces_satisfy_statics_and_coulomb_in_the_default_case() {
    let p = Parameters::default();
    for frequency in [7.0, 5.0, 2.0] {
        let mut sim = simulator(p, 0.015, frequency);
        let mut stuck_samples = 0;
        for i in 1..=4000 {
            let t = i as f64 * 5e-4;
            advance(&mut sim, t);
            let o = sim.outputs();
            if !o.sticking {
                continue;
            }
            stuck_samples += 1;
            let (_, _, a_s) = base_motion(0.015, frequency, t);
            check_stuck_forces(&p, o.bolster_displacement, a_s, 0.0, &o.forces);
        }
        assert!(stuck_samples > 100, "{frequency} Hz: {stuck_samples}");
    }
}

#[test]
fn stuck_forces_are_admissible_with_the_coulomb_stick_rule() {
    let p = Parameters::default();
    let options = SolverOptions {
        stick_rule: StickRule::Coulomb,
        ..SolverOptions::default()
    };
    for frequency in [7.0, 5.0] {
        let mut sim = Simulator::new(p, harmonic(0.015, frequency), options, 0.0, 0.0).unwrap();
        let mut stuck_samples = 0;
        for i in 1..=4000 {
            let t = i as f64 * 5e-4;
            advance(&mut sim, t);
            let o = sim.outputs();
            if o.sticking {
                stuck_samples += 1;
                let (_, _, a_s) = base_motion(0.015, frequency, t);
                check_stuck_forces(&p, o.bolster_displacement, a_s, 0.0, &o.forces);
            }
        }
        assert!(stuck_samples > 100, "{frequency} Hz: {stuck_samples}");
    }
}

#[test]
fn static_line_is_the_family_of_static_equilibria() {
    let p = Parameters::default();
    for &y_b in &[-0.0015, -0.001, -0.0008, 0.002] {
        for &a_s in &[-14.0, 0.0, 9.0] {
            for &f_ext in &[0.0, 3.0] {
                let load = Loading {
                    bolster_displacement: y_b,
                    side_frame_acceleration: a_s,
                    bolster_external_force: f_ext,
                };
                let line = StaticLine::new(&p, &load);
                // Every point of the line is a static equilibrium.
                for fb in [-3.0, -0.5, 0.0, 1.7, 4.0] {
                    let f = line.at(fb);
                    assert_eq!(f.friction_bolster, fb);
                    let k = Kin {
                        y_b,
                        a_b: 0.0,
                        a_s,
                        f_ext,
                    };
                    let c = Contact {
                        ns: f.normal_side_frame,
                        fs: f.friction_side_frame,
                        nb: f.normal_bolster,
                        fb,
                    };
                    for r in balance_residuals(&p, &k, &c) {
                        assert!(r.abs() < 1e-9, "residual {r:e} at F_b = {fb}");
                    }
                }
                // The admissible interval is exactly where the Coulomb inequalities hold.
                let (lo, hi) = line.admissible_interval();
                let ok = |fb: f64| {
                    let f = line.at(fb);
                    f.friction_side_frame.abs()
                        <= p.friction_coefficient_wedge_side_frame * f.normal_side_frame + 1e-9
                        && fb.abs()
                            <= p.friction_coefficient_wedge_bolster * f.normal_bolster + 1e-9
                };
                if lo <= hi {
                    for x in [0.0, 0.25, 0.5, 0.75, 1.0] {
                        assert!(
                            ok(lo + x * (hi - lo)),
                            "F_b = {} in [{lo}, {hi}]",
                            lo + x * (hi - lo)
                        );
                    }
                    let margin = 1e-6 * (1.0 + hi - lo);
                    assert!(
                        !ok(lo - margin) && !ok(hi + margin),
                        "interval [{lo}, {hi}] not maximal"
                    );
                    let mid = line.stuck_forces();
                    assert_close(
                        "midpoint",
                        mid.friction_bolster,
                        0.5 * (lo + hi),
                        1e-12,
                        1.0 + hi.abs(),
                    );
                    check_stuck_forces(&p, y_b, a_s, f_ext, &mid);
                }
            }
        }
    }
}

#[test]
fn band_stick_states_are_coulomb_admissible() {
    // Every displacement inside the band [y+, y-] of the paper's stick rule (at g + Ÿ_s = q)
    // admits a static force state satisfying both Coulomb inequalities.
    let p = Parameters::default();
    let c = Coefficients::for_parameters(&p).unwrap();
    for &a_s in &[-29.0, -14.8, 0.0, 14.8, 29.0] {
        let q = p.gravity + a_s;
        let y_up = -(c.up.h + c.up.l * q) / c.up.f;
        let y_down = -(c.down.h + c.down.l * q) / c.down.f;
        for i in 0..=20 {
            let y_b = y_up + (y_down - y_up) * i as f64 / 20.0;
            let load = Loading {
                bolster_displacement: y_b,
                side_frame_acceleration: a_s,
                bolster_external_force: 0.0,
            };
            let line = StaticLine::new(&p, &load);
            let (lo, hi) = line.admissible_interval();
            assert!(
                lo <= hi + 1e-9,
                "Ÿ_s = {a_s}, Y_b = {y_b}: empty [{lo}, {hi}]"
            );
            check_stuck_forces(&p, y_b, a_s, 0.0, &line.stuck_forces());
        }
    }
}
