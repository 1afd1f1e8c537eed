//! Pieces shared by the vehicle FMU adapters.

use fmi_core::variables::{unit, Unit, METRE, RADIAN};

/// Unit definitions of the vehicle FMUs.
pub static UNITS: [Unit; 13] = [
    unit("kg", (1, 0, 0)),
    unit("kg.m2", (1, 2, 0)),
    METRE,
    unit("m/s", (0, 1, -1)),
    unit("m/s2", (0, 1, -2)),
    unit("N", (1, 1, -2)),
    unit("N/m", (1, 0, -2)),
    unit("N.s/m", (1, 0, -1)),
    unit("J", (1, 2, -2)),
    unit("Hz", (0, 0, -1)),
    RADIAN,
    Unit {
        name: "rad/s",
        base: (0, 0, -1),
        extra: r#"rad="1""#,
        display: &[],
    },
    Unit {
        name: "rad/s2",
        base: (0, 0, -2),
        extra: r#"rad="1""#,
        display: &[],
    },
];

/// Magnitude limits of the vehicle models (the ranges of the friction-wedge model, see its
/// `model::limits`): within them the arithmetic neither overflows nor loses its precision and
/// one step's work is bounded; they span every real wagon by orders of magnitude.
pub mod limits {
    /// Masses [kg].
    pub const MASS: (f64, f64) = (1e-6, 1e9);
    /// Moments of inertia [kg m²].
    pub const INERTIA: (f64, f64) = (1e-9, 1e12);
    /// Stiffnesses [N/m].
    pub const STIFFNESS: (f64, f64) = (1e-3, 1e12);
    /// Damping coefficients [N s/m].
    pub const DAMPING: (f64, f64) = (0.0, 1e12);
    /// Lengths [m] (spacings, |initial displacement|, |displacement inputs|).
    pub const LENGTH: (f64, f64) = (1e-6, 1e3);
    /// Largest gravitational acceleration [m/s²].
    pub const MAX_GRAVITY: f64 = 1e3;
    /// Largest rate of any motion (natural angular frequencies, damping rates) [1/s].
    pub const MAX_RATE: f64 = 1e5;
    /// Largest |velocity| [m/s].
    pub const MAX_VELOCITY: f64 = LENGTH.1 * MAX_RATE;
    /// Half-periods of the fastest motion one step may span (the work limit of a step).
    pub const MAX_HALF_PERIODS_PER_STEP: f64 = 1e5;

    /// `v` within `[lo, hi]`, else a message naming the variable and its range.
    pub fn within(name: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<(), String> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(format!(
                "{name} = {v} is invalid: valid is {lo:e} ≤ {name} ≤ {hi:e} {unit}"
            ))
        }
    }

    /// |v| ≤ `max`, else a message naming the variable and its range.
    pub fn magnitude(name: &str, v: f64, max: f64, unit: &str) -> Result<(), String> {
        if v.is_finite() && v.abs() <= max {
            Ok(())
        } else {
            Err(format!(
                "{name} = {v} is invalid: valid is |{name}| ≤ {max:e} {unit}"
            ))
        }
    }
}
