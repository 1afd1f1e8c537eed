//! The direct form of a slide, the small copy the grid path evaluates.

use super::*;

/// What the grid path needs of a segment in the direct form: `y = a1 cos Ωs + b1 sin Ωs +
/// cc cos νs + dd sin νs + Y_p(s)` (a small copy, so that one grid step touches only it and
/// the [`TrigCache`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DirectForm {
    /// The cosine coefficients (a1, cc) and the sine coefficients (b1, dd), each pair laid
    /// out as the lanes of the angles.
    pub(super) cos_sin: [(f64, f64); 2],
    /// Ω and ν.
    pub(super) rates: (f64, f64),
    /// Y_p(s) = Σ q_k s^k.
    pub(super) particular: [f64; 4],
    /// (Y_p, Y_p') when Y_p is constant (the doubles `particular_at` gives at any s ≥ 0).
    pub(super) constant: Option<(f64, f64)>,
}

impl DirectForm {
    /// No segment (a placeholder).
    pub(crate) const ZERO: DirectForm = DirectForm {
        cos_sin: [(0.0, 0.0); 2],
        rates: (0.0, 0.0),
        particular: [0.0; 4],
        constant: None,
    };

    /// Bounds of |Y_b| and |Ẏ_b| over local times `0 ≤ s ≤ limit` (the triangle inequality on
    /// the harmonic terms and the particular polynomial; infinite for an unbounded span).
    pub(crate) fn magnitude_bounds(&self, limit: f64) -> (f64, f64) {
        let [(a1, cc), (b1, dd)] = self.cos_sin;
        let (w, nu) = self.rates;
        let l = limit.max(0.0);
        let (yp, vp) = match self.constant {
            Some((y, v)) => (y.abs(), v.abs()),
            None => {
                let [q0, q1, q2, q3] = self.particular.map(f64::abs);
                (
                    q0 + l * (q1 + l * (q2 + l * q3)),
                    q1 + l * (2.0 * q2 + 3.0 * l * q3),
                )
            }
        };
        (
            a1.abs() + b1.abs() + cc.abs() + dd.abs() + yp,
            w.abs() * (a1.abs() + b1.abs()) + nu.abs() * (cc.abs() + dd.abs()) + vp,
        )
    }

    /// Position and velocity at `s` when the cache's angles advance to `s` by rotation
    /// (else `None`, nothing changed): the arithmetic of [`SlideSegment::state_cached`].
    #[inline(always)]
    pub(crate) fn rotated_state(
        &self,
        cache: &mut TrigCache,
        s: f64,
        tolerance: f64,
    ) -> Option<(f64, f64)> {
        let (w, nu) = self.rates;
        let (sn, cs) = cache.rotate_lanes_within(s, F2::new(w, nu), tolerance)?;
        let [(a1, cc), (b1, dd)] = self.cos_sin;
        let (yp, vp) = match self.constant {
            Some(p) => p,
            None => {
                let [q0, q1, q2, q3] = self.particular;
                (
                    q0 + s * (q1 + s * (q2 + s * q3)),
                    q1 + s * (2.0 * q2 + 3.0 * s * q3),
                )
            }
        };
        // y = a1 c1 + b1 s1 + cc c2 + dd s2 + Y_p, v = Ω (b1 c1 - a1 s1) + ν (dd c2 - cc s2) + Y_p'
        // (summed in this order).
        let (a, b) = (F2::new(a1, cc), F2::new(b1, dd));
        let (p, q) = (a * cs, b * sn);
        let wr = F2::new(w, nu) * (b * cs - a * sn);
        let y = p.lo() + q.lo() + p.hi() + q.hi() + yp;
        let v = wr.lo() + wr.hi() + vp;
        Some((y, v))
    }
}

impl SlideSegment {
    /// A lower bound over all local times of an affine law `law · [Y_b, g + Ÿ_s, F, 1]` (a
    /// normal force), or None where the closed form does not give one. It needs the direct
    /// form with a constant particular solution q0, a base acceleration `acc` that is a
    /// harmonic of the forcing's ν plus a constant and a constant external force `force`:
    /// then the law is `K + (harmonic of Ω) + (harmonic of ν)`, at least `K - R_Ω - R_ν`
    /// with each amplitude bounded by the sum of its two coefficients' magnitudes. The bound
    /// is lowered by 1e-6 of the magnitudes of all terms, far beyond their rounding.
    pub(crate) fn affine_lower_bound(
        &self,
        law: &[f64; 4],
        gravity: f64,
        acc: &Signal,
        force: &Signal,
    ) -> Option<f64> {
        let [a1, b1, cc, dd] = self.direct?;
        let constant = |s: &Signal| s.poly[1..].iter().all(|q| *q == 0.0);
        let same_harmonic =
            !acc.has_harmonic() || (self.forcing.has_harmonic() && acc.omega == self.forcing.omega);
        if !(self.constant_particular
            && constant(acc)
            && constant(force)
            && !force.has_harmonic()
            && same_harmonic)
        {
            return None;
        }
        let (ac, as_) = if acc.has_harmonic() {
            (acc.cos_amplitude, acc.sin_amplitude)
        } else {
            (0.0, 0.0)
        };
        let [l0, l1, l2, l3] = *law;
        let (q0, a0, f0) = (self.particular[0], acc.poly[0], force.poly[0]);
        let k = l0 * q0 + l1 * (gravity + a0) + l2 * f0 + l3;
        let r_omega = l0.abs() * (a1.abs() + b1.abs());
        let (nu_c, nu_s) = (l0 * cc + l1 * ac, l0 * dd + l1 * as_);
        let r_nu = nu_c.abs() + nu_s.abs();
        let scale = l0.abs() * (q0.abs() + a1.abs() + b1.abs() + cc.abs() + dd.abs())
            + l1.abs() * (gravity.abs() + a0.abs() + ac.abs() + as_.abs())
            + (l2 * f0).abs()
            + l3.abs();
        let bound = k - r_omega - r_nu - 1e-6 * scale;
        bound.is_finite().then_some(bound)
    }
}
