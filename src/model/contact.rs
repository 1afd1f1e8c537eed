//! The constrained force balance of wedge and half bolster in one sliding direction.
//!
//! Free bodies (x horizontal towards the bolster centreline, y up, both relative to the side
//! frame; the paper's Fig 4–6):
//! - column face (wedge–side frame), tangent `t_s = (sin γ, cos γ)`, normal on the wedge
//!   `N_s (cos γ, -sin γ)`, friction on the wedge `F_s t_s`;
//! - wedge–bolster face, tangent `t_b = (-sin α, cos α)`, normal on the wedge
//!   `N_b (-cos α, -sin α)`, friction on the wedge `F_b t_b`; the bolster gets the opposite.
//!
//! Constraints (1a) `X_w = tan γ Y_w` and (1b) `tan α Y_w + X_w = tan α Y_b` give
//! `Y_w = Γ Y_b`, `X_w = tan γ Γ Y_b`, with Γ = tan α/(tan α + tan γ) (eq 7a). The sliding
//! velocity of the wedge along the column is `Ẏ_w / cos γ`, and along the bolster face
//! `(Ẏ_w - Ẏ_b)/cos α = (Γ - 1) Ẏ_b / cos α`: the bolster-face sliding reverses with the sign
//! of γ. Coulomb friction opposes the actual sliding: `F_s = -μ_ws N_s sgn(Ẏ_w)`,
//! `F_b = -μ_wb N_b sgn(Ẏ_w - Ẏ_b)`.
//!
//! Wedge x, wedge y and half-bolster y (eqs 2a, 2b, 5 with these signs) are linear in
//! `(Ÿ_b, N_s, N_b)`; solving them gives the affine law of eq (12):
//! `Ÿ_b = -f Y_b - h - l (g + Ÿ_s) + e F_ext`.

use nalgebra::{Matrix3, Matrix3x4};
use serde::{Deserialize, Serialize};

use super::{ModelError, Parameters};

/// Direction in which the bolster slides relative to the side frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SlidingDirection {
    /// Ẏ_b > 0 (loading of the paper's S+).
    Up,
    /// Ẏ_b < 0 (S-).
    Down,
}

impl SlidingDirection {
    /// +1 for up, -1 for down.
    pub fn sign(self) -> f64 {
        match self {
            Self::Up => 1.0,
            Self::Down => -1.0,
        }
    }

    /// The opposite direction.
    pub fn reversed(self) -> Self {
        match self {
            Self::Up => Self::Down,
            Self::Down => Self::Up,
        }
    }
}

/// Signs of the relative sliding on each face for one bolster sliding direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrictionPattern {
    /// sgn(Ẏ_w): sliding of the wedge up the column.
    pub side_frame_sliding_sign: f64,
    /// sgn(Ẏ_w - Ẏ_b): sliding of the wedge up the bolster face (reverses for γ < 0).
    pub bolster_sliding_sign: f64,
}

impl FrictionPattern {
    /// The pattern of actual relative sliding when the bolster slides in `direction`.
    pub fn for_direction(params: &Parameters, direction: SlidingDirection) -> Self {
        let gamma = params.wedge_displacement_ratio();
        let s = direction.sign();
        Self {
            side_frame_sliding_sign: s,
            bolster_sliding_sign: s * (gamma - 1.0).signum(),
        }
    }
}

/// Affine law of one sliding mode, physical units (eq 12 before scaling).
///
/// Every quantity `z` is `z = c[0] Y_b + c[1] (g + Ÿ_s) + c[2] F_ext + c[3]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModeCoefficients {
    /// Sliding direction this law holds for.
    pub direction: SlidingDirection,
    /// Signs of the friction forces.
    pub pattern: FrictionPattern,
    /// Stiffness coefficient f [1/s²] (eq 13a).
    pub f: f64,
    /// Constant term h [m/s²] (eq 13b).
    pub h: f64,
    /// Gravity/base-acceleration factor l [-] (eq 13c).
    pub l: f64,
    /// Acceleration per newton of external bolster force, 1/m_eff [1/kg].
    pub e: f64,
    /// Effective mass of the reduced model m_eff = M_b + 2 ρ M_w Γ κ [kg] (denominator of eq 6).
    pub effective_mass: f64,
    /// Normal-force denominator R_wb (eq 4b, corrected): > 0 unless the wedge self-locks.
    pub normal_denominator: f64,
    /// Ÿ_b as affine law.
    pub acceleration: [f64; 4],
    /// Normal force on the column face N_s as affine law [N].
    pub normal_side_frame: [f64; 4],
    /// Normal force on the bolster face N_b as affine law [N].
    pub normal_bolster: [f64; 4],
    /// Friction power of the whole suspension per unit sliding speed |Ẏ_b|, affine law [N]:
    /// `2 (μ_ws Γ/cos γ N_s + μ_wb |Γ-1|/cos α N_b)`.
    pub friction_power_per_speed: [f64; 4],
}

/// Coefficients of both sliding modes for one parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Coefficients {
    /// Sliding up (S+).
    pub up: ModeCoefficients,
    /// Sliding down (S-).
    pub down: ModeCoefficients,
}

/// The 3x3 balance `A x = B [Y_b, g+Ÿ_s, F_ext, 1]ᵀ` for `x = (Ÿ_b, N_s, N_b)`.
fn balance_system(p: &Parameters, pat: FrictionPattern) -> (Matrix3<f64>, Matrix3x4<f64>) {
    let (sa, ca) = p.wedge_angle.sin_cos();
    let (sg, cg) = p.side_frame_angle.sin_cos();
    let tg = p.side_frame_angle.tan();
    let gam = p.wedge_displacement_ratio();
    let mw = p.wedge_mass;
    let kw = p.wedge_spring_stiffness;
    let mb = 0.5 * p.bolster_mass;
    let kb = 0.5 * p.bolster_spring_stiffness;
    let ms = pat.side_frame_sliding_sign * p.friction_coefficient_wedge_side_frame;
    let mub = pat.bolster_sliding_sign * p.friction_coefficient_wedge_bolster;
    // Column force on the wedge: N_s [(cos γ, -sin γ) - ms (sin γ, cos γ)].
    // Bolster-face force on the wedge: N_b [(-cos α, -sin α) - mub (-sin α, cos α)].
    #[rustfmt::skip]
    let a = Matrix3::new(
        // wedge x: ΣF_x = M_w Ẍ_w = M_w tanγ Γ Ÿ_b
        -mw * tg * gam, cg - ms * sg, -ca + mub * sa,
        // wedge y: ΣF_y - K_w(ΓY_b + Y_w0) - M_w(ΓŸ_b + Ÿ_s + g) = 0
        -mw * gam, -sg - ms * cg, -sa - mub * ca,
        // half bolster y: N_b (sin α + mub cos α) - K_b/2 (Y_b + Y_b0) - M_b/2 (Ÿ_b + Ÿ_s + g) + F/2 = 0
        -mb, 0.0, sa + mub * ca,
    );
    #[rustfmt::skip]
    let b = Matrix3x4::new(
        0.0, 0.0, 0.0, 0.0,
        kw * gam, mw, 0.0, kw * p.wedge_spring_offset,
        kb, mb, -0.5, kb * p.bolster_spring_offset,
    );
    (a, b)
}

fn row(m: &Matrix3x4<f64>, i: usize) -> [f64; 4] {
    [m[(i, 0)], m[(i, 1)], m[(i, 2)], m[(i, 3)]]
}

impl ModeCoefficients {
    /// Solves the force balance of `direction` with an LU decomposition (nalgebra).
    pub fn solve(p: &Parameters, direction: SlidingDirection) -> Result<Self, ModelError> {
        let pattern = FrictionPattern::for_direction(p, direction);
        let (a, b) = balance_system(p, pattern);
        let x = a.lu().solve(&b).ok_or_else(|| {
            ModelError::other(
                "parameters",
                format!("the force balance for sliding {direction:?} is singular"),
            )
        })?;
        let closed = ClosedForm::new(p, pattern);
        let acc = row(&x, 0);
        let ns = row(&x, 1);
        let nb = row(&x, 2);
        let gam = p.wedge_displacement_ratio();
        let ws = 2.0 * p.friction_coefficient_wedge_side_frame * gam / p.side_frame_angle.cos();
        let wb =
            2.0 * p.friction_coefficient_wedge_bolster * (gam - 1.0).abs() / p.wedge_angle.cos();
        let mut power = [0.0; 4];
        for (k, v) in power.iter_mut().enumerate() {
            *v = ws * ns[k] + wb * nb[k];
        }
        let c = Self {
            direction,
            pattern,
            f: -acc[0],
            l: -acc[1],
            e: acc[2],
            h: -acc[3],
            effective_mass: closed.effective_mass,
            normal_denominator: closed.normal_denominator,
            acceleration: acc,
            normal_side_frame: ns,
            normal_bolster: nb,
            friction_power_per_speed: power,
        };
        c.check_well_posed(p)?;
        Ok(c)
    }

    fn check_well_posed(&self, p: &Parameters) -> Result<(), ModelError> {
        let dir = self.direction;
        let cs = p.side_frame_angle.cos()
            - self.pattern.side_frame_sliding_sign
                * p.friction_coefficient_wedge_side_frame
                * p.side_frame_angle.sin();
        let all_finite = self
            .acceleration
            .iter()
            .chain(&self.normal_side_frame)
            .chain(&self.normal_bolster)
            .all(|v| v.is_finite());
        if !all_finite {
            return Err(ModelError::other(
                "parameters",
                format!("the force balance for sliding {dir:?} has no finite solution"),
            ));
        }
        if cs <= 0.0 {
            return Err(ModelError::other(
                "side_frame_angle",
                format!(
                    "side_frame_angle = {} rad with friction_coefficient_wedge_side_frame = {}: \
                     sliding {dir:?}, cos γ - μ_ws sin γ = {cs:.6} ≤ 0, the wedge self-locks on the \
                     column (valid: tan γ < 1/μ_ws)",
                    p.side_frame_angle, p.friction_coefficient_wedge_side_frame
                ),
            ));
        }
        let (sa, ca) = p.wedge_angle.sin_cos();
        let qb = sa + self.pattern.bolster_sliding_sign * p.friction_coefficient_wedge_bolster * ca;
        if qb <= 0.0 {
            return Err(ModelError::other(
                "wedge_angle",
                format!(
                    "wedge_angle = {} rad (tan α = {:.6}) with friction_coefficient_wedge_bolster = {}: \
                     sliding {dir:?}, the friction cone of the wedge–bolster face contains the \
                     sliding direction, the face self-locks (valid: tan(wedge_angle) > \
                     friction_coefficient_wedge_bolster)",
                    p.wedge_angle,
                    p.wedge_angle.tan(),
                    p.friction_coefficient_wedge_bolster
                ),
            ));
        }
        if self.normal_denominator <= 0.0 {
            return Err(ModelError::other(
                "wedge_angle",
                format!(
                    "wedge_angle = {} rad with friction_coefficient_wedge_bolster = {} and \
                     friction_coefficient_wedge_side_frame = {}: sliding {dir:?}, the normal-force \
                     denominator R_wb = {:.6} ≤ 0, the wedge self-locks (increase wedge_angle or \
                     reduce the friction coefficients)",
                    p.wedge_angle,
                    p.friction_coefficient_wedge_bolster,
                    p.friction_coefficient_wedge_side_frame,
                    self.normal_denominator
                ),
            ));
        }
        if self.effective_mass <= 0.0 {
            return Err(ModelError::other(
                "wedge_angle",
                format!(
                    "wedge_angle = {} rad, side_frame_angle = {} rad, friction coefficients {} \
                     (wedge_side_frame) and {} (wedge_bolster): sliding {dir:?}, the effective mass \
                     {:.6} kg ≤ 0, the reduced model is ill-posed (the wedge self-locks)",
                    p.wedge_angle,
                    p.side_frame_angle,
                    p.friction_coefficient_wedge_side_frame,
                    p.friction_coefficient_wedge_bolster,
                    self.effective_mass
                ),
            ));
        }
        if self.f <= 0.0 {
            return Err(ModelError::other(
                "wedge_angle",
                format!(
                    "wedge_angle = {} rad, side_frame_angle = {} rad, friction coefficients {} \
                     (wedge_side_frame) and {} (wedge_bolster), wedge_spring_stiffness = {} N/m, \
                     bolster_spring_stiffness = {} N/m: sliding {dir:?}, the effective stiffness \
                     f = {:.6} 1/s² ≤ 0, the reduced model has no restoring force (the wedge \
                     self-locks)",
                    p.wedge_angle,
                    p.side_frame_angle,
                    p.friction_coefficient_wedge_side_frame,
                    p.friction_coefficient_wedge_bolster,
                    p.wedge_spring_stiffness,
                    p.bolster_spring_stiffness,
                    self.f
                ),
            ));
        }
        Ok(())
    }

    /// Evaluates an affine law at a loading.
    pub fn eval(law: &[f64; 4], y_b: f64, q: f64, force: f64) -> f64 {
        law[0] * y_b + law[1] * q + law[2] * force + law[3]
    }

    /// Nondimensional f, h, l of eq (12): f/ω0², h/g, l (the paper prints h and l swapped).
    pub fn nondimensional(&self, p: &Parameters) -> (f64, f64, f64) {
        let w02 = p.bolster_spring_stiffness / p.bolster_mass;
        (self.f / w02, self.h / p.gravity, self.l)
    }
}

impl Coefficients {
    /// Both sliding modes, validated: rejects parameter sets for which either mode is ill-posed.
    pub fn for_parameters(p: &Parameters) -> Result<Self, ModelError> {
        p.validate_ranges()?;
        let c = Self {
            up: ModeCoefficients::solve(p, SlidingDirection::Up)?,
            down: ModeCoefficients::solve(p, SlidingDirection::Down)?,
        };
        super::limits::check_frequencies(p, &c)?;
        Ok(c)
    }

    /// The law of one direction.
    pub fn mode(&self, direction: SlidingDirection) -> &ModeCoefficients {
        match direction {
            SlidingDirection::Up => &self.up,
            SlidingDirection::Down => &self.down,
        }
    }
}

/// Closed-form reduction of the same balance (the corrected eqs 3–7, 13), an independent
/// second formulation used for the effective mass and in tests.
#[derive(Debug, Clone, Copy)]
pub struct ClosedForm {
    /// R_ws = (sin γ + λ_s μ_ws cos γ)/(cos γ - λ_s μ_ws sin γ) (eq 4a corrected).
    pub r_ws: f64,
    /// R_wb = R_ws (cos α - λ_b μ_wb sin α) + sin α + λ_b μ_wb cos α (eq 4b).
    pub normal_denominator: f64,
    /// R_αγ = (sin α + λ_b μ_wb cos α)/R_wb (eq 7b).
    pub r_alpha_gamma: f64,
    /// m_eff = M_b + 2 R_αγ Γ M_w (1 + tan γ R_ws).
    pub effective_mass: f64,
    /// f (eq 13a).
    pub f: f64,
    /// h (eq 13b).
    pub h: f64,
    /// l (eq 13c).
    pub l: f64,
}

impl ClosedForm {
    /// Evaluates the closed form for a friction pattern.
    pub fn new(p: &Parameters, pat: FrictionPattern) -> Self {
        let (sa, ca) = p.wedge_angle.sin_cos();
        let (sg, cg) = p.side_frame_angle.sin_cos();
        let ms = pat.side_frame_sliding_sign * p.friction_coefficient_wedge_side_frame;
        let mub = pat.bolster_sliding_sign * p.friction_coefficient_wedge_bolster;
        let gam = p.wedge_displacement_ratio();
        let r_ws = (sg + ms * cg) / (cg - ms * sg);
        let qb = sa + mub * ca;
        let normal_denominator = r_ws * (ca - mub * sa) + qb;
        let r_alpha_gamma = qb / normal_denominator;
        let kappa = 1.0 + p.side_frame_angle.tan() * r_ws;
        let effective_mass = p.bolster_mass + 2.0 * r_alpha_gamma * gam * p.wedge_mass * kappa;
        let f = (p.bolster_spring_stiffness + 2.0 * r_alpha_gamma * p.wedge_spring_stiffness * gam)
            / effective_mass;
        let h = (p.bolster_spring_stiffness * p.bolster_spring_offset
            + 2.0 * r_alpha_gamma * p.wedge_spring_stiffness * p.wedge_spring_offset)
            / effective_mass;
        let l = (p.bolster_mass + 2.0 * r_alpha_gamma * p.wedge_mass) / effective_mass;
        Self {
            r_ws,
            normal_denominator,
            r_alpha_gamma,
            effective_mass,
            f,
            h,
            l,
        }
    }
}
