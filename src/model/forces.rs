//! Contact forces on both faces, sliding or stuck, and the force on the side frame.

use serde::{Deserialize, Serialize};

use super::{ModeCoefficients, Parameters};

/// The external loading of the bolster at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Loading {
    /// Bolster displacement relative to the side frame Y_b [m].
    pub bolster_displacement: f64,
    /// Side-frame (base) acceleration Ÿ_s [m/s²].
    pub side_frame_acceleration: f64,
    /// Vertical external force on the whole bolster, + up [N].
    pub bolster_external_force: f64,
}

impl Loading {
    /// `g + Ÿ_s`, the apparent gravity in the side-frame frame [m/s²].
    pub fn apparent_gravity(&self, p: &Parameters) -> f64 {
        p.gravity + self.side_frame_acceleration
    }
}

/// Forces on one wedge (normal forces + pressing, friction along the face tangents
/// `t_s = (sin γ, cos γ)`, `t_b = (-sin α, cos α)` acting on the wedge, i.e. + means the
/// face pushes the wedge upwards along it).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactForces {
    /// Normal force wedge–side frame N_s [N].
    pub normal_side_frame: f64,
    /// Friction force on the wedge from the side frame along t_s [N].
    pub friction_side_frame: f64,
    /// Normal force wedge–bolster N_b [N].
    pub normal_bolster: f64,
    /// Friction force on the wedge from the bolster along t_b [N].
    pub friction_bolster: f64,
}

impl ContactForces {
    /// Forces while sliding with the law `mode`.
    pub fn sliding(p: &Parameters, mode: &ModeCoefficients, load: &Loading) -> Self {
        let q = load.apparent_gravity(p);
        let y = load.bolster_displacement;
        let fe = load.bolster_external_force;
        let ns = ModeCoefficients::eval(&mode.normal_side_frame, y, q, fe);
        let nb = ModeCoefficients::eval(&mode.normal_bolster, y, q, fe);
        Self {
            normal_side_frame: ns,
            friction_side_frame: -mode.pattern.side_frame_sliding_sign
                * p.friction_coefficient_wedge_side_frame
                * ns,
            normal_bolster: nb,
            friction_bolster: -mode.pattern.bolster_sliding_sign
                * p.friction_coefficient_wedge_bolster
                * nb,
        }
    }

    /// True when a normal force is negative: the bilateral contact model is then invalid.
    pub fn contact_lost(&self) -> bool {
        self.normal_side_frame < 0.0 || self.normal_bolster < 0.0
    }

    /// Vertical force of the whole suspension (two wedges, whole bolster) on the side frame,
    /// positive downwards [N]: springs plus the column contact of both wedges.
    pub fn force_on_side_frame(&self, p: &Parameters, bolster_displacement: f64) -> f64 {
        self.force_on_side_frame_with(p, &WedgeAngles::of(p), bolster_displacement)
    }

    /// [`ContactForces::force_on_side_frame`] with the angles' functions of `p` computed
    /// beforehand.
    pub fn force_on_side_frame_with(
        &self,
        p: &Parameters,
        angles: &WedgeAngles,
        bolster_displacement: f64,
    ) -> f64 {
        let (sg, cg) = angles.gamma;
        let yw = angles.ratio * bolster_displacement;
        let wedge_spring = -p.wedge_spring_stiffness * (yw + p.wedge_spring_offset);
        let bolster_spring =
            -0.5 * p.bolster_spring_stiffness * (bolster_displacement + p.bolster_spring_offset);
        let column = -self.normal_side_frame * sg + self.friction_side_frame * cg;
        2.0 * (wedge_spring + bolster_spring + column)
    }

    /// Friction power of the whole suspension (both wedges, both faces) at bolster velocity
    /// `v` [W], always ≥ 0 for Coulomb friction opposing the sliding.
    pub fn friction_power(&self, p: &Parameters, bolster_velocity: f64) -> f64 {
        let gam = p.wedge_displacement_ratio();
        let v_side_frame = gam * bolster_velocity / p.side_frame_angle.cos();
        let v_bolster = (gam - 1.0) * bolster_velocity / p.wedge_angle.cos();
        -2.0 * (self.friction_side_frame * v_side_frame + self.friction_bolster * v_bolster)
    }
}

/// The one-parameter family of force states that hold the wedge in equilibrium while stuck
/// (Ÿ_b = 0): three balances, four unknowns. Parametrised by the bolster-face friction F_b,
/// every force is affine in it: `z(F_b) = z0 + z1 F_b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticLine {
    normal_bolster: [f64; 2],
    normal_side_frame: [f64; 2],
    friction_side_frame: [f64; 2],
    mu_side_frame: f64,
    mu_bolster: f64,
}

/// What [`StaticLine`] needs of the parameters' angles: the sines and cosines of the wedge
/// angle α and the side-frame angle γ, and the wedge displacement ratio Γ (computed once for a
/// parameter set by a caller that builds many static lines).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WedgeAngles {
    alpha: (f64, f64),
    gamma: (f64, f64),
    ratio: f64,
}

impl WedgeAngles {
    /// The angles' functions of `p`.
    pub fn of(p: &Parameters) -> Self {
        Self {
            alpha: p.wedge_angle.sin_cos(),
            gamma: p.side_frame_angle.sin_cos(),
            ratio: p.wedge_displacement_ratio(),
        }
    }

    /// Γ = Y_w / Y_b ([`Parameters::wedge_displacement_ratio`]).
    pub fn displacement_ratio(&self) -> f64 {
        self.ratio
    }
}

impl StaticLine {
    /// The statics of the stuck wedge under `load`.
    pub fn new(p: &Parameters, load: &Loading) -> Self {
        Self::with_angles(p, &WedgeAngles::of(p), load)
    }

    /// [`StaticLine::new`] with the angles' functions of `p` computed beforehand.
    pub fn with_angles(p: &Parameters, angles: &WedgeAngles, load: &Loading) -> Self {
        let ((sa, ca), (sg, cg)) = (angles.alpha, angles.gamma);
        let q = load.apparent_gravity(p);
        let y = load.bolster_displacement;
        let yw = angles.ratio * y;
        // half bolster: N_b sin α - F_b cos α = K_b/2 (Y_b + Y_b0) + M_b/2 q - F/2
        let rb = 0.5 * p.bolster_spring_stiffness * (y + p.bolster_spring_offset)
            + 0.5 * p.bolster_mass * q
            - 0.5 * load.bolster_external_force;
        let nb = [rb / sa, ca / sa];
        // wedge: N_s cos γ + F_s sin γ = N_b cos α + F_b sin α           (= Rx)
        //       -N_s sin γ + F_s cos γ = N_b sin α - F_b cos α + K_w(Y_w + Y_w0) + M_w q (= Ry)
        let ry0 =
            nb[0] * sa + p.wedge_spring_stiffness * (yw + p.wedge_spring_offset) + p.wedge_mass * q;
        let rx = [nb[0] * ca, nb[1] * ca + sa];
        let ry = [ry0, nb[1] * sa - ca];
        let ns = [rx[0] * cg - ry[0] * sg, rx[1] * cg - ry[1] * sg];
        let fs = [rx[0] * sg + ry[0] * cg, rx[1] * sg + ry[1] * cg];
        Self {
            normal_bolster: nb,
            normal_side_frame: ns,
            friction_side_frame: fs,
            mu_side_frame: p.friction_coefficient_wedge_side_frame,
            mu_bolster: p.friction_coefficient_wedge_bolster,
        }
    }

    /// The forces for a given bolster-face friction F_b.
    pub fn at(&self, friction_bolster: f64) -> ContactForces {
        let ev = |c: [f64; 2]| c[0] + c[1] * friction_bolster;
        ContactForces {
            normal_side_frame: ev(self.normal_side_frame),
            friction_side_frame: ev(self.friction_side_frame),
            normal_bolster: ev(self.normal_bolster),
            friction_bolster,
        }
    }

    /// The four Coulomb inequalities `a + b F_b ≤ 0`: ±F_s ≤ μ_ws N_s, ±F_b ≤ μ_wb N_b.
    pub fn coulomb_inequalities(&self) -> [[f64; 2]; 4] {
        let (fs, ns, nb) = (
            self.friction_side_frame,
            self.normal_side_frame,
            self.normal_bolster,
        );
        let (ms, mb) = (self.mu_side_frame, self.mu_bolster);
        [
            [fs[0] - ms * ns[0], fs[1] - ms * ns[1]],
            [-fs[0] - ms * ns[0], -fs[1] - ms * ns[1]],
            [-mb * nb[0], 1.0 - mb * nb[1]],
            [-mb * nb[0], -1.0 - mb * nb[1]],
        ]
    }

    /// The interval of F_b satisfying all four Coulomb inequalities (empty when lo > hi).
    pub fn admissible_interval(&self) -> (f64, f64) {
        let mut lo = f64::NEG_INFINITY;
        let mut hi = f64::INFINITY;
        for [a, b] in self.coulomb_inequalities() {
            if b > 0.0 {
                hi = hi.min(-a / b);
            } else if b < 0.0 {
                lo = lo.max(-a / b);
            } else if a > 0.0 {
                return (f64::INFINITY, f64::NEG_INFINITY);
            }
        }
        (lo, hi)
    }

    /// The reported stuck state: the midpoint of the admissible segment of force states
    /// (a geometric, parametrisation-free choice, admissible and finite). When no state is
    /// admissible (contact lost) the point between the two violated bounds is returned.
    pub fn stuck_forces(&self) -> ContactForces {
        let (lo, hi) = self.admissible_interval();
        let fb = if lo.is_finite() && hi.is_finite() {
            0.5 * (lo + hi)
        } else if lo.is_finite() {
            lo
        } else if hi.is_finite() {
            hi
        } else {
            0.0
        };
        self.at(fb)
    }
}
