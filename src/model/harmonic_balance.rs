//! First-order harmonic balance of the two-mode equation (eqs 14–19, 23) and the vibration
//! isolation rate (eq 22).
//!
//! With `y = Y cos φ`, `φ = ψτ + θ`, the velocity is `ẏ = -Yψ sin φ` (eq 17 prints cos), so the
//! down mode holds for φ ∈ (0, π) and the up mode for φ ∈ (π, 2π). Galerkin projection on
//! cos φ and sin φ gives (18a, 18b):
//! `Y (f⁺ + f⁻ - 2ψ²) = aψ² (l⁺ + l⁻) cos θ`,
//! `aψ² π (l⁺ + l⁻) sin θ = -4 (l⁺ - l⁻ + h⁺ - h⁻)`,
//! hence eq (19a) and `θ = -arcsin(4Δ / (π a ψ² (l⁺ + l⁻)))` — eq (19b) lacks the minus sign
//! that eq (23b) has.

use serde::{Deserialize, Serialize};

use super::{Coefficients, Parameters};

/// The harmonic-balance solution for one excitation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HarmonicBalance {
    /// Nondimensional amplitude y of eq (19a), ≥ 0.
    pub amplitude: f64,
    /// Phase θ [rad] of `y(τ) = amplitude · cos(ψτ + θ)` relative to the excitation cos(ψτ).
    pub phase: f64,
    /// Physical amplitude of Y_b [m] = amplitude · g/ω0².
    pub amplitude_m: f64,
    /// Isolation rate (eq 22) of the harmonic-balance solution [dB].
    pub isolation_rate_db: f64,
}

impl HarmonicBalance {
    /// Solves eq (19) for nondimensional amplitude `a` and frequency ratio `psi`; `None` when
    /// the excitation is too weak for a sliding periodic solution (radicand ≤ 0, the system
    /// sticks) or at the resonance ψ² = (f⁺ + f⁻)/2.
    pub fn solve(p: &Parameters, c: &Coefficients, a: f64, psi: f64) -> Option<Self> {
        let (fp, hp, lp) = c.up.nondimensional(p);
        let (fm, hm, lm) = c.down.nondimensional(p);
        let delta = lp - lm + hp - hm;
        let forcing = a * (lp + lm) * psi * psi;
        let sin_theta = -4.0 * delta / (std::f64::consts::PI * forcing);
        if sin_theta.is_nan() || sin_theta.abs() >= 1.0 {
            return None;
        }
        let cos_theta = (1.0 - sin_theta * sin_theta).sqrt();
        let detuning = fp + fm - 2.0 * psi * psi;
        if detuning == 0.0 || !detuning.is_finite() {
            return None;
        }
        // Y·detuning = forcing·cos θ: below resonance θ ∈ (-π/2, π/2), above it the response
        // is in antiphase (θ + π) with the same positive amplitude.
        let signed = forcing * cos_theta / detuning;
        let (amplitude, phase) = if signed >= 0.0 {
            (signed, sin_theta.asin())
        } else {
            (-signed, std::f64::consts::PI - sin_theta.asin())
        };
        let scale = p.gravity * p.bolster_mass / p.bolster_spring_stiffness;
        Some(Self {
            amplitude,
            phase,
            amplitude_m: amplitude * scale,
            isolation_rate_db: isolation_rate_db(amplitude / std::f64::consts::SQRT_2, a, psi),
        })
    }
}

/// Vibration isolation rate T_s = 20 log10(y_rms / (aψ²/√2)) [dB] (eq 22), from the RMS of the
/// nondimensional response `y_rms`.
pub fn isolation_rate_db(y_rms: f64, a: f64, psi: f64) -> f64 {
    let db = 20.0 * (y_rms / (a * psi * psi / std::f64::consts::SQRT_2)).log10();
    // Within ±300 dB (a ratio of 1e15 either way, beyond anything measurable): also where the
    // ratio under- or overflows (a motionless response; an excitation amplitude or frequency
    // so small that a ψ² rounds to 0), and 0/0 (NaN) counts as motionless.
    if db.is_nan() {
        -MAX_ISOLATION_RATE_DB
    } else {
        db.clamp(-MAX_ISOLATION_RATE_DB, MAX_ISOLATION_RATE_DB)
    }
}

/// The largest |isolation rate| reported [dB].
pub const MAX_ISOLATION_RATE_DB: f64 = 300.0;
