//! The car body's parameters, their validation and the matrices that follow from them.

use serde::{Deserialize, Serialize};

use crate::common::limits::{self, within};

/// Parameters of the car body and its center plates (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CarBodyParameters {
    /// Car-body mass M (loaded) [kg].
    pub mass: f64,
    /// Pitch moment of inertia J about the lateral axis through the center of mass [kg m²].
    pub pitch_inertia: f64,
    /// Half the bogie center distance l [m].
    pub bogie_half_spacing: f64,
    /// Vertical stiffness k of each center plate [N/m].
    pub center_plate_stiffness: f64,
    /// Vertical damping c of each center plate [N s/m].
    pub center_plate_damping: f64,
    /// Gravitational acceleration g [m/s²].
    pub gravity: f64,
}

impl Default for CarBodyParameters {
    /// The loaded wagon of docs/vehicle.md.
    fn default() -> Self {
        Self {
            mass: 138_547.5,
            pitch_inertia: 942_567.5,
            bogie_half_spacing: 2.705,
            center_plate_stiffness: 875.634e6,
            center_plate_damping: 0.0,
            gravity: 9.81,
        }
    }
}

impl CarBodyParameters {
    /// Checks ranges (signs and the magnitudes of [`limits`]); the message names the FMU
    /// variable and its valid range.
    pub fn validate(&self) -> Result<(), String> {
        within("car_body_mass", self.mass, limits::MASS, "kg")?;
        within(
            "car_body_pitch_inertia",
            self.pitch_inertia,
            limits::INERTIA,
            "kg.m2",
        )?;
        within(
            "bogie_half_spacing",
            self.bogie_half_spacing,
            limits::LENGTH,
            "m",
        )?;
        within(
            "center_plate_stiffness",
            self.center_plate_stiffness,
            limits::STIFFNESS,
            "N/m",
        )?;
        within(
            "center_plate_damping",
            self.center_plate_damping,
            limits::DAMPING,
            "N.s/m",
        )?;
        within("gravity", self.gravity, (0.0, limits::MAX_GRAVITY), "m/s2")?;
        let fastest = self.fastest_rate();
        if fastest.is_nan() || fastest > limits::MAX_RATE {
            return Err(format!(
                "the parameters are invalid: the fastest motion of the car body (natural angular \
                 frequencies sqrt(2k/M), sqrt(2k l^2/J) and damping rates 2c/M, 2c l^2/J) is \
                 {fastest:e} 1/s, valid is at most {:e} 1/s",
                limits::MAX_RATE
            ));
        }
        Ok(())
    }

    /// The fastest rate of the car body on rigid bolsters [1/s]: the bounce and pitch natural
    /// angular frequencies and damping rates.
    pub fn fastest_rate(&self) -> f64 {
        let (k, c, l2) = (
            self.center_plate_stiffness,
            self.center_plate_damping,
            self.bogie_half_spacing * self.bogie_half_spacing,
        );
        let (m, j) = (self.mass, self.pitch_inertia);
        (2.0 * k / m)
            .sqrt()
            .max((2.0 * k * l2 / j).sqrt())
            .max(2.0 * c / m)
            .max(2.0 * c * l2 / j)
    }

    /// Static load on each center plate P = Mg/2 [N].
    pub fn static_center_plate_load(&self) -> f64 {
        0.5 * self.mass * self.gravity
    }

    /// Bounce natural frequency on rigid bolsters sqrt(2k/M)/(2π) [Hz].
    pub fn bounce_frequency(&self) -> f64 {
        (2.0 * self.center_plate_stiffness / self.mass).sqrt() / std::f64::consts::TAU
    }

    /// Pitch natural frequency on rigid bolsters sqrt(2kl²/J)/(2π) [Hz].
    pub fn pitch_frequency(&self) -> f64 {
        (2.0 * self.center_plate_stiffness * self.bogie_half_spacing.powi(2) / self.pitch_inertia)
            .sqrt()
            / std::f64::consts::TAU
    }
}
