//! Physical parameters of the half suspension (one wedge, half bolster), Table 1 of the paper.

use serde::{Deserialize, Serialize};

use super::ModelError;

/// Physical parameters of the friction-wedge suspension, SI units (Table 1 defaults).
///
/// The model is the paper's half model: one wedge and half of the bolster (mass `M_b/2`,
/// spring `K_b/2`, eq 5). Forces reported for "the suspension" are for both wedges and the
/// whole bolster, i.e. twice the half model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Parameters {
    /// Mass of each wedge `M_w` [kg].
    pub wedge_mass: f64,
    /// Mass of the whole bolster `M_b` [kg].
    pub bolster_mass: f64,
    /// Stiffness of each wedge spring group `K_w` [N/m].
    pub wedge_spring_stiffness: f64,
    /// Stiffness of the bolster spring groups `K_b` [N/m] (the half bolster carries `K_b/2`, eq 5).
    pub bolster_spring_stiffness: f64,
    /// Wedge angle α between the wedge–bolster face and the vertical [rad] (Table 1: 37.5°).
    pub wedge_angle: f64,
    /// Side-frame angle γ between the column face and the vertical [rad] (Table 1: 4°).
    pub side_frame_angle: f64,
    /// Friction coefficient μ_ws on the wedge–side-frame face [-].
    pub friction_coefficient_wedge_side_frame: f64,
    /// Friction coefficient μ_wb on the wedge–bolster face [-].
    pub friction_coefficient_wedge_bolster: f64,
    /// Wedge spring offset `Y_w0` [m]: spring force on the wedge is `-K_w (Y_w + Y_w0)` (eq 2b).
    pub wedge_spring_offset: f64,
    /// Bolster spring offset `Y_b0` [m]: spring force on the half bolster is `-K_b/2 (Y_b + Y_b0)` (eq 5).
    pub bolster_spring_offset: f64,
    /// Gravitational acceleration g [m/s²].
    pub gravity: f64,
}

impl Default for Parameters {
    fn default() -> Self {
        Self {
            wedge_mass: 0.17,
            bolster_mass: 0.7,
            wedge_spring_stiffness: 2550.6,
            bolster_spring_stiffness: 5101.2,
            wedge_angle: 37.5_f64.to_radians(),
            side_frame_angle: 4.0_f64.to_radians(),
            friction_coefficient_wedge_side_frame: 0.29,
            friction_coefficient_wedge_bolster: 0.29,
            wedge_spring_offset: -3.46e-3,
            bolster_spring_offset: 3.04e-3,
            gravity: 9.81,
        }
    }
}

/// Smallest |tan γ| accepted: at γ = 0 the wedge moves rigidly with the bolster and the
/// friction on the wedge–bolster face is statically indeterminate.
pub const MIN_ABS_TAN_SIDE_FRAME_ANGLE: f64 = 1e-9;

fn finite(name: &'static str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ModelError::invalid(name, v, "a finite number"))
    }
}

fn positive(name: &'static str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ModelError::invalid(name, v, "finite and > 0"))
    }
}

impl Parameters {
    /// Natural angular frequency of the bolster ω0 = sqrt(K_b/M_b) [rad/s] (eq 9).
    pub fn natural_angular_frequency(&self) -> f64 {
        (self.bolster_spring_stiffness / self.bolster_mass).sqrt()
    }

    /// Wedge-to-bolster vertical displacement ratio Γ = tan α / (tan α + tan γ) (eq 7a, from 1a/1b).
    pub fn wedge_displacement_ratio(&self) -> f64 {
        let ta = self.wedge_angle.tan();
        ta / (ta + self.side_frame_angle.tan())
    }

    /// The parameter set as JSON (field names as in the FMU, SI units).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// A parameter set from JSON: missing fields take the Table 1 defaults, unknown fields
    /// are an error, and the set is validated.
    pub fn from_json(text: &str) -> Result<Self, ModelError> {
        let p: Parameters = serde_json::from_str(text)
            .map_err(|e| ModelError::other("parameters", format!("invalid parameter JSON: {e}")))?;
        p.validate_ranges()?;
        Ok(p)
    }

    /// Checks every value for its own range (signs, angles, and the magnitudes of
    /// [`super::limits`]); the well-posedness of the sliding modes is
    /// checked by [`crate::model::Coefficients::for_parameters`].
    pub fn validate_ranges(&self) -> Result<(), ModelError> {
        positive("wedge_mass", self.wedge_mass)?;
        positive("bolster_mass", self.bolster_mass)?;
        positive("wedge_spring_stiffness", self.wedge_spring_stiffness)?;
        positive("bolster_spring_stiffness", self.bolster_spring_stiffness)?;
        positive("gravity", self.gravity)?;
        finite("wedge_spring_offset", self.wedge_spring_offset)?;
        finite("bolster_spring_offset", self.bolster_spring_offset)?;
        super::limits::check_parameters(self)?;
        let half_pi = std::f64::consts::FRAC_PI_2;
        let a = self.wedge_angle;
        if !(a.is_finite() && a > 0.0 && a < half_pi) {
            return Err(ModelError::invalid(
                "wedge_angle",
                a,
                "0 < α < π/2 rad (0°..90°)",
            ));
        }
        let g = self.side_frame_angle;
        if !(g.is_finite() && g > -a && g < half_pi) {
            return Err(ModelError::invalid(
                "side_frame_angle",
                g,
                "-wedge_angle < γ < π/2 rad (else the constraints 1a/1b have no solution)",
            ));
        }
        if g.tan().abs() < MIN_ABS_TAN_SIDE_FRAME_ANGLE {
            return Err(ModelError::invalid(
                "side_frame_angle",
                g,
                "γ ≠ 0: at γ = 0 the wedge moves rigidly with the bolster, the wedge–bolster face \
                 does not slide and its friction is statically indeterminate; use e.g. ±1e-6 rad",
            ));
        }
        for (name, mu) in [
            (
                "friction_coefficient_wedge_side_frame",
                self.friction_coefficient_wedge_side_frame,
            ),
            (
                "friction_coefficient_wedge_bolster",
                self.friction_coefficient_wedge_bolster,
            ),
        ] {
            if !(mu.is_finite() && (0.0..1.0).contains(&mu)) {
                return Err(ModelError::invalid(name, mu, "0 ≤ μ < 1"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::Parameters;

    #[test]
    fn json_round_trip_is_exact() {
        let p = Parameters {
            wedge_angle: 0.1 + 0.2,
            ..Parameters::default()
        };
        assert_eq!(Parameters::from_json(&p.to_json()), Ok(p));
    }

    #[test]
    fn json_missing_fields_default_and_unknown_fields_fail() {
        let p = Parameters::from_json(r#"{"bolster_mass": 1.3}"#);
        assert_eq!(
            p,
            Ok(Parameters {
                bolster_mass: 1.3,
                ..Parameters::default()
            })
        );
        let e = Parameters::from_json(r#"{"bolster_mas": 1.3}"#);
        assert!(e.is_err_and(|e| e.message.contains("bolster_mas")));
        let e = Parameters::from_json(r#"{"wedge_mass": -1}"#);
        assert!(e.is_err_and(|e| e.name == "wedge_mass"));
    }
}
