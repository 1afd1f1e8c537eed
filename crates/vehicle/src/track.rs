//! Vertical track irregularity seen by the four side frames of a wagon on two bogies.
//!
//! Each rail's vertical profile is a sum of cosines with deterministic amplitudes from the FRA
//! track-class PSD (one-sided in the spatial angular frequency Ω [rad/m]),
//! `S(Ω) = k A_v Ω_c² / (Ω² (Ω² + Ω_c²))`, and seeded random phases:
//! `z(x) = w(x) Σ_n sqrt(2 S(Ω_n) ΔΩ) cos(Ω_n x + φ_n)`, with Ω_n spread over the wavelength band
//! (bin midpoints plus a seeded jitter inside each bin, so the profile does not repeat). A C³
//! fade-in `w` over the first metres starts everything at rest. Left and right rails are
//! independent. A side frame rests on the two axles of its bogie: it moves with the mean
//! height of its rail under them, and the rear bogie sees the front bogie's track delayed by
//! the bogie spacing over the speed.

use serde::{Deserialize, Serialize};

use crate::common::limits::{self, within};

/// FRA track-class constants A_v [cm² rad/m] for classes 1..=6 (vertical profile).
pub const FRA_ROUGHNESS: [f64; 6] = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339];
/// FRA break frequency Ω_c [rad/m] (vertical profile).
pub const FRA_BREAK_FREQUENCY: f64 = 0.8245;
/// FRA safety factor k (0.25 in the FRA fits).
pub const FRA_FACTOR: f64 = 0.25;

/// Parameters of the track and of the axle layout (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackParameters {
    /// Running speed V [m/s].
    pub speed: f64,
    /// FRA track class 1..=6.
    pub track_class: i32,
    /// Seed of the phases (and of the in-bin jitter).
    pub seed: i32,
    /// Half the bogie center distance l [m].
    pub bogie_half_spacing: f64,
    /// Half the bogie wheelbase a [m].
    pub half_wheelbase: f64,
    /// Shortest wavelength in the profile [m].
    pub shortest_wavelength: f64,
    /// Longest wavelength in the profile [m].
    pub longest_wavelength: f64,
    /// Number of cosines per rail.
    pub component_count: i32,
    /// Fade-in length at the start of the run [m].
    pub fade_in_distance: f64,
}

impl Default for TrackParameters {
    /// The loaded wagon of docs/vehicle.md at 60 km/h on FRA class 4 track.
    fn default() -> Self {
        Self {
            speed: 60.0 / 3.6,
            track_class: 4,
            seed: 1,
            bogie_half_spacing: 2.705,
            half_wheelbase: 0.914,
            shortest_wavelength: 1.0,
            longest_wavelength: 100.0,
            component_count: 512,
            fade_in_distance: 20.0,
        }
    }
}

impl TrackParameters {
    /// Checks ranges; the message names the FMU variable.
    pub fn validate(&self) -> Result<(), String> {
        // Lengths within the vehicle limits; speeds up to 1 km/s (so a step of the track's
        // shortest wavelength stays a finite rate ≤ 1e9 rad/s: outputs and their derivatives
        // up to order 3 never overflow).
        within("speed", self.speed, (1e-6, 1e3), "m/s")?;
        for (name, v) in [
            ("bogie_half_spacing", self.bogie_half_spacing),
            ("half_wheelbase", self.half_wheelbase),
            ("shortest_wavelength", self.shortest_wavelength),
            ("longest_wavelength", self.longest_wavelength),
        ] {
            within(name, v, limits::LENGTH, "m")?;
        }
        // No fade-in (0), or one of at least the smallest length (its derivatives scale with
        // 1/d^3); any longer one works (a huge one means no irregularity within the run).
        if self.fade_in_distance != 0.0 {
            within(
                "fade_in_distance",
                self.fade_in_distance,
                (limits::LENGTH.0, f64::MAX),
                "m (or 0: no fade-in)",
            )?;
        }
        if !(1..=6).contains(&self.track_class) {
            return Err(format!(
                "track_class = {} is invalid: FRA classes are 1..=6",
                self.track_class
            ));
        }
        if self.longest_wavelength <= self.shortest_wavelength {
            return Err(format!(
                "longest_wavelength = {} must exceed shortest_wavelength = {}",
                self.longest_wavelength, self.shortest_wavelength
            ));
        }
        if !(1..=100_000).contains(&self.component_count) {
            return Err(format!(
                "component_count = {} is invalid: valid is 1..=100000",
                self.component_count
            ));
        }
        if self.half_wheelbase >= self.bogie_half_spacing {
            return Err(format!(
                "half_wheelbase = {} must be less than bogie_half_spacing = {}",
                self.half_wheelbase, self.bogie_half_spacing
            ));
        }
        Ok(())
    }

    /// One-sided PSD of the vertical profile S(Ω) [m²/(rad/m)] of the chosen class.
    pub fn psd(&self, omega: f64) -> f64 {
        let idx = (self.track_class.clamp(1, 6) - 1) as usize;
        let oc2 = FRA_BREAK_FREQUENCY * FRA_BREAK_FREQUENCY;
        // cm² → m².
        1e-4 * FRA_FACTOR * FRA_ROUGHNESS[idx] * oc2 / (omega * omega * (omega * omega + oc2))
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, portable, well-mixed generator.
#[derive(Debug, Clone)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// One rail's cosines: spatial frequency, amplitude, phase.
#[derive(Debug, Clone, PartialEq)]
struct Rail {
    omega: Vec<f64>,
    amplitude: Vec<f64>,
    phase: Vec<f64>,
}

/// The four side frames, in output order.
pub const SIDE_FRAMES: [&str; 4] = ["front_left", "front_right", "rear_left", "rear_right"];

/// Highest time-derivative order served for a side-frame displacement.
pub const MAX_ORDER: usize = 5;

/// The track under the wagon.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    params: TrackParameters,
    rails: [Rail; 2],
}

/// C³ smoothstep 35u⁴ − 84u⁵ + 70u⁶ − 20u⁷ and its derivatives in u (orders 0..=5).
fn smoothstep(u: f64) -> [f64; MAX_ORDER + 1] {
    if u <= 0.0 {
        return [0.0; MAX_ORDER + 1];
    }
    if u >= 1.0 {
        let mut out = [0.0; MAX_ORDER + 1];
        out[0] = 1.0;
        return out;
    }
    let c = [0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0];
    let mut out = [0.0; MAX_ORDER + 1];
    let mut coeffs = c.to_vec();
    for slot in out.iter_mut() {
        *slot = coeffs.iter().rev().fold(0.0, |acc, k| acc * u + k);
        coeffs = coeffs
            .iter()
            .enumerate()
            .skip(1)
            .map(|(i, k)| i as f64 * k)
            .collect();
    }
    out
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

impl Track {
    /// Draws the profile of both rails; validates the parameters.
    pub fn new(params: TrackParameters) -> Result<Self, String> {
        params.validate()?;
        let n = params.component_count as usize;
        let lo = std::f64::consts::TAU / params.longest_wavelength;
        let hi = std::f64::consts::TAU / params.shortest_wavelength;
        let d_omega = (hi - lo) / n as f64;
        let mut rng = SplitMix64(params.seed as i64 as u64);
        let mut rail = || {
            let mut r = Rail {
                omega: Vec::with_capacity(n),
                amplitude: Vec::with_capacity(n),
                phase: Vec::with_capacity(n),
            };
            for i in 0..n {
                let omega = lo + (i as f64 + rng.next_f64()) * d_omega;
                r.omega.push(omega);
                r.amplitude.push((2.0 * params.psd(omega) * d_omega).sqrt());
                r.phase.push(std::f64::consts::TAU * rng.next_f64());
            }
            r
        };
        let left = rail();
        let right = rail();
        Ok(Self {
            params,
            rails: [left, right],
        })
    }

    /// Parameters.
    pub fn params(&self) -> &TrackParameters {
        &self.params
    }

    /// Standard deviation of each rail's profile after the fade-in, sqrt(Σ a_n²/2) [m].
    pub fn standard_deviation(&self) -> f64 {
        let r = &self.rails[0];
        (0.5 * r.amplitude.iter().map(|a| a * a).sum::<f64>()).sqrt()
    }

    /// Rail height and its derivatives in x (orders 0..=5) at track position `x` [m].
    pub fn rail_jet(&self, rail: usize, x: f64) -> [f64; MAX_ORDER + 1] {
        let r = &self.rails[rail.min(1)];
        // g^(m) = Σ a Ω^m cos(Ωx + φ + mπ/2).
        let mut g = [0.0; MAX_ORDER + 1];
        for ((&om, &a), &ph) in r.omega.iter().zip(&r.amplitude).zip(&r.phase) {
            let (s, c) = (om * x + ph).sin_cos();
            let mut f = a;
            let pattern = [c, -s, -c, s];
            for (m, slot) in g.iter_mut().enumerate() {
                *slot += f * pattern[m % 4];
                f *= om;
            }
        }
        let length = self.params.fade_in_distance;
        let start = self.start_position(0);
        let w = if length > 0.0 {
            let mut w = smoothstep((x - start) / length);
            let mut scale = 1.0;
            for slot in w.iter_mut() {
                *slot *= scale;
                scale /= length;
            }
            w
        } else {
            let mut w = [0.0; MAX_ORDER + 1];
            w[0] = if x >= start { 1.0 } else { 0.0 };
            w
        };
        let mut out = [0.0; MAX_ORDER + 1];
        for (n, slot) in out.iter_mut().enumerate() {
            *slot = (0..=n).map(|k| binomial(n, k) * w[k] * g[n - k]).sum();
        }
        out
    }

    /// Track position of an axle at t = 0: the rearmost axle at 0. `axle` 0..4 from the front.
    fn start_position(&self, axle: usize) -> f64 {
        let (l, a) = (self.params.bogie_half_spacing, self.params.half_wheelbase);
        let from_center = [l + a, l - a, -l + a, -l - a];
        from_center[axle.min(3)] + l + a
    }

    /// Vertical displacement of side frame `k` (see [`SIDE_FRAMES`]) and its time derivatives
    /// (orders 0..=5) at time `t` [s] from the start.
    pub fn side_frame_jet(&self, k: usize, t: f64) -> [f64; MAX_ORDER + 1] {
        let bogie = k.min(3) / 2;
        let rail = k % 2;
        let v = self.params.speed;
        let mut out = [0.0; MAX_ORDER + 1];
        for axle in [2 * bogie, 2 * bogie + 1] {
            let x = self.start_position(axle) + v * t;
            let jet = self.rail_jet(rail, x);
            let mut vn = 1.0;
            for (o, j) in out.iter_mut().zip(jet) {
                *o += 0.5 * vn * j;
                vn *= v;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn smoothstep_derivatives_match_differences() {
        let h = 1e-5;
        for u in [0.1, 0.37, 0.5, 0.9] {
            let a = smoothstep(u);
            let (p, m) = (smoothstep(u + h), smoothstep(u - h));
            for o in 0..MAX_ORDER {
                let fd = (p[o] - m[o]) / (2.0 * h);
                assert!(
                    (fd - a[o + 1]).abs() < 1e-4 * (1.0 + a[o + 1].abs()),
                    "{u} {o}"
                );
            }
        }
    }

    #[test]
    fn time_derivatives_match_differences_and_rear_lags_front() {
        let tr = Track::new(TrackParameters::default()).unwrap();
        let h = 1e-6;
        for t in [0.3, 1.7, 4.0] {
            let a = tr.side_frame_jet(1, t);
            let (p, m) = (tr.side_frame_jet(1, t + h), tr.side_frame_jet(1, t - h));
            for o in 0..3 {
                let fd = (p[o] - m[o]) / (2.0 * h);
                assert!(
                    (fd - a[o + 1]).abs() < 1e-5 * (1.0 + a[o + 1].abs()),
                    "{t} {o}"
                );
            }
        }
        let p = tr.params;
        let lag = 2.0 * p.bogie_half_spacing / p.speed;
        let t = 3.0;
        let (front, rear) = (tr.side_frame_jet(0, t)[0], tr.side_frame_jet(2, t + lag)[0]);
        assert!((front - rear).abs() < 1e-12, "{front} {rear}");
        assert_eq!(tr.side_frame_jet(0, 0.0), [0.0; MAX_ORDER + 1]);
    }
}
