//! Time signals the solver integrates exactly: a harmonic plus a cubic polynomial.

use serde::{Deserialize, Serialize};

use super::trig::sin_cos;

/// `c cos(ω s) + d sin(ω s) + p0 + p1 s + p2 s² + p3 s³` in a local time `s` [s].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Signal {
    /// Angular frequency ω of the harmonic part [rad/s] (0 when there is none).
    pub omega: f64,
    /// Cosine amplitude c.
    pub cos_amplitude: f64,
    /// Sine amplitude d.
    pub sin_amplitude: f64,
    /// Polynomial coefficients p0..p3 (of s^k, not of s^k/k!).
    pub poly: [f64; 4],
}

/// Value and first three time derivatives of a signal at one instant.
pub type Jet = [f64; 4];

impl Signal {
    /// A constant.
    pub fn constant(v: f64) -> Self {
        Self {
            poly: [v, 0.0, 0.0, 0.0],
            ..Self::default()
        }
    }

    /// True when the signal has a harmonic part.
    #[inline]
    pub fn has_harmonic(&self) -> bool {
        self.omega != 0.0 && (self.cos_amplitude != 0.0 || self.sin_amplitude != 0.0)
    }

    /// `a·self + b·other`; both must share ω or have no harmonic part.
    pub fn combine(a: f64, x: &Signal, b: f64, y: &Signal) -> Signal {
        let omega = if x.has_harmonic() { x.omega } else { y.omega };
        let mut poly = [0.0; 4];
        for (k, p) in poly.iter_mut().enumerate() {
            *p = a * x.poly[k] + b * y.poly[k];
        }
        Signal {
            omega,
            cos_amplitude: a * x.cos_amplitude + b * y.cos_amplitude,
            sin_amplitude: a * x.sin_amplitude + b * y.sin_amplitude,
            poly,
        }
    }

    /// The same signal with its time origin moved to `s0` (exact Taylor shift, rotated harmonic).
    pub fn shifted(&self, s0: f64) -> Signal {
        let [p0, p1, p2, p3] = self.poly;
        let poly = [
            p0 + s0 * (p1 + s0 * (p2 + s0 * p3)),
            p1 + s0 * (2.0 * p2 + 3.0 * s0 * p3),
            p2 + 3.0 * s0 * p3,
            p3,
        ];
        let (c, d) = if self.has_harmonic() {
            let (sn, cs) = sin_cos(self.omega * s0);
            (
                self.cos_amplitude * cs + self.sin_amplitude * sn,
                -self.cos_amplitude * sn + self.sin_amplitude * cs,
            )
        } else {
            (0.0, 0.0)
        };
        Signal {
            omega: self.omega,
            cos_amplitude: c,
            sin_amplitude: d,
            poly,
        }
    }

    /// Value and derivatives 1..3 at `s`.
    pub fn jet(&self, s: f64) -> Jet {
        let (sn, cs) = if s == 0.0 || !self.has_harmonic() {
            (0.0, 1.0)
        } else {
            sin_cos(self.omega * s)
        };
        self.jet_at_phase(s, cs, sn)
    }

    /// Value and derivatives at `s` given the harmonic phase `(cos ωs, sin ωs)`.
    pub fn jet_at_phase(&self, s: f64, cos: f64, sin: f64) -> Jet {
        let [p0, p1, p2, p3] = self.poly;
        let mut j = [
            p0 + s * (p1 + s * (p2 + s * p3)),
            p1 + s * (2.0 * p2 + 3.0 * s * p3),
            2.0 * p2 + 6.0 * s * p3,
            6.0 * p3,
        ];
        if self.has_harmonic() {
            let w = self.omega;
            let hc = self.cos_amplitude * cos + self.sin_amplitude * sin;
            let hs = -self.cos_amplitude * sin + self.sin_amplitude * cos;
            j[0] += hc;
            j[1] += w * hs;
            j[2] -= w * w * hc;
            j[3] -= w * w * w * hs;
        }
        j
    }

    /// Bounds as [`Signal::bounds`] over the window `[s0, s0 + h]`; with `without_constant`
    /// the value at s0 of the polynomial is left out of the k = 0 bound.
    pub fn bounds_from(&self, s0: f64, h: f64, without_constant: bool) -> [f64; 4] {
        let [p0, p1, p2, p3] = self.poly;
        let shifted = Signal {
            poly: [
                p0 + s0 * (p1 + s0 * (p2 + s0 * p3)),
                p1 + s0 * (2.0 * p2 + 3.0 * s0 * p3),
                p2 + 3.0 * s0 * p3,
                p3,
            ],
            ..*self
        };
        shifted.bounds(h, without_constant)
    }

    /// First zero in `[s0, s0 + window]`, relative to s0, of a signal that is a harmonic plus
    /// a constant and non-negative just after s0, in closed form: `k + R cos(ω s - φ)` falls
    /// through zero at `ω s = φ + acos(-k/R) (mod 2π)`. `None` when the closed form does not
    /// apply or is ill-conditioned (a near-tangency, |k/R| > 0.999): search numerically then.
    pub fn harmonic_first_zero(&self, s0: f64, window: f64) -> Option<Option<f64>> {
        if self.poly[1..] != [0.0; 3] || !self.has_harmonic() || self.omega <= 0.0 {
            return None;
        }
        let k = self.poly[0];
        let (c, d) = (self.cos_amplitude, self.sin_amplitude);
        let r = c.hypot(d);
        if k > r {
            return Some(None);
        }
        let rho = -k / r;
        if rho.is_nan() || rho.abs() > 0.999 {
            return None;
        }
        let w = self.omega;
        let phi = d.atan2(c);
        let theta = rho.acos();
        // Smallest s ≥ s0 with ω s = φ + θ + 2π n.
        let tau = std::f64::consts::TAU;
        let target = phi + theta;
        let n = ((w * s0 - target) / tau).ceil();
        let s = (target + n * tau) / w;
        let rel = (s - s0).max(0.0);
        Some((rel <= window).then_some(rel))
    }

    /// Value at `s`.
    pub fn value(&self, s: f64) -> f64 {
        self.jet(s)[0]
    }

    /// Upper bounds of |k-th derivative| (k = 0..3) over `s ∈ [0, h]`, the constant p0 left
    /// out of the k = 0 bound when `without_constant`.
    pub fn bounds(&self, h: f64, without_constant: bool) -> [f64; 4] {
        let a = self.poly.map(f64::abs);
        let amp = if self.has_harmonic() {
            self.cos_amplitude.abs() + self.sin_amplitude.abs()
        } else {
            0.0
        };
        let w = self.omega.abs();
        let p0 = if without_constant { 0.0 } else { a[0] };
        [
            p0 + h * (a[1] + h * (a[2] + h * a[3])) + amp,
            a[1] + h * (2.0 * a[2] + 3.0 * h * a[3]) + amp * w,
            2.0 * a[2] + 6.0 * h * a[3] + amp * w * w,
            6.0 * a[3] + amp * w * w * w,
        ]
    }
}
