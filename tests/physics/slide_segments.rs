//! Physics tests, the closed-form slide segments: free vibration, constant, harmonic (far from,
//! at and 1e-9 off resonance), cubic and mixed forcing; the signal's time shift.
//!
//! Every check compares against a reference computed independently in this file (or in `common`):
//! textbook closed forms, a high-order Taylor integration of the ODE — never against numbers
//! printed by the code.

use std::f64::consts::PI;

use crate::common::{assert_close, taylor_integrate, Forcing};
use friction_wedge::solver::{Signal, SlideSegment};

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
