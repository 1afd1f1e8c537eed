//! Physics tests, the certified first zero (`first_zero`): simple roots, close root pairs,
//! tangencies, positive near-tangencies, a guard within rounding of zero.
//!
//! Every check compares against a reference computed independently in this file (or in `common`):
//! roots known in closed form (products of linear factors, trigonometric functions) — never against
//! numbers printed by the code.

use std::f64::consts::PI;

use friction_wedge::solver::first_zero;
use proptest::prelude::*;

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
