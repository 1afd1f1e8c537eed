//! Certified location of the first zero of a smooth function on [0, h].
//!
//! The search walks forward in steps that provably contain no zero: with `|g''| ≤ M2` and
//! `|g'''| ≤ M3` on the window, Taylor's theorem bounds `g(s + δ)` from below by a quadratic
//! and by a cubic; the step is the largest δ for which either bound stays positive. No zero
//! can be stepped over, however close two are; near a simple zero the steps are Newton steps
//! from below (quadratic convergence), near a tangency they shrink like sqrt(g).
//!
//! Two refinements use `|g'''| ≤ M3` over the step itself: on `[s, s + Δ]`, `g''` lies within
//! `g''(s) ± M3 Δ`, so the lower quadratic bound with that curvature certifies longer steps
//! near a simple zero (cubic convergence), and the upper one shows that `g` has reached zero
//! by `s + δ_up`: when `δ_up` is within [`ROOT_TOLERANCE`] of the certified step, the first
//! zero is located without sampling `g` again.

/// Value, first and second derivative of the guarded function at one point.
pub type GuardJet = [f64; 3];

/// Absolute tolerance on the location of a zero [s].
pub const ROOT_TOLERANCE: f64 = 1e-14;

const MAX_ITERATIONS: usize = 100_000;

/// Sign of `g` just after the point, from its Taylor jet: the first nonzero of g, g', g''.
pub fn sign_after(j: GuardJet) -> f64 {
    for v in j {
        if v != 0.0 {
            return v.signum();
        }
    }
    0.0
}

/// Largest δ ≥ 0 such that the Taylor lower bounds stay > 0 on (0, δ).
fn safe_step(j: GuardJet, m2: f64, m3: f64) -> f64 {
    let [g, g1, g2] = j;
    if g < 0.0 {
        return 0.0;
    }
    let dq = if m2 > 0.0 {
        let root = (g1 * g1 + 2.0 * m2 * g).sqrt();
        if g1 < 0.0 {
            2.0 * g / (root - g1)
        } else {
            (g1 + root) / m2
        }
    } else if g1 < 0.0 {
        g / -g1
    } else {
        f64::INFINITY
    };
    let dc = if g2 > 0.0 {
        let d1 = if m3 > 0.0 {
            1.5 * g2 / m3
        } else {
            f64::INFINITY
        };
        let disc = g1 * g1 - g * g2;
        if g1 >= 0.0 || disc < 0.0 {
            d1
        } else {
            d1.min(2.0 * g / (-g1 + disc.sqrt()))
        }
    } else {
        0.0
    };
    dq.max(dc)
}

/// First positive root of `g + g1 δ + c δ²/2` (g ≥ 0), +∞ when there is none, 0 when the
/// quadratic falls at once (g = g1 = 0 > c) or the jet is not finite. One division and no
/// branch on the data: the cases are selects (the search's rounds are a latency chain).
#[inline(always)]
fn quadratic_root(g: f64, g1: f64, c: f64) -> f64 {
    let disc = g1 * g1 - 2.0 * c * g;
    let sq = disc.max(0.0).sqrt();
    // Each form free of cancellation: 2g/(√disc - g1) when g1 ≤ 0, (g1 + √disc)/(-c) else.
    let falling = g1 <= 0.0;
    let num = if falling { 2.0 * g } else { g1 + sq };
    let den = if falling { sq - g1 } else { -c };
    let r = num / den;
    let none = disc < 0.0 || (c >= 0.0 && g1 >= 0.0);
    if none {
        f64::INFINITY
    } else if r >= 0.0 {
        r
    } else {
        // 0/0 (g = g1 = 0 > c) or NaN: no step is certified.
        0.0
    }
}

/// A step δ such that g stays > 0 on (0, δ), from the curvature bound over the step itself:
/// on [0, Δ], `g'' ≥ max(g2 - M3 Δ, -M2)`; the lower quadratic with that curvature has its
/// first root at `f(Δ)`, so `min(Δ, f(Δ))` is certified for every Δ (f decreases in Δ).
/// One round from the certified step `d` approaches the fixed point `Δ = f(Δ)`.
#[inline]
fn local_step(j: GuardJet, m2: f64, m3: f64, d: f64) -> f64 {
    let [g, g1, g2] = j;
    let f = |delta: f64| quadratic_root(g, g1, (g2 - m3 * delta / 3.0).max(-m2));
    let wide = f(d);
    if wide > d {
        wide.min(f(wide)).max(d)
    } else {
        d
    }
}

/// The certified step from a point where g > 0, from two bounds computed side by side: the
/// global curvature bound (`g'' ≥ -M2`) and the local one over a window Δ (`g'' ≥ g2 - M3 Δ/3`
/// in the Taylor remainder), Δ a little beyond the Newton step when g falls, else `hint`.
#[inline(always)]
fn fast_step(j: GuardJet, m2: f64, m3: f64, hint: f64) -> f64 {
    let [g, g1, g2] = j;
    let global = quadratic_root(g, g1, -m2);
    let window = if g1 < 0.0 { 1.25 * (g / -g1) } else { hint };
    let local = quadratic_root(g, g1, (g2 - m3 * window / 3.0).max(-m2)).min(window);
    global.max(local)
}

/// When g > 0 is about to fall through a simple zero: an interval `[δ_lo, δ_up]` of width at
/// most [`ROOT_TOLERANCE`] holding the first zero (g > 0 on (0, δ_lo) by the lower curvature
/// bound, g(δ_up) ≤ 0 by the upper one, both valid on [0, Δ] ∋ δ_up). Returns the zero of
/// the Taylor quadratic clamped to the interval, and δ_up.
#[inline(always)]
fn bracketed_zero(j: GuardJet, m2: f64, m3: f64) -> Option<(f64, f64)> {
    let [g, g1, g2] = j;
    if !(g > 0.0 && g1 < 0.0 && g < 1e-6 * -g1) {
        return None;
    }
    // Curvature bounds over [0, Δ], Δ twice the Newton step (the zero lies well inside).
    let delta = 2.0 * (g / -g1);
    let lo = quadratic_root(g, g1, (g2 - m3 * delta / 3.0).max(-m2));
    let up = quadratic_root(g, g1, (g2 + m3 * delta / 3.0).min(m2));
    if up <= delta && up - lo <= ROOT_TOLERANCE {
        Some((quadratic_root(g, g1, g2).clamp(lo, up), up))
    } else {
        None
    }
}

/// First zero of `g` in [0, h], where `g` is non-negative just after 0 unless it is returned
/// as a zero at 0. `m2`, `m3` bound |g''| and |g'''| on [0, h]. `None`: no zero in [0, h].
pub fn first_zero(g: impl Fn(f64) -> GuardJet, h: f64, m2: f64, m3: f64) -> Option<f64> {
    let j0 = g(0.0);
    if sign_after(j0) < 0.0 {
        return Some(0.0);
    }
    let mut s = 0.0;
    let mut jet = j0;
    let mut hint = 0.0;
    for _ in 0..MAX_ITERATIONS {
        if s > 0.0 {
            if let Some((z, up)) = bracketed_zero(jet, m2, m3) {
                if s + up <= h {
                    return Some(s + z);
                }
            }
        }
        let mut d = if s > 0.0 {
            fast_step(jet, m2, m3, hint)
        } else if jet[0] == 0.0 && jet[1] > 0.0 && m3 > 0.0 {
            // Leaving a zero upwards: g ≥ g1 δ + g2 δ²/2 - M3 δ³/6 stays > 0 up to the
            // positive root of the quadratic factor.
            let [_, g1, g2] = jet;
            let cubic = (0.5 * g2 + (0.25 * g2 * g2 + 2.0 * m3 * g1 / 3.0).sqrt()) * 3.0 / m3;
            cubic.max(local_step(jet, m2, m3, safe_step(jet, m2, m3)))
        } else {
            local_step(jet, m2, m3, safe_step(jet, m2, m3))
        };
        if s > 0.0 && d < ROOT_TOLERANCE {
            // At a zero within rounding: polish once with Newton from below.
            let [v, d1, _] = jet;
            let t = if d1 < 0.0 { s + v / -d1 } else { s };
            return (t <= h).then_some(t);
        }
        if d == 0.0 {
            // Degenerate start (g, g', g'' all zero): take the smallest meaningful step.
            d = ROOT_TOLERANCE;
        }
        if s + d > h {
            // Certified: the lower bound stays positive beyond h.
            return None;
        }
        if s + d == h {
            let jh = g(h);
            return (jh[0] <= 0.0).then(|| refine(&g, s, h));
        }
        let next = s + d;
        hint = 2.0 * d;
        let jn = g(next);
        if jn[0] < 0.0 {
            return Some(refine(&g, s, next));
        }
        if jn[0] == 0.0 {
            return Some(next);
        }
        s = next;
        jet = jn;
    }
    // So many certified steps means g stayed within rounding of zero over a long stretch
    // (steps shrink like sqrt(g)): that is a zero for every purpose.
    Some(s)
}

/// Zero of `g` in (lo, hi] with g(lo) > 0 ≥ g(hi): safeguarded Newton–bisection.
fn refine(g: &impl Fn(f64) -> GuardJet, mut lo: f64, mut hi: f64) -> f64 {
    let mut x = hi;
    for _ in 0..200 {
        if hi - lo <= ROOT_TOLERANCE {
            break;
        }
        let [v, d1, _] = g(x);
        if v > 0.0 {
            lo = x;
        } else {
            hi = x;
            if v == 0.0 {
                return x;
            }
        }
        let newton = if d1 != 0.0 { x - v / d1 } else { f64::NAN };
        x = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_two_close_roots_of_a_parabola() {
        // g = (s - 0.5)^2 - 1e-20: zeros 1e-10 apart around 0.5.
        let g = |s: f64| [(s - 0.5).powi(2) - 1e-20, 2.0 * (s - 0.5), 2.0];
        let r = first_zero(g, 1.0, 2.0, 0.0).unwrap_or(f64::NAN);
        assert!((r - (0.5 - 1e-10)).abs() < 1e-14, "root {r}");
    }

    #[test]
    fn reports_no_root_for_a_positive_tangency_free_function() {
        let g = |s: f64| [2.0 + s.sin(), s.cos(), -s.sin()];
        assert_eq!(first_zero(g, 10.0, 1.0, 1.0), None);
    }

    #[test]
    fn starts_from_a_double_zero() {
        // g = s^2 (1 - s): zero at 0 (excluded, g > 0 just after) and at 1.
        let g = |s: f64| [s * s * (1.0 - s), 2.0 * s - 3.0 * s * s, 2.0 - 6.0 * s];
        let r = first_zero(g, 2.0, 10.0, 6.0).unwrap_or(f64::NAN);
        assert!((r - 1.0).abs() < 1e-13, "root {r}");
    }

    #[test]
    fn a_flat_start_curving_down_has_no_step() {
        // g = g1 = 0 with c < 0 used to give 0/0.
        assert_eq!(quadratic_root(0.0, 0.0, -1.0), 0.0);
        assert_eq!(quadratic_root(0.0, 0.0, 1.0), f64::INFINITY);
        assert_eq!(quadratic_root(1.0, 0.0, 0.0), f64::INFINITY);
        assert_eq!(quadratic_root(1.0, f64::NAN, -1.0), 0.0);
        // Both roots positive: the first.
        assert_eq!(quadratic_root(2.0, -3.0, 2.0), 1.0);
        assert_eq!(quadratic_root(0.0, 1.0, -2.0), 1.0);
    }

    /// First zero of `g` on [0, h] by dense sampling and bisection (the reference).
    fn scanned_zero(g: impl Fn(f64) -> f64, h: f64, n: usize) -> Option<f64> {
        let mut prev = 0.0;
        for k in 1..=n {
            let x = h * k as f64 / n as f64;
            if g(x) <= 0.0 {
                let (mut lo, mut hi) = (prev, x);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if g(mid) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return Some(hi);
            }
            prev = x;
        }
        None
    }

    #[test]
    fn sums_of_two_sinusoids_match_a_dense_scan() {
        // Guards like the sliding velocity: v(s) = A sin(Ωs + φ) + B sin(νs + ψ) + c, started
        // where v > 0, with the exact derivative bounds |v''| ≤ AΩ² + Bν², |v'''| ≤ AΩ³ + Bν³.
        let mut uniform = crate::solver::test_uniform(0x2545_f491_4f6c_dd1d_u64);
        let mut found = 0;
        for _ in 0..400 {
            let (a, b) = (0.1 + uniform(), uniform());
            let (w, nu) = (50.0 + 100.0 * uniform(), 5.0 + 100.0 * uniform());
            let (phi, psi) = (6.3 * uniform(), 6.3 * uniform());
            // Every other case starts at a zero going up (a slide leaving rest).
            let from_zero = uniform() < 0.5;
            let c = if from_zero {
                -(a * phi.sin() + b * psi.sin())
            } else {
                0.5 * (uniform() - 0.5)
            };
            let v = |s: f64| a * (w * s + phi).sin() + b * (nu * s + psi).sin() + c;
            let rising = a * w * phi.cos() + b * nu * psi.cos() > 0.0;
            if (from_zero && !rising) || (!from_zero && v(0.0) <= 0.0) {
                continue;
            }
            let jet = |s: f64| {
                [
                    if s == 0.0 && from_zero { 0.0 } else { v(s) },
                    a * w * (w * s + phi).cos() + b * nu * (nu * s + psi).cos(),
                    -a * w * w * (w * s + phi).sin() - b * nu * nu * (nu * s + psi).sin(),
                ]
            };
            let (m2, m3) = (a * w * w + b * nu * nu, a * w.powi(3) + b * nu.powi(3));
            let h = 0.2;
            let got = first_zero(jet, h, m2, m3);
            // The scan starts just after a starting zero.
            let want = scanned_zero(|s| if s < 1e-9 { 1.0 } else { v(s) }, h, 200_000);
            assert!(
                got.is_some() || want.is_none(),
                "missed the zero at {want:?}"
            );
            match (got, want) {
                (Some(x), Some(y)) => {
                    found += 1;
                    assert!((x - y).abs() < 1e-11, "zero {x} vs scanned {y}");
                }
                // A scan can miss a zero pair closer than its spacing; the search may not.
                (Some(x), None) => assert!(v(x).abs() < 1e-9, "zero {x} not confirmed"),
                _ => {}
            }
        }
        assert!(found > 100, "only {found} cases had a zero");
    }

    #[test]
    fn sine_root_to_tolerance() {
        let g = |s: f64| [s.sin(), s.cos(), -s.sin()];
        let r = first_zero(|s| g(s + 0.1), 10.0, 1.0, 1.0).unwrap_or(f64::NAN);
        assert!((r + 0.1 - std::f64::consts::PI).abs() < 1e-14, "root {r}");
    }
}
