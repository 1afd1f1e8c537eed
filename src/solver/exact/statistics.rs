//! The closed-form statistics of a slide piece and the angles they need.

use super::*;

/// Closed-form statistics of a slide piece: ∫Y_b, ∫Y_b² and the friction energy ∫P over
/// `[s0, s1]`, for a segment in the direct form with a constant particular solution q0, a
/// constant external force F and a base acceleration that is a harmonic of the forcing's ν
/// plus a constant (the internal excitation and constant host inputs).
///
/// - `Ω² ∫y = ∫r - Δv` (the equation of motion), `∫r` from the forcing's closed form.
/// - `∫y²` from the antiderivative of the squared direct form: constant terms, the harmonics
///   2Ω, 2ν, Ω ± ν and the cross terms with q0 (the direct form keeps `|Ω - ν|` away from 0).
/// - `P = sgn(v) v (c0 y + c1 (g + Ÿ_s) + c2 F + c3)`, and with `l Ÿ_s = k - r` (k constant)
///   and `r = ÿ + Ω² y`, `∫v Ÿ_s = (k Δy - Δ(v²)/2 - Ω² Δ(y²)/2) / l`: only endpoint values.
///
/// Needs the sines and cosines of θ1 = Ω s and θ2 = ν s at both ends (the lanes of a
/// [`TrigCache`]) and the motion there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SlideStatistics {
    /// Forcing r = p0 + c cos θ2 + d sin θ2, and 1/ν (0 without a harmonic).
    pub(super) p0: f64,
    pub(super) c: f64,
    pub(super) d: f64,
    pub(super) inv_nu: f64,
    pub(super) inv_omega2: f64,
    pub(super) omega2: f64,
    /// ∫y² = `lin` (s1 - s0) + G(s1) - G(s0), G's coefficients of
    /// [sin 2θ1, sin 2θ2], [cos 2θ1, cos 2θ2], [sin θ1, sin θ2], [cos θ1, cos θ2],
    /// [sin(θ1-θ2), sin(θ1+θ2)], [cos(θ1-θ2), cos(θ1+θ2)].
    pub(super) lin: f64,
    pub(super) g_double_sin: [f64; 2],
    pub(super) g_double_cos: [f64; 2],
    pub(super) g_sin: [f64; 2],
    pub(super) g_cos: [f64; 2],
    pub(super) g_mixed_sin: [f64; 2],
    pub(super) g_mixed_cos: [f64; 2],
    /// Friction power P = sign v (law · [y, g + Ÿ_s, F, 1]).
    pub(super) sign: f64,
    pub(super) law: [f64; 4],
    pub(super) gravity: f64,
    pub(super) force: f64,
    /// l Ÿ_s = k - r.
    pub(super) k: f64,
    pub(super) inv_l: f64,
    /// A bound of |∫P| over any span of the segment (see [`SlideStatistics::energy_bound`]).
    pub(super) energy_bound: f64,
}

impl SlideStatistics {
    /// The closed form for `seg` (None when it does not apply: the sinc form near resonance,
    /// a time-dependent particular solution, l = 0). `acc` is the base acceleration and
    /// `force` the external force in the segment's local time, `l` the mode's factor of
    /// g + Ÿ_s in the forcing, `sign` the sliding direction.
    pub(crate) fn new(
        seg: &SlideSegment,
        acc: &Signal,
        force: &Signal,
        l: f64,
        law: &[f64; 4],
        gravity: f64,
        sign: f64,
    ) -> Option<Self> {
        let [a1, b1, cc, dd] = seg.direct?;
        let constant = |s: &Signal| s.poly[1..].iter().all(|q| *q == 0.0);
        let same_harmonic =
            !acc.has_harmonic() || (seg.forcing.has_harmonic() && acc.omega == seg.forcing.omega);
        if !(seg.constant_particular
            && constant(&seg.forcing)
            && constant(acc)
            && constant(force)
            && !force.has_harmonic()
            && same_harmonic
            && l != 0.0
            && (1.0 / l).is_finite())
        {
            return None;
        }
        let q0 = seg.particular[0];
        let w = seg.omega;
        let harmonic = seg.forcing.has_harmonic();
        let nu = seg.forcing.omega;
        let (inv_nu, hc, hd) = if harmonic {
            (1.0 / nu, cc, dd)
        } else {
            (0.0, 0.0, 0.0)
        };
        let (diff, sum) = if harmonic {
            (1.0 / (w - nu), 1.0 / (w + nu))
        } else {
            (0.0, 0.0)
        };
        // |y| ≤ Y and |v| ≤ V for all s, from the direct form's coefficients.
        let y_max = a1.abs() + b1.abs() + hc.abs() + hd.abs() + q0.abs();
        let v_max = w * (a1.abs() + b1.abs()) + nu.abs() * (hc.abs() + hd.abs());
        let k = seg.forcing.poly[0] + l * acc.poly[0];
        let [c0, c1, c2, c3] = *law;
        let (dy, half_dy2, half_dv2) = (2.0 * y_max, 2.0 * y_max * y_max, 2.0 * v_max * v_max);
        let int_v_acc = (k.abs() * dy + half_dv2 + seg.omega2 * half_dy2) / l.abs();
        let energy = c0.abs() * half_dy2
            + c1.abs() * (gravity.abs() * dy + int_v_acc)
            + (c2 * force.poly[0]).abs() * dy
            + c3.abs() * dy;
        Some(Self {
            p0: seg.forcing.poly[0],
            c: if harmonic {
                seg.forcing.cos_amplitude
            } else {
                0.0
            },
            d: if harmonic {
                seg.forcing.sin_amplitude
            } else {
                0.0
            },
            inv_nu,
            inv_omega2: 1.0 / seg.omega2,
            omega2: seg.omega2,
            lin: 0.5 * (a1 * a1 + b1 * b1) + 0.5 * (hc * hc + hd * hd) + q0 * q0,
            g_double_sin: [
                0.25 * (a1 * a1 - b1 * b1) / w,
                0.25 * (hc * hc - hd * hd) * inv_nu,
            ],
            g_double_cos: [-0.5 * a1 * b1 / w, -0.5 * hc * hd * inv_nu],
            g_sin: [2.0 * q0 * a1 / w, 2.0 * q0 * hc * inv_nu],
            g_cos: [-2.0 * q0 * b1 / w, -2.0 * q0 * hd * inv_nu],
            g_mixed_sin: [(a1 * hc + b1 * hd) * diff, (a1 * hc - b1 * hd) * sum],
            g_mixed_cos: [-(b1 * hc - a1 * hd) * diff, -(a1 * hd + b1 * hc) * sum],
            sign,
            law: *law,
            gravity,
            force: force.poly[0],
            k,
            inv_l: 1.0 / l,
            // Four times the bound of each term, for the rounding of the endpoint values.
            energy_bound: 4.0 * energy,
        })
    }

    /// A bound of the friction energy [`SlideStatistics::increments`] computes over any span
    /// of the segment (from bounds of |y| and |v| for all s): what a deferred sum may add.
    pub(crate) fn energy_bound(&self) -> f64 {
        self.energy_bound
    }

    /// G(s) of ∫y² from (sin, cos) of θ1, θ2 as lanes.
    #[inline(always)]
    pub(super) fn antiderivative(&self, sn: F2, cs: F2) -> f64 {
        let two = F2::splat(2.0);
        let double_sin = two * sn * cs;
        let double_cos = cs * cs - sn * sn;
        // θ1 ∓ θ2 from the lanes: sin(θ1 ∓ θ2) = s1 c2 ∓ c1 s2, cos(θ1 ∓ θ2) = c1 c2 ± s1 s2.
        let (s1, s2, c1, c2) = (sn.lo(), sn.hi(), cs.lo(), cs.hi());
        let mixed_sin = F2::new(s1 * c2 - c1 * s2, s1 * c2 + c1 * s2);
        let mixed_cos = F2::new(c1 * c2 + s1 * s2, c1 * c2 - s1 * s2);
        let terms = F2::load(&self.g_double_sin) * double_sin
            + F2::load(&self.g_double_cos) * double_cos
            + F2::load(&self.g_sin) * sn
            + F2::load(&self.g_cos) * cs
            + F2::load(&self.g_mixed_sin) * mixed_sin
            + F2::load(&self.g_mixed_cos) * mixed_cos;
        terms.lo() + terms.hi()
    }

    /// (∫P, ∫y, ∫y²) over [s0, s1], from the sines and cosines `[sin θ1, sin θ2]`,
    /// `[cos θ1, cos θ2]` and the motion (y, v) at both ends.
    #[inline(always)]
    pub(crate) fn increments(
        &self,
        span: (f64, f64),
        trig: ((F2, F2), (F2, F2)),
        start: (f64, f64),
        end: (f64, f64),
    ) -> (f64, f64, f64) {
        let len = span.1 - span.0;
        let ((sn0, cs0), (sn1, cs1)) = trig;
        let ((y0, v0), (y1, v1)) = (start, end);
        let (dy, dv) = (y1 - y0, v1 - v0);
        // ∫r = p0 len + (c Δsin θ2 - d Δcos θ2)/ν.
        let ds2 = sn1.hi() - sn0.hi();
        let dc2 = cs1.hi() - cs0.hi();
        let int_r = self.p0 * len + (self.c * ds2 - self.d * dc2) * self.inv_nu;
        let int_y = (int_r - dv) * self.inv_omega2;
        let int_y2 =
            self.lin * len + (self.antiderivative(sn1, cs1) - self.antiderivative(sn0, cs0));
        let half_dy2 = 0.5 * dy * (y1 + y0);
        let half_dv2 = 0.5 * dv * (v1 + v0);
        let int_v_acc = (self.k * dy - half_dv2 - self.omega2 * half_dy2) * self.inv_l;
        let [c0, c1, c2, c3] = self.law;
        let energy = self.sign
            * (c0 * half_dy2
                + c1 * (self.gravity * dy + int_v_acc)
                + c2 * self.force * dy
                + c3 * dy);
        (energy, int_y, int_y2)
    }
}

/// The lanes `[sin θ1, sin θ2]`, `[cos θ1, cos θ2]` of a segment's angles at `s`: from the
/// cache when it holds `s`, else computed (the doubles [`SlideSegment::motion`] uses).
pub(crate) fn angles_at(seg: &SlideSegment, cache: &TrigCache, s: f64) -> (F2, F2) {
    if cache.holds(s) {
        cached_angles(cache)
    } else if s == 0.0 {
        // The doubles sin_cos gives at +0 and -0 (a slide's start).
        (F2::splat(s), F2::splat(1.0))
    } else {
        let ((s1, c1), (s2, c2)) = seg.angles(s);
        (F2::new(s1, s2), F2::new(c1, c2))
    }
}

/// [`SlideSegment::motion`] at `s` and the lanes of the angles it was evaluated with.
pub(crate) fn motion_with_angles(seg: &SlideSegment, s: f64) -> (Motion, (F2, F2)) {
    let (t1, t2) = seg.angles(s);
    let angles = (F2::new(t1.0, t2.0), F2::new(t1.1, t2.1));
    (seg.motion_trig(s, t1, t2), angles)
}

/// The lanes of a [`TrigCache`] as they are now.
fn cached_angles(cache: &TrigCache) -> (F2, F2) {
    (F2::load(&cache.sin), F2::load(&cache.cos))
}
