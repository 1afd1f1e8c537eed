//! The rotation cache of a slide's two angles on a uniform grid.

use super::*;

/// The last sines and cosines a segment evaluation used, for advancing them by rotation on a
/// uniform grid. Part of the solver state (so that a restored state continues bit-identically).
/// Held as the lanes of the two angles (`sin = [sin θ1, sin θ2]`, ...), so that one grid step
/// loads and stores whole vectors; serialized as the (sin, cos) pairs of each angle.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(from = "TrigCacheRecord", into = "TrigCacheRecord")]
pub struct TrigCache {
    pub(super) s: f64,
    pub(super) step: f64,
    pub(super) sin: [f64; 2],
    pub(super) cos: [f64; 2],
    /// The rotation by the cached step, sines and cosines of k1 step, k2 step.
    pub(super) step_sin: [f64; 2],
    pub(super) step_cos: [f64; 2],
    pub(super) rotations: u32,
    pub(super) valid: bool,
    pub(super) rotation_valid: bool,
}

/// The serialized form of [`TrigCache`]: each angle's (sin, cos) and step rotation.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub(super) struct TrigCacheRecord {
    pub(super) s: f64,
    pub(super) step: f64,
    pub(super) t1: (f64, f64),
    pub(super) t2: (f64, f64),
    pub(super) r1: (f64, f64),
    pub(super) r2: (f64, f64),
    pub(super) rotations: u32,
    pub(super) valid: bool,
    pub(super) rotation_valid: bool,
}

impl From<TrigCacheRecord> for TrigCache {
    fn from(r: TrigCacheRecord) -> Self {
        Self {
            s: r.s,
            step: r.step,
            sin: [r.t1.0, r.t2.0],
            cos: [r.t1.1, r.t2.1],
            step_sin: [r.r1.0, r.r2.0],
            step_cos: [r.r1.1, r.r2.1],
            rotations: r.rotations,
            valid: r.valid,
            rotation_valid: r.rotation_valid,
        }
    }
}

impl From<TrigCache> for TrigCacheRecord {
    fn from(c: TrigCache) -> Self {
        Self {
            s: c.s,
            step: c.step,
            t1: (c.sin[0], c.cos[0]),
            t2: (c.sin[1], c.cos[1]),
            r1: (c.step_sin[0], c.step_cos[0]),
            r2: (c.step_sin[1], c.step_cos[1]),
            rotations: c.rotations,
            valid: c.valid,
            rotation_valid: c.rotation_valid,
        }
    }
}

impl TrigCache {
    /// True when the cache holds the angles at local time `s`.
    #[inline]
    pub(crate) fn holds(&self, s: f64) -> bool {
        self.valid && self.s == s
    }

    /// The lanes `[sin θ1, sin θ2]`, `[cos θ1, cos θ2]` as they are now.
    #[inline]
    pub(crate) fn lanes(&self) -> ([f64; 2], [f64; 2]) {
        (self.sin, self.cos)
    }

    /// (sin, cos) of angle `k` (0: θ1, 1: θ2).
    #[inline]
    pub(super) fn angle(&self, k: usize) -> (f64, f64) {
        (self.sin[k], self.cos[k])
    }

    /// Steps of a uniform grid in absolute time differ by rounding (ulp of t): the cached
    /// rotation applies when `step` matches the cached step to 1e-9 relative.
    #[inline]
    pub(super) fn same_step(&self, step: f64) -> bool {
        self.valid && self.rotation_valid && (step - self.step).abs() <= 1e-9 * self.step.abs()
    }

    /// The sines and cosines of k1 s and k2 s advanced from the last point by rotation, when
    /// `s` follows it by the cached step and fewer than 128 rotations were made since the
    /// last exact evaluation (the rotation error then stays below ~3e-14); the small
    /// difference of the step from the cached one is corrected to second order.
    #[inline]
    pub(super) fn rotate(&mut self, s: f64, k1: f64, k2: f64) -> Option<((f64, f64), (f64, f64))> {
        let (sn, cs) = self.rotate_lanes(s, F2::new(k1, k2))?;
        Some(((sn.lo(), cs.lo()), (sn.hi(), cs.hi())))
    }

    /// [`TrigCache::rotate`] with both angles side by side: the sines `[sin θ1, sin θ2]` and
    /// the cosines (each lane the same operations, so that they run as one vector).
    #[inline(always)]
    pub(super) fn rotate_lanes(&mut self, s: f64, k: F2) -> Option<(F2, F2)> {
        self.rotate_lanes_within(s, k, self.step_tolerance())
    }

    /// The tolerance of [`TrigCache::same_step`] on the difference of a step from the cached
    /// one, -1 (nothing matches) while no rotation is cached. Changes only when the closed
    /// form is evaluated off the rotation.
    #[inline]
    pub(crate) fn step_tolerance(&self) -> f64 {
        if self.valid && self.rotation_valid {
            1e-9 * self.step.abs()
        } else {
            -1.0
        }
    }

    /// [`TrigCache::rotate_lanes`] with its [`TrigCache::step_tolerance`] given.
    #[inline(always)]
    pub(super) fn rotate_lanes_within(
        &mut self,
        s: f64,
        k: F2,
        tolerance: f64,
    ) -> Option<(F2, F2)> {
        let step = s - self.s;
        let same_step = (step - self.step).abs() <= tolerance;
        if !(same_step && self.rotations < 128) {
            return None;
        }
        // The sines and cosines are loaded and stored as whole vectors (each load is forwarded
        // from the previous step's store of the same vector).
        let (sn, cs) = (F2::load(&self.sin), F2::load(&self.cos));
        let (rs, rc) = (F2::load(&self.step_sin), F2::load(&self.step_cos));
        // One rotation by the cached step corrected by the small difference e = k d (sin e ≈ e,
        // cos e ≈ 1 - e²/2): `rot((a, b), (c, d)) = (a d + b c, b d - a c)` for (sin, cos).
        // The correction is applied to the step's rotation, off the chain of the angles.
        let e = k * F2::splat(step - self.step);
        let ec = F2::splat(1.0) - F2::splat(0.5) * e * e;
        let (rs, rc) = (rs * ec + rc * e, rc * ec - rs * e);
        let sn2 = sn * rc + cs * rs;
        let cs2 = cs * rc - sn * rs;
        self.rotations += 1;
        self.s = s;
        sn2.store(&mut self.sin);
        cs2.store(&mut self.cos);
        Some((sn2, cs2))
    }
}
