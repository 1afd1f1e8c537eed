//! Independent reference mathematics for the physics tests: the raw force balances written
//! out by hand, the mechanical energy of the half model, Gauss–Legendre quadrature, a
//! high-order Taylor integrator, proptest strategies. Nothing in this file calls the crate's
//! solver arithmetic; only the parameter struct is shared. The simulator helpers that several
//! physics test files share are in [`sim`].

#![allow(dead_code)]

pub mod sim;

use friction_wedge::model::Parameters;
use proptest::prelude::*;

/// Γ = tan α / (tan α + tan γ), derived from the constraints X_w = tan γ Y_w and
/// tan α Y_w + X_w = tan α Y_b.
pub fn gamma_ratio(p: &Parameters) -> f64 {
    let ta = p.wedge_angle.tan();
    let tg = p.side_frame_angle.tan();
    ta / (ta + tg)
}

/// Kinematic state of the bolster and the side frame at one instant, plus the external force.
#[derive(Debug, Clone, Copy)]
pub struct Kin {
    /// Y_b [m]
    pub y_b: f64,
    /// Ÿ_b [m/s²]
    pub a_b: f64,
    /// Ÿ_s [m/s²]
    pub a_s: f64,
    /// F_ext on the whole bolster, + up [N]
    pub f_ext: f64,
}

/// Forces on one wedge (N_s, F_s along t_s, N_b, F_b along t_b).
#[derive(Debug, Clone, Copy)]
pub struct Contact {
    pub ns: f64,
    pub fs: f64,
    pub nb: f64,
    pub fb: f64,
}

/// Residuals [N] of the three raw balances (wedge x, wedge y, half bolster y), written out
/// by hand from the free-body diagrams:
///
/// wedge x:  N_s cos γ + F_s sin γ - N_b cos α - F_b sin α = M_w tan γ Γ Ÿ_b
/// wedge y: -N_s sin γ + F_s cos γ - N_b sin α + F_b cos α - K_w(Γ Y_b + Y_w0)
///          - M_w(Γ Ÿ_b + Ÿ_s + g) = 0
/// bolster:  N_b sin α - F_b cos α - K_b/2 (Y_b + Y_b0) - M_b/2 (Ÿ_b + Ÿ_s + g) + F_ext/2 = 0
pub fn balance_residuals(p: &Parameters, k: &Kin, c: &Contact) -> [f64; 3] {
    let (sa, ca) = (p.wedge_angle.sin(), p.wedge_angle.cos());
    let (sg, cg) = (p.side_frame_angle.sin(), p.side_frame_angle.cos());
    let tg = p.side_frame_angle.tan();
    let gam = gamma_ratio(p);
    let g = p.gravity;
    let mw = p.wedge_mass;
    let kw = p.wedge_spring_stiffness;
    let wx = c.ns * cg + c.fs * sg - c.nb * ca - c.fb * sa - mw * tg * gam * k.a_b;
    let wy = -c.ns * sg + c.fs * cg - c.nb * sa + c.fb * ca
        - kw * (gam * k.y_b + p.wedge_spring_offset)
        - mw * (gam * k.a_b + k.a_s + g);
    let by = c.nb * sa
        - c.fb * ca
        - 0.5 * p.bolster_spring_stiffness * (k.y_b + p.bolster_spring_offset)
        - 0.5 * p.bolster_mass * (k.a_b + k.a_s + g)
        + 0.5 * k.f_ext;
    [wx, wy, by]
}

/// A force scale [N] for the balances at a loading (sum of the magnitudes of the terms).
pub fn force_scale(p: &Parameters, k: &Kin, c: &Contact) -> f64 {
    let gam = gamma_ratio(p);
    c.ns.abs()
        + c.fs.abs()
        + c.nb.abs()
        + c.fb.abs()
        + (p.wedge_spring_stiffness * (gam * k.y_b + p.wedge_spring_offset)).abs()
        + (0.5 * p.bolster_spring_stiffness * (k.y_b + p.bolster_spring_offset)).abs()
        + (p.wedge_mass + 0.5 * p.bolster_mass) * (k.a_b.abs() + k.a_s.abs() + p.gravity)
        + k.f_ext.abs()
}

/// Signs of the actual sliding (sgn Ẏ_w, sgn(Ẏ_w - Ẏ_b)) for a bolster velocity sign `s`.
pub fn sliding_signs(p: &Parameters, s: f64) -> (f64, f64) {
    let gam = gamma_ratio(p);
    let yw_dot = gam * s;
    let rel = yw_dot - s;
    (yw_dot.signum(), rel.signum())
}

/// Mechanical energy [J] of the half model (one wedge, half bolster, their springs) in the
/// inertial frame, gravity potential included.
pub fn mechanical_energy(p: &Parameters, y_b: f64, v_b: f64, y_s: f64, v_s: f64) -> f64 {
    let gam = gamma_ratio(p);
    let tg = p.side_frame_angle.tan();
    let g = p.gravity;
    let mw = p.wedge_mass;
    let mb = 0.5 * p.bolster_mass;
    let (yw, vw, vxw) = (gam * y_b, gam * v_b, tg * gam * v_b);
    let kinetic = 0.5 * mw * (vxw * vxw + (vw + v_s) * (vw + v_s)) + 0.5 * mb * (v_b + v_s).powi(2);
    let springs = 0.5 * p.wedge_spring_stiffness * (yw + p.wedge_spring_offset).powi(2)
        + 0.25 * p.bolster_spring_stiffness * (y_b + p.bolster_spring_offset).powi(2);
    let gravity = mw * g * (yw + y_s) + mb * g * (y_b + y_s);
    kinetic + springs + gravity
}

/// Gauss–Legendre nodes and weights on [-1, 1] (Newton on P_n, to rounding).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Forcing `r(s) = C cos νs + D sin νs + p0 + p1 s + p2 s² + p3 s³`, written independently of
/// the crate's `Signal`.
#[derive(Debug, Clone, Copy)]
pub struct Forcing {
    pub nu: f64,
    pub c: f64,
    pub d: f64,
    pub poly: [f64; 4],
}

impl Forcing {
    /// k-th derivative of r at s.
    pub fn deriv(&self, k: usize, s: f64) -> f64 {
        let [p0, p1, p2, p3] = self.poly;
        let poly = match k {
            0 => p0 + p1 * s + p2 * s * s + p3 * s * s * s,
            1 => p1 + 2.0 * p2 * s + 3.0 * p3 * s * s,
            2 => 2.0 * p2 + 6.0 * p3 * s,
            3 => 6.0 * p3,
            _ => 0.0,
        };
        if self.nu == 0.0 {
            return poly + if k == 0 { self.c } else { 0.0 };
        }
        // d^k/ds^k cos(νs) = ν^k cos(νs + kπ/2), likewise for sin.
        let ph = self.nu * s + k as f64 * std::f64::consts::FRAC_PI_2;
        let nk = self.nu.powi(k as i32);
        poly + nk * (self.c * ph.cos() + self.d * ph.sin())
    }
}

/// Integrates `ÿ + Ω² y = r(s)` from (y0, v0) at s = 0 with a Taylor series of order `order`
/// in steps of `h`, returning (y, v) at every multiple of `h` up to `n_steps`.
pub fn taylor_integrate(
    omega2: f64,
    r: &Forcing,
    y0: f64,
    v0: f64,
    h: f64,
    n_steps: usize,
    order: usize,
) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n_steps + 1);
    let (mut y, mut v) = (y0, v0);
    out.push((y, v));
    let mut d = vec![0.0; order + 2];
    for i in 0..n_steps {
        let s = i as f64 * h;
        d[0] = y;
        d[1] = v;
        for k in 2..order + 2 {
            d[k] = r.deriv(k - 2, s) - omega2 * d[k - 2];
        }
        // Horner sums of y(s+h) = Σ d_k h^k/k!, v(s+h) = Σ d_{k+1} h^k/k!.
        let mut yn = 0.0;
        let mut vn = 0.0;
        for k in (0..=order).rev() {
            yn = d[k] + yn * h / (k as f64 + 1.0);
            vn = d[k + 1] + vn * h / (k as f64 + 1.0);
        }
        y = yn;
        v = vn;
        out.push((y, v));
    }
    out
}

/// Random parameter sets: angles α in 15°..70°, γ in -8°..10° with |γ| ≥ 0.1°, μ in 0..0.45,
/// masses and stiffnesses within ×0.3..×3 of Table 1 (log-uniform), offsets and g of Table 1.
pub fn parameter_sets() -> impl Strategy<Value = Parameters> {
    let factor = || (0.3f64.ln()..3.0f64.ln()).prop_map(f64::exp);
    (
        (factor(), factor(), factor(), factor()),
        15.0f64..70.0,
        prop_oneof![-8.0f64..-0.1, 0.1f64..10.0],
        0.0f64..0.45,
        0.0f64..0.45,
    )
        .prop_map(|((fm, fb, fk, fkb), alpha, gamma, mus, mub)| {
            let d = Parameters::default();
            Parameters {
                wedge_mass: d.wedge_mass * fm,
                bolster_mass: d.bolster_mass * fb,
                wedge_spring_stiffness: d.wedge_spring_stiffness * fk,
                bolster_spring_stiffness: d.bolster_spring_stiffness * fkb,
                wedge_angle: alpha.to_radians(),
                side_frame_angle: gamma.to_radians(),
                friction_coefficient_wedge_side_frame: mus,
                friction_coefficient_wedge_bolster: mub,
                ..d
            }
        })
}

/// |a - b| ≤ tol · scale, with a readable failure message.
#[track_caller]
pub fn assert_close(what: &str, a: f64, b: f64, tol: f64, scale: f64) {
    let err = (a - b).abs();
    assert!(
        err <= tol * scale,
        "{what}: {a:e} vs {b:e}, |diff| = {err:e} > {tol:e} × {scale:e}"
    );
}
