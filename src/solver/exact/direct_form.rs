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
