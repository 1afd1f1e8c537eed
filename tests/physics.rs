//! Physics core tests: the force balance and its closed form, the closed-form slide segments,
//! the certified root finder, event times, energy balance, the paper's qualitative results,
//! step independence, robustness on random parameter sets, the paper's RK4, the statics of
//! the stuck wedge.
//!
//! Every check compares against a reference computed independently in this file (or in
//! `common`): textbook closed forms, hand-written force balances, numerical integration,
//! quadrature, or values published in the paper — never against numbers printed by the code.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use common::{
    assert_close, balance_residuals, force_scale, gamma_ratio, gauss_legendre, mechanical_energy,
    parameter_sets, sliding_signs, taylor_integrate, Contact, Forcing, Kin,
};
use friction_wedge::model::{
    ClosedForm, Coefficients, FrictionPattern, HarmonicBalance, Loading, ModeCoefficients,
    ModelError, Parameters, SlidingDirection, StaticLine,
};
use friction_wedge::solver::{
    first_zero, Advance, Event, EventKind, Excitation, ExcitationSource, InputTrajectory, Method,
    Mode, Signal, Simulator, SlideSegment, SolverOptions, StickRule,
};
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------
// helpers

fn harmonic(amplitude: f64, frequency: f64) -> Excitation {
    Excitation {
        source: ExcitationSource::InternalHarmonic,
        amplitude,
        frequency,
    }
}

fn simulator(p: Parameters, amplitude: f64, frequency: f64) -> Simulator {
    Simulator::new(
        p,
        harmonic(amplitude, frequency),
        SolverOptions::default(),
        0.0,
        0.0,
    )
    .unwrap()
}

/// Advances to `t` and returns the events met on the way.
fn advance(sim: &mut Simulator, t: f64) -> Vec<Event> {
    let mut events = Vec::new();
    sim.advance_to(t, &mut |e: &Event| events.push(*e)).unwrap();
    events
}

/// Side-frame motion (Y_s, Ẏ_s, Ÿ_s) of `A cos 2πft`, written here.
fn base_motion(amplitude: f64, frequency: f64, t: f64) -> (f64, f64, f64) {
    let w = 2.0 * PI * frequency;
    (
        amplitude * (w * t).cos(),
        -amplitude * w * (w * t).sin(),
        -amplitude * w * w * (w * t).cos(),
    )
}

fn pattern_for(p: &Parameters, dir: SlidingDirection) -> FrictionPattern {
    let (s_side, s_bolster) = sliding_signs(p, dir.sign());
    FrictionPattern {
        side_frame_sliding_sign: s_side,
        bolster_sliding_sign: s_bolster,
    }
}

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

// ---------------------------------------------------------------------------------------------
// 1. coefficients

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

// ---------------------------------------------------------------------------------------------
// 2. closed-form slide segments

fn signal_of(r: &Forcing) -> Signal {
    Signal {
        omega: r.nu,
        cos_amplitude: r.c,
        sin_amplitude: r.d,
        poly: r.poly,
    }
}

/// Compares a segment with a reference (y(s), v(s)) on [0, s_max] at n + 1 points, to `tol`
/// relative of the largest |y| (|v|) of the reference; also checks a = r - Ω² y and the jerk.
#[allow(clippy::too_many_arguments)]
fn compare_segment(
    what: &str,
    omega2: f64,
    r: &Forcing,
    y0: f64,
    v0: f64,
    s_max: f64,
    n: usize,
    reference: &dyn Fn(f64) -> (f64, f64),
    tol: f64,
) {
    let seg = SlideSegment::new(omega2, signal_of(r), y0, v0);
    let points: Vec<f64> = (0..=n).map(|i| s_max * i as f64 / n as f64).collect();
    let refs: Vec<(f64, f64)> = points.iter().map(|&s| reference(s)).collect();
    let y_scale = refs.iter().fold(0.0f64, |m, r| m.max(r.0.abs()));
    let v_scale = refs.iter().fold(0.0f64, |m, r| m.max(r.1.abs()));
    let r_scale = points
        .iter()
        .fold(0.0f64, |m, &s| m.max(r.deriv(0, s).abs()))
        .max(omega2 * y_scale);
    let j_scale = points
        .iter()
        .fold(0.0f64, |m, &s| m.max(r.deriv(1, s).abs()))
        .max(omega2 * v_scale);
    for (&s, &(y_ref, v_ref)) in points.iter().zip(&refs) {
        let m = seg.motion(s);
        assert_close(&format!("{what}: y({s})"), m.y, y_ref, tol, y_scale);
        assert_close(&format!("{what}: v({s})"), m.v, v_ref, tol, v_scale);
        let a_ref = r.deriv(0, s) - omega2 * y_ref;
        assert_close(&format!("{what}: a({s})"), m.a, a_ref, tol, r_scale);
        let a_law = r.deriv(0, s) - omega2 * m.y;
        assert_close(&format!("{what}: a = r - Ω²y"), m.a, a_law, 1e-14, r_scale);
        let j_ref = r.deriv(1, s) - omega2 * v_ref;
        assert_close(&format!("{what}: jerk({s})"), m.j, j_ref, tol, j_scale);
        let (ys, vs) = seg.state(s);
        assert_eq!((ys, vs), (m.y, m.v), "{what}: state vs motion");
    }
    let i = seg.initial_motion();
    let m0 = seg.motion(0.0);
    assert_close(&format!("{what}: initial y"), i.y, m0.y, 1e-15, y_scale);
    assert_close(&format!("{what}: initial v"), i.v, m0.v, 1e-15, v_scale);
    assert_close(&format!("{what}: initial a"), i.a, m0.a, 1e-14, r_scale);
}

const OMEGA: f64 = 90.0; // Ω² = 8100 is exact, so ν = Ω can be hit exactly
const Y0: f64 = -0.0123;
const V0: f64 = 0.47;

#[test]
fn slide_segment_free_vibration() {
    let w = OMEGA;
    let r = Forcing {
        nu: 0.0,
        c: 0.0,
        d: 0.0,
        poly: [0.0; 4],
    };
    let reference = |s: f64| {
        (
            Y0 * (w * s).cos() + V0 / w * (w * s).sin(),
            -Y0 * w * (w * s).sin() + V0 * (w * s).cos(),
        )
    };
    compare_segment("free", w * w, &r, Y0, V0, 0.3, 300, &reference, 1e-12);
    // Another frequency, not a perfect square.
    let omega2 = 8685.327;
    let w2 = f64::sqrt(omega2);
    let reference2 = |s: f64| {
        (
            Y0 * (w2 * s).cos() + V0 / w2 * (w2 * s).sin(),
            -Y0 * w2 * (w2 * s).sin() + V0 * (w2 * s).cos(),
        )
    };
    compare_segment("free 2", omega2, &r, Y0, V0, 0.3, 300, &reference2, 1e-12);
}

#[test]
fn slide_segment_constant_forcing() {
    let w = OMEGA;
    let c0 = -17.3;
    let r = Forcing {
        nu: 0.0,
        c: 0.0,
        d: 0.0,
        poly: [c0, 0.0, 0.0, 0.0],
    };
    let ye = c0 / (w * w);
    let reference = |s: f64| {
        (
            ye + (Y0 - ye) * (w * s).cos() + V0 / w * (w * s).sin(),
            -(Y0 - ye) * w * (w * s).sin() + V0 * (w * s).cos(),
        )
    };
    compare_segment("constant", w * w, &r, Y0, V0, 0.3, 300, &reference, 1e-12);
}

/// Textbook response to `C cos νs + D sin νs` away from resonance.
fn harmonic_textbook(w: f64, nu: f64, c: f64, d: f64, s: f64) -> (f64, f64) {
    let den = w * w - nu * nu;
    let y = Y0 * (w * s).cos()
        + V0 / w * (w * s).sin()
        + (c * ((nu * s).cos() - (w * s).cos()) + d * ((nu * s).sin() - nu / w * (w * s).sin()))
            / den;
    let v = -Y0 * w * (w * s).sin()
        + V0 * (w * s).cos()
        + (c * (-nu * (nu * s).sin() + w * (w * s).sin())
            + d * nu * ((nu * s).cos() - (w * s).cos()))
            / den;
    (y, v)
}

#[test]
fn slide_segment_harmonic_forcing_far_from_resonance() {
    let w = OMEGA;
    for (ratio, c, d) in [
        (0.4, 3.1, -2.2),
        (2.7, -40.0, 15.0),
        (0.93, 5.0, 0.0),
        (1.3, 0.0, 7.5),
    ] {
        let nu = ratio * w;
        let r = Forcing {
            nu,
            c,
            d,
            poly: [0.0; 4],
        };
        let reference = |s: f64| harmonic_textbook(w, nu, c, d, s);
        compare_segment(
            &format!("harmonic ν/Ω = {ratio}"),
            w * w,
            &r,
            Y0,
            V0,
            0.3,
            300,
            &reference,
            1e-12,
        );
    }
}

#[test]
fn slide_segment_harmonic_forcing_at_resonance() {
    let w = OMEGA;
    assert_eq!((w * w).sqrt(), w);
    let (c, d) = (30.0, -12.0);
    let r = Forcing {
        nu: w,
        c,
        d,
        poly: [0.0; 4],
    };
    // ÿ + Ω²y = C cos Ωs + D sin Ωs:
    // y = y0 cos Ωs + v0/Ω sin Ωs + C s sin Ωs/(2Ω) + D (sin Ωs/(2Ω²) - s cos Ωs/(2Ω)).
    let reference = |s: f64| {
        let (sn, cs) = (w * s).sin_cos();
        let y = Y0 * cs
            + V0 / w * sn
            + c * s * sn / (2.0 * w)
            + d * (sn / (2.0 * w * w) - s * cs / (2.0 * w));
        let v = -Y0 * w * sn + V0 * cs + c * (sn + w * s * cs) / (2.0 * w) + d * (s * sn / 2.0);
        (y, v)
    };
    compare_segment("resonance", w * w, &r, Y0, V0, 0.5, 500, &reference, 1e-12);
}

#[test]
fn slide_segment_harmonic_forcing_1e9_off_resonance() {
    let w = OMEGA;
    let (c, d) = (30.0, -12.0);
    for nu in [
        w * (1.0 + 1e-9),
        w * (1.0 - 1e-9),
        w * (1.0 + 1e-6),
        w * (1.0 - 3e-4),
    ] {
        let r = Forcing {
            nu,
            c,
            d,
            poly: [0.0; 4],
        };
        // The textbook form rewritten without cancellation (sum-to-product identities):
        // (cos νs - cos Ωs)/(Ω² - ν²) = 2 sin((Ω+ν)s/2) sin((Ω-ν)s/2) / ((Ω-ν)(Ω+ν)),
        // (sin νs - ν/Ω sin Ωs)/(Ω² - ν²)
        //     = [sin Ωs/Ω - 2 cos((Ω+ν)s/2) sin((Ω-ν)s/2)/(Ω-ν)] / (Ω+ν).
        let delta = w - nu; // exact (Sterbenz)
        let sum = w + nu;
        let reference = |s: f64| {
            let q = (0.5 * delta * s).sin() / delta; // → s/2
            let q1 = 0.5 * (0.5 * delta * s).cos(); // d/ds of q
            let (sp, cp) = (0.5 * sum * s).sin_cos();
            let (sn, cs) = (w * s).sin_cos();
            let kc = 2.0 * sp * q / sum;
            let kc1 = (sum * cp * q + 2.0 * sp * q1) / sum;
            let ks = (sn / w - 2.0 * cp * q) / sum;
            let ks1 = (cs + sum * sp * q - 2.0 * cp * q1) / sum;
            (
                Y0 * cs + V0 / w * sn + c * kc + d * ks,
                -Y0 * w * sn + V0 * cs + c * kc1 + d * ks1,
            )
        };
        compare_segment(
            &format!("ν = Ω(1 {:+e})", nu / w - 1.0),
            w * w,
            &r,
            Y0,
            V0,
            0.5,
            500,
            &reference,
            1e-12,
        );
        // Sanity of the reference itself: far from ν = Ω it equals the plain textbook form.
        if (nu / w - 1.0).abs() > 1e-4 {
            for s in [0.1, 0.37] {
                let (a, b) = (reference(s), harmonic_textbook(w, nu, c, d, s));
                assert_close("reference vs textbook", a.0, b.0, 1e-9, a.0.abs().max(1e-3));
            }
        }
        // And a high-order Taylor integration of the ODE.
        let h = 0.5 / 2000.0;
        let num = taylor_integrate(w * w, &r, Y0, V0, h, 2000, 30);
        let seg = SlideSegment::new(w * w, signal_of(&r), Y0, V0);
        let scale = num.iter().fold(0.0f64, |m, x| m.max(x.0.abs()));
        for (i, &(y, _)) in num.iter().enumerate().step_by(50) {
            let m = seg.motion(i as f64 * h);
            assert_close("off-resonance vs Taylor", m.y, y, 1e-10, scale);
        }
    }
}

#[test]
fn slide_segment_cubic_and_mixed_forcing_vs_taylor_integration() {
    for (omega2, r) in [
        (
            8685.327,
            Forcing {
                nu: 0.0,
                c: 0.0,
                d: 0.0,
                poly: [-17.0, 250.0, -3000.0, 12000.0],
            },
        ),
        (
            10009.47,
            Forcing {
                nu: 0.0,
                c: 0.0,
                d: 0.0,
                poly: [4.0, -80.0, 0.0, 2.0e4],
            },
        ),
        (
            8685.327,
            Forcing {
                nu: 2.0 * PI * 7.0,
                c: -29.0,
                d: 3.0,
                poly: [-17.0, 250.0, -3000.0, 12000.0],
            },
        ),
    ] {
        let s_max = 0.25;
        let n = 2500;
        let h = s_max / n as f64;
        let num = taylor_integrate(omega2, &r, Y0, V0, h, n, 30);
        let reference = |s: f64| {
            let i = (s / h).round() as usize;
            assert!((i as f64 * h - s).abs() < 1e-12);
            num[i]
        };
        compare_segment(
            &format!("cubic Ω² = {omega2}, ν = {}", r.nu),
            omega2,
            &r,
            Y0,
            V0,
            s_max,
            250,
            &reference,
            1e-10,
        );
    }
    // The exact polynomial particular solution Y_p = p/Ω² - p''/Ω⁴ as a second reference.
    let omega2: f64 = 9000.0;
    let w = omega2.sqrt();
    let p = [-17.0, 250.0, -3000.0, 12000.0];
    let r = Forcing {
        nu: 0.0,
        c: 0.0,
        d: 0.0,
        poly: p,
    };
    let yp = |s: f64| {
        let val = p[0] + p[1] * s + p[2] * s * s + p[3] * s * s * s;
        let d2 = 2.0 * p[2] + 6.0 * p[3] * s;
        val / omega2 - d2 / (omega2 * omega2)
    };
    let yp1 = |s: f64| {
        let d1 = p[1] + 2.0 * p[2] * s + 3.0 * p[3] * s * s;
        d1 / omega2 - 6.0 * p[3] / (omega2 * omega2)
    };
    let reference = |s: f64| {
        let (a, b) = (Y0 - yp(0.0), (V0 - yp1(0.0)) / w);
        let (sn, cs) = (w * s).sin_cos();
        (a * cs + b * sn + yp(s), w * (-a * sn + b * cs) + yp1(s))
    };
    compare_segment(
        "cubic exact",
        omega2,
        &r,
        Y0,
        V0,
        0.25,
        250,
        &reference,
        1e-12,
    );
}

#[test]
fn signal_shift_is_a_time_translation() {
    let sig = Signal {
        omega: 2.0 * PI * 7.0,
        cos_amplitude: -29.0,
        sin_amplitude: 3.0,
        poly: [-17.0, 250.0, -3000.0, 12000.0],
    };
    let r = Forcing {
        nu: sig.omega,
        c: sig.cos_amplitude,
        d: sig.sin_amplitude,
        poly: sig.poly,
    };
    for s0 in [0.0, 0.013, 0.31, 1.7] {
        let sh = sig.shifted(s0);
        for s in [0.0, 0.002, 0.05] {
            let j = sh.jet(s);
            for (k, jk) in j.iter().enumerate() {
                let reference = r.deriv(k, s0 + s);
                let scale =
                    12000.0 * 6.0 * (1.0 + (s0 + s).powi(3)) + 29.0 * sig.omega.powi(k as i32);
                assert_close(
                    &format!("shifted({s0}) d{k} at {s}"),
                    *jk,
                    reference,
                    1e-13,
                    scale,
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 3. certified first zero

fn poly_jet(roots: &[f64], lead: f64, s: f64) -> [f64; 3] {
    // g = lead · Π (s - r_i), value and two derivatives by the product rule.
    let mut g = [lead, 0.0, 0.0];
    for &r in roots {
        let x = s - r;
        g = [g[0] * x, g[1] * x + g[0], g[2] * x + 2.0 * g[1]];
    }
    g
}

#[test]
fn first_zero_simple_roots() {
    // sin(s + 0.1): root π - 0.1.
    let g = |s: f64| [(s + 0.1).sin(), (s + 0.1).cos(), -(s + 0.1).sin()];
    let r = first_zero(g, 10.0, 1.0, 1.0).unwrap();
    assert!((r - (PI - 0.1)).abs() < 2e-14, "{r}");
    // Fast oscillation: first root of sin(20 s + 0.3) is (π - 0.3)/20, none skipped.
    let g = |s: f64| {
        let x = 20.0 * s + 0.3;
        [x.sin(), 20.0 * x.cos(), -400.0 * x.sin()]
    };
    let r = first_zero(g, 10.0, 400.0, 8000.0).unwrap();
    assert!((r - (PI - 0.3) / 20.0).abs() < 2e-15, "{r}");
    // Starting at a zero with g' > 0: 0 itself is not a zero crossing; next is π.
    let g = |s: f64| [s.sin(), s.cos(), -s.sin()];
    let r = first_zero(g, 4.0, 1.0, 1.0).unwrap();
    assert!((r - PI).abs() < 2e-14, "{r}");
    // Starting negative, or at zero going down: the zero is at 0.
    assert_eq!(
        first_zero(|s: f64| [s - 0.5, 1.0, 0.0], 1.0, 0.0, 0.0),
        Some(0.0)
    );
    assert_eq!(
        first_zero(|s: f64| [-s, -1.0, 0.0], 1.0, 0.0, 0.0),
        Some(0.0)
    );
    // Double zero at 0 (positive after): the next root of s²(1 - s) is 1.
    let r = first_zero(|s: f64| poly_jet(&[0.0, 0.0, 1.0], -1.0, s), 2.0, 10.0, 6.0).unwrap();
    assert!((r - 1.0).abs() < 1e-14, "{r}");
    // Linear function: root exactly at the end is found, a root just beyond is not.
    let r = first_zero(|s: f64| [1.0 - s, -1.0, 0.0], 1.0, 0.0, 0.0).unwrap();
    assert!((r - 1.0).abs() < 1e-15, "{r}");
    assert_eq!(
        first_zero(|s: f64| [1.0 + 1e-9 - s, -1.0, 0.0], 1.0, 0.0, 0.0),
        None
    );
    let r = first_zero(|s: f64| [1.0 - 1e-9 - s, -1.0, 0.0], 1.0, 0.0, 0.0).unwrap();
    assert!((r - (1.0 - 1e-9)).abs() < 1e-15, "{r}");
}

#[test]
fn first_zero_two_roots_1e12_apart_are_never_skipped() {
    for a in [0.3, 0.0017, 0.999, 1.234_567_89] {
        for gap in [1e-12, 3e-12, 1e-10, 1e-6] {
            let b = a + gap;
            // quadratic, and with a third far root (cubic with g''' ≠ 0)
            let quad = |s: f64| poly_jet(&[a, b], 1.0, s);
            let r = first_zero(quad, 2.0, 2.0, 0.0).unwrap_or(f64::NAN);
            assert!(
                (r - a).abs() <= 2e-14 && r < b,
                "quadratic a = {a}, gap = {gap}: {r}"
            );
            let cubic = |s: f64| poly_jet(&[a, b, 3.0], -1.0, s);
            // |g''| = |6s - 2(a + b + 3)| ≤ 2(a+b+3) on [0, 2], |g'''| = 6.
            let m2 = 2.0 * (a + b + 3.0) + 12.0;
            let r = first_zero(cubic, 2.0, m2, 6.0).unwrap_or(f64::NAN);
            assert!(
                (r - a).abs() <= 2e-14 && r < b,
                "cubic a = {a}, gap = {gap}: {r}"
            );
        }
    }
}

#[test]
fn first_zero_tangencies_and_no_root() {
    // Tangency (double root) at a: touches zero.
    for a in [0.3, 0.77] {
        let g = |s: f64| [(s - a).powi(2), 2.0 * (s - a), 2.0];
        let r = first_zero(g, 1.0, 2.0, 0.0).unwrap_or(f64::NAN);
        assert!((r - a).abs() < 1e-12, "tangency at {a}: {r}");
        // 2 sin²((s - a)/2) = 1 - cos(s - a), evaluated without cancellation.
        let g = |s: f64| {
            let x = s - a;
            [2.0 * (0.5 * x).sin().powi(2), x.sin(), x.cos()]
        };
        let r = first_zero(g, 3.0, 1.0, 1.0).unwrap_or(f64::NAN);
        assert!((r - a).abs() < 1e-12, "trig tangency at {a}: {r}");
        // Fourth-order contact from above: (s - a)^4. The root is ill-conditioned (g is below
        // 1e-16 of g(0) within ~1e-4 of a), so only a loose location is asked for.
        let g = |s: f64| {
            [
                (s - a).powi(4),
                4.0 * (s - a).powi(3),
                12.0 * (s - a).powi(2),
            ]
        };
        let r = first_zero(g, 1.0, 12.0, 24.0);
        assert!(
            r.is_some_and(|r| (r - a).abs() < 1e-4),
            "quartic contact at {a}: {r:?}"
        );
    }
    // Positive near-tangency: minimum 1e-20 above zero, no root.
    let g = |s: f64| [(s - 0.4).powi(2) + 1e-20, 2.0 * (s - 0.4), 2.0];
    assert_eq!(first_zero(g, 1.0, 2.0, 0.0), None);
    let g = |s: f64| [(s - 0.4).powi(2) + 1e-8, 2.0 * (s - 0.4), 2.0];
    assert_eq!(first_zero(g, 1.0, 2.0, 0.0), None);
    // No root at all.
    assert_eq!(
        first_zero(|s: f64| [2.0 + s.sin(), s.cos(), -s.sin()], 10.0, 1.0, 1.0),
        None
    );
    assert_eq!(
        first_zero(|s: f64| [1.0 + s * s, 2.0 * s, 2.0], 100.0, 2.0, 0.0),
        None
    );
    // A root just beyond the window.
    let g = |s: f64| [(s + 0.1).sin(), (s + 0.1).cos(), -(s + 0.1).sin()];
    assert_eq!(first_zero(g, PI - 0.1 - 1e-9, 1.0, 1.0), None);
}

#[test]
/// A strictly positive guard with a fourth-order near-tangency (a minimum of 1e-20 or 1e-24,
/// or a (1 - cos)² bump over 1e-22) has no zero, and the certified search says so: no zero is
/// reported (a reported zero would be a spurious event at a grazing).
fn first_zero_certifies_positive_fourth_order_near_tangencies() {
    for c in [1e-20, 1e-24] {
        let g = |s: f64| {
            let x = s - 0.4;
            [x.powi(4) + c, 4.0 * x.powi(3), 12.0 * x * x]
        };
        assert_eq!(first_zero(g, 1.0, 12.0, 24.0), None, "(s - 0.4)^4 + {c:e}");
    }
    // (1 - cos(s - 1/2))² + 1e-22: a positive bump of order 4.
    let g = |s: f64| {
        let x = s - 0.5;
        let u = 2.0 * (0.5 * x).sin().powi(2);
        [
            u * u + 1e-22,
            2.0 * u * x.sin(),
            2.0 * (x.sin().powi(2) + u * x.cos()),
        ]
    };
    assert_eq!(first_zero(g, 1.0, 10.0, 10.0), None, "bump");
}

#[test]
/// By design (events.rs, after `MAX_ITERATIONS`): a guard that stays within rounding of zero
/// for 100 000 certified steps is reported as a zero, at a point where it is within rounding
/// of zero. A flat 1e-26 with bounds M2 = M3 = 1: each certified step is only about
/// (6 g / M3)^(1/3) = 4e-9 long (above the 1e-14 root tolerance, so the search neither stops
/// at once nor certifies the window), so the 100 000 steps end near 4e-4, far inside h = 1.
fn first_zero_reports_a_guard_within_rounding_of_zero_for_100000_steps_as_a_zero() {
    let g = |_s: f64| [1e-26, 0.0, 0.0];
    let r = first_zero(g, 1.0, 1.0, 1.0)
        .unwrap_or_else(|| panic!("a guard at 1e-26 for 100 000 steps: reported as no zero"));
    assert!(r > 1e-5 && r < 1e-2, "reported at {r:e}");
    assert!(g(r)[0] < 1e-18);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, max_global_rejects: 100_000, failure_persistence: None, .. ProptestConfig::default() })]

    #[test]
    fn first_zero_random_close_root_pairs(a in 1e-3f64..0.95, log_gap in -12.0f64..-1.0, c in 1.0f64..4.0) {
        let gap = 10f64.powf(log_gap);
        let b = a + gap;
        let g = |s: f64| poly_jet(&[a, b, c], -1.0, s);
        let m2 = 2.0 * (a + b + c) + 6.0;
        let r = first_zero(g, 1.0, m2, 6.0);
        prop_assert!(r.is_some_and(|r| (r - a).abs() <= 3e-14 && r < b), "a = {a}, gap = {gap:e}: {r:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// 4. event times vs closed form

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

// ---------------------------------------------------------------------------------------------
// 5. energy balance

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
        let fe = sim.state().friction_energy;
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
    let fe = sim.state().friction_energy;
    // Cutting the run at event times and quadrature nodes adds no events (a version before
    // commit 0ed991e reported 42 instead of 40 events at 5 Hz here).
    assert_eq!(sim.state().event_count, events as u64);
    assert_eq!(
        whole.state().event_count,
        events as u64,
        "events: cut run vs one call"
    );
    assert!(
        (whole.state().friction_energy - fe).abs() <= 1e-9 * fe.abs() + 1e-14,
        "one call: friction energy {} vs {fe}",
        whole.state().friction_energy
    );
    EnergyRun {
        max_mismatch,
        friction_energy: sim.state().friction_energy,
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
// 6. the paper's qualitative results (Table 1, A = 15 mm)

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
// 7. step independence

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
    (sim.state().friction_energy - own) / own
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

// ---------------------------------------------------------------------------------------------
// 8. random parameter sets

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

// ---------------------------------------------------------------------------------------------
// 9. the paper's RK4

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
// 10. statics of the stuck wedge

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
