//! Magnitude limits of the model. Within them its double-precision arithmetic neither
//! overflows nor loses its precision, and the work of one call is bounded: the ranges span
//! every real bogie, from the paper's 1:10 laboratory model (0.7 kg bolster, 13.5 Hz) to
//! heavy-haul wagons, by many orders of magnitude each way. Outside them the model breaks
//! down numerically rather than physically (a 1e300 kg bolster has ω0 ≈ 1e-147 rad/s and
//! every output NaN; a 1e300 Hz excitation puts 1e297 periods in a 1 ms step), so such values
//! are refused with their range.

use super::{Coefficients, ModelError, Parameters};

/// Masses M_w, M_b [kg].
pub const MASS: (f64, f64) = (1e-6, 1e9);
/// Spring stiffnesses K_w, K_b [N/m].
pub const STIFFNESS: (f64, f64) = (1e-3, 1e12);
/// Largest gravitational acceleration [m/s²].
pub const MAX_GRAVITY: f64 = 1e3;
/// Largest |length| [m]: spring offsets, excitation amplitude, initial displacement, the
/// side-frame displacement input.
pub const MAX_LENGTH: f64 = 1e3;
/// Natural angular frequencies of the bolster and of both sliding modes, and the largest
/// excitation angular frequency [rad/s]. The upper end bounds the events per unit time.
pub const ANGULAR_FREQUENCY: (f64, f64) = (1e-3, 1e5);
/// Largest |velocity| [m/s]: a length at the highest frequency.
pub const MAX_VELOCITY: f64 = MAX_LENGTH * ANGULAR_FREQUENCY.1;
/// Largest |acceleration| [m/s²].
pub const MAX_ACCELERATION: f64 = MAX_VELOCITY * ANGULAR_FREQUENCY.1;
/// Largest |force| [N]: the largest mass at the largest acceleration.
pub const MAX_FORCE: f64 = MASS.1 * MAX_ACCELERATION;

/// Largest |value| of any quantity of a restored solver state (time, displacement, velocity,
/// the integrals): far beyond what valid parameters and inputs can reach (|Y_b| ≲
/// MAX_FORCE / STIFFNESS.0 = 1e25 m), far below where squares and products overflow.
pub const MAX_STATE: f64 = 1e100;

/// Largest |time − reference time of the input polynomials| of a solver state [s]: far beyond
/// the longest step the work limit allows (1e5 half-periods at 1e-3 rad/s, about 3e8 s), far
/// below where a cubic input at its largest derivatives overflows.
pub const MAX_INPUT_SPAN: f64 = 1e12;

/// `v` within `[lo, hi]`.
pub fn within(
    name: &'static str,
    v: f64,
    (lo, hi): (f64, f64),
    unit: &str,
) -> Result<(), ModelError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(ModelError::invalid(
            name,
            v,
            &format!("{lo:e} ≤ {name} ≤ {hi:e} {unit}"),
        ))
    }
}

/// |v| ≤ `max`.
pub fn magnitude(name: &'static str, v: f64, max: f64, unit: &str) -> Result<(), ModelError> {
    if v.is_finite() && v.abs() <= max {
        Ok(())
    } else {
        Err(ModelError::invalid(
            name,
            v,
            &format!("|{name}| ≤ {max:e} {unit}"),
        ))
    }
}

/// The magnitudes of the parameters' own values.
pub fn check_parameters(p: &Parameters) -> Result<(), ModelError> {
    within("wedge_mass", p.wedge_mass, MASS, "kg")?;
    within("bolster_mass", p.bolster_mass, MASS, "kg")?;
    within(
        "wedge_spring_stiffness",
        p.wedge_spring_stiffness,
        STIFFNESS,
        "N/m",
    )?;
    within(
        "bolster_spring_stiffness",
        p.bolster_spring_stiffness,
        STIFFNESS,
        "N/m",
    )?;
    magnitude(
        "wedge_spring_offset",
        p.wedge_spring_offset,
        MAX_LENGTH,
        "m",
    )?;
    magnitude(
        "bolster_spring_offset",
        p.bolster_spring_offset,
        MAX_LENGTH,
        "m",
    )?;
    if !(p.gravity.is_finite() && p.gravity > 0.0 && p.gravity <= MAX_GRAVITY) {
        return Err(ModelError::invalid(
            "gravity",
            p.gravity,
            &format!("0 < gravity ≤ {MAX_GRAVITY:e} m/s2"),
        ));
    }
    Ok(())
}

/// The natural angular frequencies that follow from valid parameters: the bolster's ω0 and
/// both sliding modes' √f.
pub fn check_frequencies(p: &Parameters, c: &Coefficients) -> Result<(), ModelError> {
    let (lo, hi) = ANGULAR_FREQUENCY;
    let w0 = p.natural_angular_frequency();
    for (what, w) in [
        ("the bolster's natural angular frequency sqrt(K_b/M_b)", w0),
        ("the natural angular frequency of sliding up", c.up.f.sqrt()),
        (
            "the natural angular frequency of sliding down",
            c.down.f.sqrt(),
        ),
    ] {
        if !(w.is_finite() && (lo..=hi).contains(&w)) {
            return Err(ModelError::other(
                "parameters",
                format!(
                    "the parameters are invalid: {what} is {w:e} rad/s, valid is {lo:e} to \
                     {hi:e} rad/s (change the masses or stiffnesses)"
                ),
            ));
        }
    }
    Ok(())
}

/// The fastest motion of the model [rad/s]: both sliding modes and the excitation.
pub fn fastest_angular_frequency(c: &Coefficients, excitation_angular_frequency: f64) -> f64 {
    c.up.f
        .sqrt()
        .max(c.down.f.sqrt())
        .max(excitation_angular_frequency)
}
