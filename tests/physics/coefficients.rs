//! Physics tests, the force balance and its closed form: the coefficients of the two sliding
//! laws (nalgebra solution vs closed form vs the hand-written balances, Table 1 vs the
//! published values, random parameter sets), the friction pattern, parameter validation.
//!
//! Every check compares against a reference computed independently in this file (or in `common`):
//! the closed form, the raw force balances written out by hand, values published in the paper —
//! never against numbers printed by the code.

use std::f64::consts::FRAC_PI_2;

use crate::common::sim::pattern_for;
use crate::common::{
    assert_close, balance_residuals, force_scale, gamma_ratio, parameter_sets, sliding_signs,
    Contact, Kin,
};
use friction_wedge::model::{
    ClosedForm, Coefficients, FrictionPattern, ModeCoefficients, ModelError, Parameters,
    SlidingDirection,
};
use friction_wedge::solver::{Excitation, Simulator, SolverOptions};
use proptest::prelude::*;

/// The contact forces of a sliding law at a loading, with Coulomb friction opposing the actual
/// sliding (signs derived here from the kinematics, not from the code's pattern).
fn sliding_contact(p: &Parameters, m: &ModeCoefficients, k: &Kin) -> (f64, Contact) {
    let q = p.gravity + k.a_s;
    let ev = |law: &[f64; 4]| law[0] * k.y_b + law[1] * q + law[2] * k.f_ext + law[3];
    let (s_side, s_bolster) = sliding_signs(p, m.direction.sign());
    let ns = ev(&m.normal_side_frame);
    let nb = ev(&m.normal_bolster);
    (
        ev(&m.acceleration),
        Contact {
            ns,
            fs: -p.friction_coefficient_wedge_side_frame * ns * s_side,
            nb,
            fb: -p.friction_coefficient_wedge_bolster * nb * s_bolster,
        },
    )
}

/// Checks the nalgebra solution against the closed form and the hand-written balances.
fn check_coefficients(p: &Parameters, c: &Coefficients) {
    let gam = gamma_ratio(p);
    for m in [&c.up, &c.down] {
        let dir = m.direction;
        let pat = pattern_for(p, dir);
        assert_eq!(m.pattern, pat, "{dir:?}: friction pattern");
        let cf = ClosedForm::new(p, pat);
        // Scales for the relative comparisons (sums of magnitudes of the terms, so that a
        // coefficient that cancels to nearly zero is compared at the size of its terms).
        let r = cf.r_alpha_gamma.abs();
        let m_scale = p.bolster_mass + 2.0 * r * gam * p.wedge_mass * (1.0 + cf.r_ws.abs());
        let meff = cf.effective_mass;
        let f_scale =
            (p.bolster_spring_stiffness + 2.0 * r * p.wedge_spring_stiffness * gam) / meff.abs();
        let h_scale = (p.bolster_spring_stiffness * p.bolster_spring_offset.abs()
            + 2.0 * r * p.wedge_spring_stiffness * p.wedge_spring_offset.abs())
            / meff.abs();
        let l_scale = (p.bolster_mass + 2.0 * r * p.wedge_mass) / meff.abs();
        // Near self-locking (R_wb → 0+, m_eff → ∞) both formulations lose digits to the
        // cancellation in R_wb = R_ws (cos α - λ_b μ_wb sin α) + sin α + λ_b μ_wb cos α (and in
        // the numerator of R_ws): widen the tolerance by that condition number.
        let (sa, ca) = p.wedge_angle.sin_cos();
        let (sg, cg) = p.side_frame_angle.sin_cos();
        let ms = pat.side_frame_sliding_sign * p.friction_coefficient_wedge_side_frame;
        let mub = pat.bolster_sliding_sign * p.friction_coefficient_wedge_bolster;
        let cond_ws = 1.0 + (sg.abs() + (ms * cg).abs()) / (sg + ms * cg).abs().max(1e-300);
        let cond = (cf.r_ws.abs() * (ca - mub * sa).abs() * cond_ws + (sa + mub * ca).abs())
            / cf.normal_denominator.abs();
        let tol = 1e-12 * cond.max(1.0);
        assert_close(
            &format!("{dir:?} f"),
            m.f,
            cf.f,
            tol,
            f_scale * m_scale / meff,
        );
        assert_close(
            &format!("{dir:?} h"),
            m.h,
            cf.h,
            tol,
            h_scale * m_scale / meff,
        );
        assert_close(
            &format!("{dir:?} l"),
            m.l,
            cf.l,
            tol,
            l_scale * m_scale / meff,
        );
        // e = 1/m_eff from the LU solve against the closed-form effective mass.
        assert_close(&format!("{dir:?} 1/e"), 1.0 / m.e, meff, tol, m_scale);
        assert_close(
            &format!("{dir:?} m_eff"),
            m.effective_mass,
            meff,
            tol,
            m_scale,
        );
        // The affine acceleration law is -f Y - l q + e F - h.
        assert_eq!(m.acceleration[0], -m.f);
        assert_eq!(m.acceleration[1], -m.l);
        assert_eq!(m.acceleration[2], m.e);
        assert_eq!(m.acceleration[3], -m.h);

        // Plug (Ÿ_b, N_s, N_b) back into the raw balances at several loadings.
        for &y_b in &[-0.02, -0.003, 0.0, 0.011] {
            for &a_s in &[-25.0, 0.0, 14.0] {
                for &f_ext in &[-7.0, 0.0, 12.5] {
                    let mut k = Kin {
                        y_b,
                        a_b: 0.0,
                        a_s,
                        f_ext,
                    };
                    let (a_b, contact) = sliding_contact(p, m, &k);
                    k.a_b = a_b;
                    let res = balance_residuals(p, &k, &contact);
                    let scale = force_scale(p, &k, &contact);
                    for (name, r) in ["wedge x", "wedge y", "half bolster y"].iter().zip(res) {
                        assert!(
                            r.abs() < 1e-9,
                            "{dir:?} {name} residual {r:e} N (force scale {scale:e}) at {k:?}, \
                             {contact:?}"
                        );
                    }
                    // The friction power per speed: 2 (μ_ws Γ/cos γ N_s + μ_wb |Γ-1|/cos α N_b).
                    let q = p.gravity + a_s;
                    let ev = |law: &[f64; 4]| law[0] * y_b + law[1] * q + law[2] * f_ext + law[3];
                    let mine = 2.0
                        * (p.friction_coefficient_wedge_side_frame * gam.abs()
                            / p.side_frame_angle.cos()
                            * contact.ns
                            + p.friction_coefficient_wedge_bolster * (gam - 1.0).abs()
                                / p.wedge_angle.cos()
                                * contact.nb);
                    assert_close(
                        &format!("{dir:?} friction power per speed"),
                        ev(&m.friction_power_per_speed),
                        mine,
                        1e-12,
                        scale,
                    );
                }
            }
        }
    }
}

#[test]
fn coefficients_table1_closed_form_and_hand_balances() {
    let p = Parameters::default();
    let c = Coefficients::for_parameters(&p).unwrap();
    check_coefficients(&p, &c);
}

#[test]
fn coefficients_table1_match_published_values() {
    // Lyu et al. (2021): f+ = 1.1918, f- = 1.3735, h+ = 0.7561, h- = -0.5237, l+ = 1.0122,
    // l- = 1.0369 (printed with h and l swapped), nondimensional: f/ω0², h/g, l.
    let p = Parameters::default();
    let c = Coefficients::for_parameters(&p).unwrap();
    let (fp, hp, lp) = c.up.nondimensional(&p);
    let (fm, hm, lm) = c.down.nondimensional(&p);
    for (name, got, published) in [
        ("f+", fp, 1.1918),
        ("f-", fm, 1.3735),
        ("h+", hp, 0.7561),
        ("h-", hm, -0.5237),
        ("l+", lp, 1.0122),
        ("l-", lm, 1.0369),
    ] {
        assert!(
            (got - published).abs() <= 0.5e-4,
            "{name} = {got:.6}, published {published}"
        );
    }
    // The nondimensionalisation itself: f/ω0² with ω0² = K_b/M_b, h/g.
    let w02 = p.bolster_spring_stiffness / p.bolster_mass;
    assert_close("f+/ω0²", fp, c.up.f / w02, 1e-15, fp);
    assert_close("h-/g", hm, c.down.h / p.gravity, 1e-15, hm.abs());
    // Friction opposes the motion, so the up law has the lower equilibrium:
    // y0+ = -(h+ + l+ g)/f+ < y0- = -(h- + l- g)/f-, and the stick band between them is open.
    let y_up = -(c.up.h + c.up.l * p.gravity) / c.up.f;
    let y_down = -(c.down.h + c.down.l * p.gravity) / c.down.f;
    assert!(y_up < y_down, "band [{y_up}, {y_down}] is empty");
}

#[test]
fn friction_pattern_follows_the_kinematics_and_reverses_for_negative_gamma() {
    for gamma_deg in [-4.0, -2.0, -0.5, 0.5, 4.0, 10.0] {
        let p = Parameters {
            side_frame_angle: f64::to_radians(gamma_deg),
            ..Parameters::default()
        };
        let gam = gamma_ratio(&p);
        assert!(
            (gam > 1.0) == (gamma_deg < 0.0),
            "Γ = {gam} at γ = {gamma_deg}°"
        );
        for dir in [SlidingDirection::Up, SlidingDirection::Down] {
            let pat = FrictionPattern::for_direction(&p, dir);
            let s = dir.sign();
            // The wedge always moves with the bolster along the column ...
            assert_eq!(pat.side_frame_sliding_sign, s, "γ = {gamma_deg}° {dir:?}");
            // ... and relative to the bolster face: Ẏ_w - Ẏ_b = (Γ - 1) Ẏ_b, opposite to the
            // bolster for γ > 0 and with it for γ < 0.
            let expected = if gamma_deg > 0.0 { -s } else { s };
            assert_eq!(
                pat.bolster_sliding_sign, expected,
                "γ = {gamma_deg}° {dir:?}"
            );
        }
        let c = Coefficients::for_parameters(&p).unwrap();
        check_coefficients(&p, &c);
    }
}

fn rejection(p: &Parameters) -> ModelError {
    match Coefficients::for_parameters(p) {
        Ok(_) => panic!("accepted invalid parameters {p:?}"),
        Err(e) => e,
    }
}

#[test]
fn validation_rejects_invalid_parameters_naming_them() {
    let d = Parameters::default();
    type Edit = fn(&mut Parameters);
    let cases: Vec<(&str, Edit)> = vec![
        ("wedge_mass", |p| p.wedge_mass = 0.0),
        ("wedge_mass", |p| p.wedge_mass = -0.17),
        ("wedge_mass", |p| p.wedge_mass = f64::NAN),
        ("bolster_mass", |p| p.bolster_mass = 0.0),
        ("bolster_mass", |p| p.bolster_mass = -1.0),
        ("bolster_mass", |p| p.bolster_mass = f64::INFINITY),
        ("wedge_spring_stiffness", |p| {
            p.wedge_spring_stiffness = f64::NAN
        }),
        ("wedge_spring_stiffness", |p| p.wedge_spring_stiffness = 0.0),
        ("bolster_spring_stiffness", |p| {
            p.bolster_spring_stiffness = -5.0
        }),
        ("wedge_spring_offset", |p| p.wedge_spring_offset = f64::NAN),
        ("bolster_spring_offset", |p| {
            p.bolster_spring_offset = f64::NEG_INFINITY
        }),
        ("gravity", |p| p.gravity = f64::NAN),
        ("wedge_angle", |p| p.wedge_angle = f64::NAN),
        ("wedge_angle", |p| p.wedge_angle = 0.0),
        ("wedge_angle", |p| p.wedge_angle = -0.3),
        ("wedge_angle", |p| p.wedge_angle = FRAC_PI_2),
        ("wedge_angle", |p| p.wedge_angle = 2.0),
        ("side_frame_angle", |p| p.side_frame_angle = 0.0),
        ("side_frame_angle", |p| p.side_frame_angle = -0.0),
        ("side_frame_angle", |p| p.side_frame_angle = f64::NAN),
        ("friction_coefficient_wedge_side_frame", |p| {
            p.friction_coefficient_wedge_side_frame = 1.0
        }),
        ("friction_coefficient_wedge_side_frame", |p| {
            p.friction_coefficient_wedge_side_frame = f64::NAN
        }),
        ("friction_coefficient_wedge_side_frame", |p| {
            p.friction_coefficient_wedge_side_frame = -0.1
        }),
        ("friction_coefficient_wedge_bolster", |p| {
            p.friction_coefficient_wedge_bolster = 1.0
        }),
        ("friction_coefficient_wedge_bolster", |p| {
            p.friction_coefficient_wedge_bolster = 3.0
        }),
        // Self-locking: the wedge–bolster face steeper than its friction angle.
        ("wedge_angle", |p| {
            p.wedge_angle = 1f64.to_radians();
            p.friction_coefficient_wedge_bolster = 0.9;
        }),
        ("wedge_angle", |p| {
            p.wedge_angle = 5f64.to_radians();
            p.friction_coefficient_wedge_bolster = 0.9;
        }),
    ];
    for (name, edit) in cases {
        let mut p = d;
        edit(&mut p);
        let e = rejection(&p);
        assert_eq!(e.name, name, "{p:?}: {e:?}");
        assert!(
            e.message.contains(name),
            "message does not name {name}: {e}"
        );
        // The simulator refuses the same set with the same error.
        let sim = Simulator::new(p, Excitation::default(), SolverOptions::default(), 0.0, 0.0);
        assert_eq!(sim.err(), Some(e));
    }
}

/// Names of the parameter fields, for "the message names the parameter".
const PARAMETER_NAMES: [&str; 11] = [
    "wedge_mass",
    "bolster_mass",
    "wedge_spring_stiffness",
    "bolster_spring_stiffness",
    "wedge_angle",
    "side_frame_angle",
    "friction_coefficient_wedge_side_frame",
    "friction_coefficient_wedge_bolster",
    "wedge_spring_offset",
    "bolster_spring_offset",
    "gravity",
];

/// Self-locking sets (both faces at μ = 0.9 with a small wedge angle; the column at γ = 60°)
/// are rejected with an error naming a parameter in its message (what the FMU logs).
#[test]
fn validation_messages_name_the_parameter_for_every_self_locking_set() {
    let mut cases = Vec::new();
    for alpha_deg in [0.5, 1.0, 2.0, 5.0, 10.0, 30.0] {
        cases.push(Parameters {
            wedge_angle: f64::to_radians(alpha_deg),
            friction_coefficient_wedge_side_frame: 0.9,
            friction_coefficient_wedge_bolster: 0.9,
            ..Parameters::default()
        });
    }
    cases.push(Parameters {
        side_frame_angle: f64::to_radians(60.0),
        friction_coefficient_wedge_side_frame: 0.9,
        ..Parameters::default()
    });
    for p in cases {
        let e = rejection(&p);
        assert!(
            PARAMETER_NAMES.contains(&e.name) && e.message.contains(e.name),
            "α = {}°, γ = {}°: {e:?}",
            p.wedge_angle.to_degrees(),
            p.side_frame_angle.to_degrees()
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, max_global_rejects: 100_000, failure_persistence: None, .. ProptestConfig::default() })]

    /// nalgebra vs closed form and the hand-written balances on random valid parameter sets.
    #[test]
    fn coefficients_random_parameter_sets(p in parameter_sets()) {
        let c = Coefficients::for_parameters(&p);
        prop_assume!(c.is_ok());
        check_coefficients(&p, &c.unwrap());
    }
}
