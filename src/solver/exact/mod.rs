//! Closed-form motion in one sliding mode: `ÿ + Ω² y = r(s)`, r a [`Signal`].
//!
//! `y(s) = y0 cos Ωs + v0 sin Ωs / Ω + y_poly(s) + c K_c(s) + d K_s(s)` with the zero-initial
//! responses to the polynomial and harmonic parts written so that they stay accurate at and
//! near the resonance ω = Ω (sinc forms instead of `1/(Ω² - ω²)`).

use serde::{Deserialize, Serialize};

use super::pair::F2;
use super::signal::Signal;
use super::trig::{sin_cos, sin_cos2};

mod direct_form;
mod statistics;
#[cfg(test)]
mod tests;
mod trig_cache;

pub(crate) use direct_form::DirectForm;
pub(crate) use statistics::{angles_at, motion_with_angles, SlideStatistics};
pub use trig_cache::TrigCache;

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
