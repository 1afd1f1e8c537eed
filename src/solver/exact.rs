//! Closed-form motion in one sliding mode: `ÿ + Ω² y = r(s)`, r a [`Signal`].
//!
//! `y(s) = y0 cos Ωs + v0 sin Ωs / Ω + y_poly(s) + c K_c(s) + d K_s(s)` with the zero-initial
//! responses to the polynomial and harmonic parts written so that they stay accurate at and
//! near the resonance ω = Ω (sinc forms instead of `1/(Ω² - ω²)`).

use serde::{Deserialize, Serialize};

use super::pair::F2;
use super::signal::Signal;
use super::trig::{sin_cos, sin_cos2};

/// The last sines and cosines a segment evaluation used, for advancing them by rotation on a
/// uniform grid. Part of the solver state (so that a restored state continues bit-identically).
/// Held as the lanes of the two angles (`sin = [sin θ1, sin θ2]`, ...), so that one grid step
/// loads and stores whole vectors; serialized as the (sin, cos) pairs of each angle.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(from = "TrigCacheRecord", into = "TrigCacheRecord")]
pub struct TrigCache {
    s: f64,
    step: f64,
    sin: [f64; 2],
    cos: [f64; 2],
    /// The rotation by the cached step, sines and cosines of k1 step, k2 step.
    step_sin: [f64; 2],
    step_cos: [f64; 2],
    rotations: u32,
    valid: bool,
    rotation_valid: bool,
}

/// The serialized form of [`TrigCache`]: each angle's (sin, cos) and step rotation.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct TrigCacheRecord {
    s: f64,
    step: f64,
    t1: (f64, f64),
    t2: (f64, f64),
    r1: (f64, f64),
    r2: (f64, f64),
    rotations: u32,
    valid: bool,
    rotation_valid: bool,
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

    /// (sin, cos) of angle `k` (0: θ1, 1: θ2).
    #[inline]
    fn angle(&self, k: usize) -> (f64, f64) {
        (self.sin[k], self.cos[k])
    }

    /// Steps of a uniform grid in absolute time differ by rounding (ulp of t): the cached
    /// rotation applies when `step` matches the cached step to 1e-9 relative.
    #[inline]
    fn same_step(&self, step: f64) -> bool {
        self.valid && self.rotation_valid && (step - self.step).abs() <= 1e-9 * self.step.abs()
    }

    /// The sines and cosines of k1 s and k2 s advanced from the last point by rotation, when
    /// `s` follows it by the cached step and fewer than 128 rotations were made since the
    /// last exact evaluation (the rotation error then stays below ~3e-14); the small
    /// difference of the step from the cached one is corrected to second order.
    #[inline]
    fn rotate(&mut self, s: f64, k1: f64, k2: f64) -> Option<((f64, f64), (f64, f64))> {
        let (sn, cs) = self.rotate_lanes(s, F2::new(k1, k2))?;
        Some(((sn.lo(), cs.lo()), (sn.hi(), cs.hi())))
    }

    /// [`TrigCache::rotate`] with both angles side by side: the sines `[sin θ1, sin θ2]` and
    /// the cosines (each lane the same operations, so that they run as one vector).
    #[inline(always)]
    fn rotate_lanes(&mut self, s: f64, k: F2) -> Option<(F2, F2)> {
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
    fn rotate_lanes_within(&mut self, s: f64, k: F2, tolerance: f64) -> Option<(F2, F2)> {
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

/// One sliding segment starting at local time 0 with state (y0, v0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlideSegment {
    /// Ω² = f [1/s²].
    pub omega2: f64,
    omega: f64,
    /// Forcing r(s) [m/s²].
    pub forcing: Signal,
    y0: f64,
    v0: f64,
    /// Particular polynomial solution Y_p and its derivative at 0.
    yp0: f64,
    yp1: f64,
    /// Y_p(s) = Σ q_k s^k.
    particular: [f64; 4],
    inv_omega: f64,
    /// 1/(Ω + ν) of the harmonic part (0 without one).
    inv_sum: f64,
    /// Away from resonance: `y = a1 cos Ωs + b1 sin Ωs + cc cos νs + dd sin νs + Y_p(s)`.
    direct: Option<[f64; 4]>,
    /// Y_p is the constant q0 (q1, q2, q3 all +0): its Horner forms reduce to `q0 + 0`, `q1 + 0`.
    constant_particular: bool,
}

/// What the grid path needs of a segment in the direct form: `y = a1 cos Ωs + b1 sin Ωs +
/// cc cos νs + dd sin νs + Y_p(s)` (a small copy, so that one grid step touches only it and
/// the [`TrigCache`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DirectForm {
    /// The cosine coefficients (a1, cc) and the sine coefficients (b1, dd), each pair laid
    /// out as the lanes of the angles.
    cos_sin: [(f64, f64); 2],
    /// Ω and ν.
    rates: (f64, f64),
    /// Y_p(s) = Σ q_k s^k.
    particular: [f64; 4],
    /// (Y_p, Y_p') when Y_p is constant (the doubles `particular_at` gives at any s ≥ 0).
    constant: Option<(f64, f64)>,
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

/// Position, velocity, acceleration, jerk and its derivative at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// y [m].
    pub y: f64,
    /// ẏ [m/s].
    pub v: f64,
    /// ÿ [m/s²].
    pub a: f64,
    /// d³y/dt³ [m/s³].
    pub j: f64,
    /// d⁴y/dt⁴ [m/s⁴].
    pub s: f64,
    /// cos(νs) of the forcing's harmonic (1 when there is none).
    pub cos_nu: f64,
    /// sin(νs) of the forcing's harmonic (0 when there is none).
    pub sin_nu: f64,
}

impl SlideSegment {
    /// A segment of `ÿ + omega2 y = forcing` from (y0, v0).
    pub fn new(omega2: f64, forcing: Signal, y0: f64, v0: f64) -> Self {
        // Y_p(s) = p(s)/Ω² - p''(s)/Ω⁴, exact for a cubic p.
        let [p0, p1, p2, p3] = forcing.poly;
        let w2 = omega2 * omega2;
        let particular = [
            p0 / omega2 - 2.0 * p2 / w2,
            p1 / omega2 - 6.0 * p3 / w2,
            p2 / omega2,
            p3 / omega2,
        ];
        let omega = omega2.sqrt();
        let nu = forcing.omega;
        // The direct form loses at most a factor 10 to cancellation when |Ω² - ν²| ≥ 0.1 Ω²;
        // closer to resonance the sinc form is used.
        let detuning = omega2 - nu * nu;
        let direct = if !forcing.has_harmonic() {
            Some([y0 - particular[0], (v0 - particular[1]) / omega, 0.0, 0.0])
        } else if detuning.abs() >= 0.1 * omega2 {
            let cc = forcing.cos_amplitude / detuning;
            let dd = forcing.sin_amplitude / detuning;
            Some([
                y0 - particular[0] - cc,
                (v0 - particular[1] - nu * dd) / omega,
                cc,
                dd,
            ])
        } else {
            None
        };
        Self {
            omega2,
            omega,
            forcing,
            y0,
            v0,
            yp0: particular[0],
            yp1: particular[1],
            particular,
            inv_omega: 1.0 / omega,
            inv_sum: if forcing.has_harmonic() {
                1.0 / (omega + nu)
            } else {
                0.0
            },
            direct,
            constant_particular: particular[1..].iter().all(|q| q.to_bits() == 0),
        }
    }

    /// Y_p(s) and Y_p'(s) by Horner; for a constant Y_p the same doubles without the steps
    /// (with q1 = q2 = q3 = +0 and s ≥ 0 every Horner step adds +0).
    #[inline(always)]
    fn particular_at(&self, s: f64) -> (f64, f64) {
        let [q0, q1, q2, q3] = self.particular;
        if self.constant_particular {
            (q0 + 0.0, q1 + 0.0)
        } else {
            (
                q0 + s * (q1 + s * (q2 + s * q3)),
                q1 + s * (2.0 * q2 + 3.0 * s * q3),
            )
        }
    }

    /// Position and velocity at local time `s`.
    pub fn state(&self, s: f64) -> (f64, f64) {
        let m = self.motion(s);
        (m.y, m.v)
    }

    /// Rates k1, k2 of the angles θ1 = k1 s, θ2 = k2 s whose sines and cosines the closed
    /// form needs: ½(Ω+ν), ½(Ω−ν) with a harmonic, else ½Ω (θ2 unused).
    fn rates(&self) -> (f64, f64) {
        if self.direct.is_some() {
            (self.omega, self.forcing.omega)
        } else if self.forcing.has_harmonic() {
            (
                0.5 * (self.omega + self.forcing.omega),
                0.5 * (self.omega - self.forcing.omega),
            )
        } else {
            (0.5 * self.omega, 0.0)
        }
    }

    /// (sin, cos) of the angles θ1 = k1 s, θ2 = k2 s (θ2 fixed at 0 without a harmonic).
    #[inline]
    fn angles(&self, s: f64) -> ((f64, f64), (f64, f64)) {
        let (k1, k2) = self.rates();
        if self.forcing.has_harmonic() {
            sin_cos2(k1 * s, k2 * s)
        } else {
            (sin_cos(k1 * s), (0.0, 1.0))
        }
    }

    /// Full motion jet at `s` (acceleration and higher from the equation of motion).
    pub fn motion(&self, s: f64) -> Motion {
        let (t1, t2) = self.angles(s);
        self.motion_trig(s, t1, t2)
    }

    /// [`SlideSegment::motion`], with the sines and cosines advanced by rotation when `s`
    /// follows the previous evaluation by the same step (recomputed exactly every 128th
    /// call, so the rotation error stays below ~3e-14).
    pub fn motion_cached(&self, cache: &mut TrigCache, s: f64) -> Motion {
        let (t1, t2) = self.advance_trig(cache, s);
        self.motion_trig(s, t1, t2)
    }

    /// Position and velocity only, as [`SlideSegment::motion_cached`] (the rest of the jet
    /// can be had later from the cache with [`SlideSegment::motion_from_cache`]).
    #[inline]
    pub fn state_cached(&self, cache: &mut TrigCache, s: f64) -> (f64, f64) {
        // The common case on a uniform grid, kept small enough to inline: the direct form
        // with both angles advanced by rotation (the same arithmetic as `advance_trig`).
        if let Some(form) = self.direct_form() {
            if let Some(state) = form.rotated_state(cache, s, cache.step_tolerance()) {
                return state;
            }
        }
        self.state_cached_general(cache, s)
    }

    /// The direct form's coefficients for [`DirectForm::rotated_state`] (none near resonance).
    #[inline]
    pub(crate) fn direct_form(&self) -> Option<DirectForm> {
        let [a1, b1, cc, dd] = self.direct?;
        let (yp, vp) = self.particular_at(0.0);
        Some(DirectForm {
            cos_sin: [(a1, cc), (b1, dd)],
            rates: (self.omega, self.forcing.omega),
            particular: self.particular,
            constant: self.constant_particular.then_some((yp, vp)),
        })
    }

    /// [`SlideSegment::state_cached`] when the grid rotation does not apply (a new step, the
    /// 128th rotation, the sinc form near resonance).
    #[inline(never)]
    pub(crate) fn state_cached_general(&self, cache: &mut TrigCache, s: f64) -> (f64, f64) {
        let (t1, t2) = self.advance_trig(cache, s);
        match self.direct {
            Some([a1, b1, cc, dd]) => {
                let ((s1, c1), (s2, c2)) = (t1, t2);
                let (yp, vp) = self.particular_at(s);
                let y = a1 * c1 + b1 * s1 + cc * c2 + dd * s2 + yp;
                let v = self.omega * (b1 * c1 - a1 * s1)
                    + self.forcing.omega * (dd * c2 - cc * s2)
                    + vp;
                (y, v)
            }
            None => {
                let m = self.motion_trig(s, t1, t2);
                (m.y, m.v)
            }
        }
    }

    /// The full jet at the cache's last point `s`, without trigonometry.
    pub fn motion_from_cache(&self, cache: &TrigCache, s: f64) -> Option<Motion> {
        cache
            .holds(s)
            .then(|| self.motion_trig(s, cache.angle(0), cache.angle(1)))
    }

    fn advance_trig(&self, cache: &mut TrigCache, s: f64) -> ((f64, f64), (f64, f64)) {
        let (k1, k2) = self.rates();
        if let Some(t) = cache.rotate(s, k1, k2) {
            return t;
        }
        let step = s - cache.s;
        let same_step = cache.same_step(step);
        let (t1, t2) = self.angles(s);
        if cache.valid && step > 0.0 && !same_step {
            // The rotation by the step: the angles of the step itself.
            let (r1, r2) = self.angles(step);
            cache.step_sin = [r1.0, r2.0];
            cache.step_cos = [r1.1, r2.1];
            cache.step = step;
            cache.rotation_valid = true;
        }
        cache.rotations = 0;
        cache.s = s;
        cache.sin = [t1.0, t2.0];
        cache.cos = [t1.1, t2.1];
        cache.valid = true;
        (t1, t2)
    }

    /// The closed form at `s` from (sin, cos) of θ1 and θ2.
    fn motion_trig(&self, s: f64, t1: (f64, f64), t2: (f64, f64)) -> Motion {
        if let Some([a1, b1, cc, dd]) = self.direct {
            let f = &self.forcing;
            let (w, nu) = (self.omega, f.omega);
            let [p0, p1, p2, p3] = f.poly;
            let ((s1, c1), (s2, c2)) = (t1, t2);
            let (yp, vp) = self.particular_at(s);
            let y = a1 * c1 + b1 * s1 + cc * c2 + dd * s2 + yp;
            let v = w * (b1 * c1 - a1 * s1) + nu * (dd * c2 - cc * s2) + vp;
            let (c, d) = (f.cos_amplitude, f.sin_amplitude);
            let h = c * c2 + d * s2;
            let r0 = p0 + s * (p1 + s * (p2 + s * p3)) + h;
            let r1 = p1 + s * (2.0 * p2 + 3.0 * s * p3) + nu * (d * c2 - c * s2);
            let r2 = 2.0 * p2 + 6.0 * s * p3 - nu * nu * h;
            let a = r0 - self.omega2 * y;
            return Motion {
                y,
                v,
                a,
                j: r1 - self.omega2 * v,
                s: r2 - self.omega2 * a,
                cos_nu: c2,
                sin_nu: s2,
            };
        }
        let w = self.omega;
        let f = &self.forcing;
        let [p0, p1, p2, p3] = f.poly;
        let mut r = [
            p0 + s * (p1 + s * (p2 + s * p3)),
            p1 + s * (2.0 * p2 + 3.0 * s * p3),
            2.0 * p2 + 6.0 * s * p3,
        ];
        let [q0, q1, q2, q3] = self.particular;
        let yp = q0 + s * (q1 + s * (q2 + s * q3));
        let yp1 = q1 + s * (2.0 * q2 + 3.0 * s * q3);
        let mut phase = (1.0, 0.0);
        let (sin_ws, cos_ws, one_minus_cos, harmonic) = if f.has_harmonic() {
            let nu = f.omega;
            let (sp, cp) = t1;
            let half_diff = 0.5 * (w - nu) * s;
            let (sm, cm) = t2;
            let snc = if half_diff.abs() < 1e-4 {
                1.0 - half_diff * half_diff / 6.0
            } else {
                sm / half_diff
            };
            let sin_ws = sp * cm + cp * sm;
            let cos_ws = cp * cm - sp * sm;
            let sin_nu = sp * cm - cp * sm;
            let cos_nu = cp * cm + sp * sm;
            phase = (cos_nu, sin_nu);
            // K_c = (cos νs - cos Ωs)/(Ω² - ν²), K_c' = (Ω sin Ωs - ν sin νs)/(Ω² - ν²)
            let kc = s * sp * snc * self.inv_sum;
            let kc1 = (w * s * cp * snc + sin_nu) * self.inv_sum;
            // K_s = (Ω sin νs - ν sin Ωs)/(Ω(Ω² - ν²)), K_s' = ν K_c
            let ks = (sin_ws - w * s * cp * snc) * self.inv_sum * self.inv_omega;
            let (c, d) = (f.cos_amplitude, f.sin_amplitude);
            r[0] += c * cos_nu + d * sin_nu;
            r[1] += nu * (-c * sin_nu + d * cos_nu);
            r[2] -= nu * nu * (c * cos_nu + d * sin_nu);
            let hy = c * kc + d * ks;
            let hv = c * kc1 + d * nu * kc;
            (sin_ws, cos_ws, 1.0 - cos_ws, (hy, hv))
        } else {
            let (sh, ch) = t1;
            let omc = 2.0 * sh * sh;
            (2.0 * sh * ch, 1.0 - omc, omc, (0.0, 0.0))
        };
        let y = self.y0 * cos_ws
            + (self.v0 - self.yp1) * sin_ws * self.inv_omega
            + (yp - self.yp0)
            + self.yp0 * one_minus_cos
            + harmonic.0;
        let v = -self.y0 * w * sin_ws
            + self.v0 * cos_ws
            + (yp1 - self.yp1)
            + self.yp0 * w * sin_ws
            + self.yp1 * one_minus_cos
            + harmonic.1;
        let a = r[0] - self.omega2 * y;
        let j = r[1] - self.omega2 * v;
        Motion {
            y,
            v,
            a,
            j,
            s: r[2] - self.omega2 * a,
            cos_nu: phase.0,
            sin_nu: phase.1,
        }
    }

    /// The motion jet at s = 0, without trigonometry.
    pub fn initial_motion(&self) -> Motion {
        let f = &self.forcing;
        let r = [
            f.poly[0] + f.cos_amplitude,
            f.poly[1] + f.omega * f.sin_amplitude,
            2.0 * f.poly[2] - f.omega * f.omega * f.cos_amplitude,
        ];
        let a = r[0] - self.omega2 * self.y0;
        Motion {
            y: self.y0,
            v: self.v0,
            a,
            j: r[1] - self.omega2 * self.v0,
            s: r[2] - self.omega2 * a,
            cos_nu: 1.0,
            sin_nu: 0.0,
        }
    }

    /// Bounds of |ÿ|, |d³y/dt³| and |d⁴y/dt⁴| over [0, h] (for certified event location),
    /// from the energy bound `sqrt(v² + Ω² ỹ²) ≤ sqrt(v0² + Ω² ỹ0²) + h max|r̃|` about
    /// ỹ = y - p0/Ω².
    pub fn motion_bounds(&self, h: f64) -> (f64, f64, f64) {
        self.motion_bounds_from(&self.initial_motion(), 0.0, h)
    }

    /// [`SlideSegment::motion_bounds`] over the window `[s0, s0 + h]`, `at` being the motion
    /// at s0.
    pub fn motion_bounds_from(&self, at: &Motion, s0: f64, h: f64) -> (f64, f64, f64) {
        let b = self.forcing.bounds_from(s0, h, true);
        let w = self.omega;
        let [p0, p1, p2, p3] = self.forcing.poly;
        let c = p0 + s0 * (p1 + s0 * (p2 + s0 * p3));
        let yt0 = at.y - c / self.omega2;
        let energy = (at.v * at.v + self.omega2 * yt0 * yt0).sqrt() + h * b[0];
        let acc = b[0] + w * energy;
        let (mut amax, mut jmax, mut smax) =
            (acc, b[1] + self.omega2 * energy, b[2] + self.omega2 * acc);
        if let Some([a1, b1, cc, dd]) = self.direct {
            // Term by term from the direct form: y = a1 cos Ωs + b1 sin Ωs + cc cos νs +
            // dd sin νs + Y_p(s), Y_p cubic.
            let hom = (a1 * a1 + b1 * b1).sqrt();
            let har = (cc * cc + dd * dd).sqrt();
            let nu = self.forcing.omega.abs();
            let q = self.particular;
            let reach = s0.abs() + h;
            amax = amax.min(
                self.omega2 * hom + nu * nu * har + 2.0 * q[2].abs() + 6.0 * q[3].abs() * reach,
            );
            jmax = jmax.min(self.omega2 * w * hom + nu * nu * nu * har + 6.0 * q[3].abs());
            smax = smax.min(self.omega2 * self.omega2 * hom + nu * nu * nu * nu * har);
        }
        (amax, jmax, smax)
    }
}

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
    p0: f64,
    c: f64,
    d: f64,
    inv_nu: f64,
    inv_omega2: f64,
    omega2: f64,
    /// ∫y² = `lin` (s1 - s0) + G(s1) - G(s0), G's coefficients of
    /// [sin 2θ1, sin 2θ2], [cos 2θ1, cos 2θ2], [sin θ1, sin θ2], [cos θ1, cos θ2],
    /// [sin(θ1-θ2), sin(θ1+θ2)], [cos(θ1-θ2), cos(θ1+θ2)].
    lin: f64,
    g_double_sin: [f64; 2],
    g_double_cos: [f64; 2],
    g_sin: [f64; 2],
    g_cos: [f64; 2],
    g_mixed_sin: [f64; 2],
    g_mixed_cos: [f64; 2],
    /// Friction power P = sign v (law · [y, g + Ÿ_s, F, 1]).
    sign: f64,
    law: [f64; 4],
    gravity: f64,
    force: f64,
    /// l Ÿ_s = k - r.
    k: f64,
    inv_l: f64,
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
            k: seg.forcing.poly[0] + l * acc.poly[0],
            inv_l: 1.0 / l,
        })
    }

    /// G(s) of ∫y² from (sin, cos) of θ1, θ2 as lanes.
    #[inline(always)]
    fn antiderivative(&self, sn: F2, cs: F2) -> f64 {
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
    } else {
        let ((s1, c1), (s2, c2)) = seg.angles(s);
        (F2::new(s1, s2), F2::new(c1, c2))
    }
}

/// The lanes of a [`TrigCache`] as they are now (for the grid path).
pub(crate) fn cached_angles(cache: &TrigCache) -> (F2, F2) {
    (F2::load(&cache.sin), F2::load(&cache.cos))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫f over [a, b] by 6-point Gauss–Legendre on `n` panels (the reference quadrature).
    fn gauss(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        const X: [f64; 3] = [
            0.238_619_186_083_197,
            0.661_209_386_466_265,
            0.932_469_514_203_152,
        ];
        const W: [f64; 3] = [
            0.467_913_934_572_691,
            0.360_761_573_048_139,
            0.171_324_492_379_170,
        ];
        let h = (b - a) / n as f64;
        let mut sum = 0.0;
        for k in 0..n {
            let mid = a + (k as f64 + 0.5) * h;
            for (x, w) in X.iter().zip(W) {
                sum += w * (f(mid - 0.5 * h * x) + f(mid + 0.5 * h * x));
            }
        }
        0.5 * h * sum
    }

    #[test]
    fn closed_form_statistics_match_quadrature() {
        let mut uniform = crate::solver::test_uniform(0x9e37_79b9_7f4a_7c15_u64);
        let mut checked = 0;
        for case in 0..200 {
            let omega2 = 2000.0 + 20_000.0 * uniform();
            let nu = if case % 5 == 0 {
                0.0
            } else {
                10.0 + 200.0 * uniform()
            };
            let l = 0.5 + uniform();
            let (acc_c, acc_d) = (30.0 * (uniform() - 0.5), 30.0 * (uniform() - 0.5));
            let acc = Signal {
                omega: nu,
                cos_amplitude: if nu > 0.0 { acc_c } else { 0.0 },
                sin_amplitude: if nu > 0.0 { acc_d } else { 0.0 },
                poly: [2.0 * (uniform() - 0.5), 0.0, 0.0, 0.0],
            };
            let force = Signal::constant(1e3 * (uniform() - 0.5));
            let (e, k0) = (1e-4, -9.0 + uniform());
            // r = -l acc + e F + k0, as the simulator's mode forcing.
            let mut r = Signal::combine(-l, &acc, e, &force);
            r.poly[0] += k0;
            let seg =
                SlideSegment::new(omega2, r, 0.01 * (uniform() - 0.5), 0.2 * (uniform() - 0.5));
            let sign = if uniform() < 0.5 { 1.0 } else { -1.0 };
            let law = [
                1e5 * uniform(),
                50.0 * uniform(),
                0.1 * uniform(),
                10.0 * uniform(),
            ];
            let g = 9.81;
            let Some(stats) = SlideStatistics::new(&seg, &acc, &force, l, &law, g, sign) else {
                continue;
            };
            let (s0, s1) = (0.3 * uniform(), 0.3 * uniform() + 0.05 * uniform());
            let (s0, s1) = (s0.min(s1), s0.max(s1) + 1e-3);
            let angles = |s: f64| angles_at(&seg, &TrigCache::default(), s);
            let m0 = seg.motion(s0);
            let m1 = seg.motion(s1);
            let (ep, iy, iy2) = stats.increments(
                (s0, s1),
                (angles(s0), angles(s1)),
                (m0.y, m0.v),
                (m1.y, m1.v),
            );
            let n = 400;
            let power = |s: f64| {
                let m = seg.motion(s);
                let q = g + acc.value(s);
                sign * m.v * crate::model::ModeCoefficients::eval(&law, m.y, q, force.poly[0])
            };
            let refs = [
                gauss(power, s0, s1, n),
                gauss(|s| seg.motion(s).y, s0, s1, n),
                gauss(|s| seg.motion(s).y.powi(2), s0, s1, n),
            ];
            // Scales: the integrals of the absolute integrands.
            let scales = [
                gauss(|s| power(s).abs(), s0, s1, n),
                gauss(|s| seg.motion(s).y.abs(), s0, s1, n),
                refs[2],
            ];
            for ((got, want), scale) in [ep, iy, iy2].iter().zip(refs).zip(scales) {
                assert!(
                    (got - want).abs() <= 1e-11 * scale,
                    "case {case}: {got:e} vs quadrature {want:e} (scale {scale:e})"
                );
            }
            checked += 1;
        }
        assert!(checked > 150, "only {checked} cases in the direct form");
    }
}
