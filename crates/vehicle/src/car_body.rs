//! Rigid car body in bounce and pitch on two center-plate spring-dampers (front and rear
//! bolster), integrated exactly.
//!
//! Coordinates (all + up, SI): bounce `z` of the center of mass and pitch `θ` (front end up),
//! both measured from the static equilibrium on bolsters at rest at zero. The front center
//! plate sits at `x = +l`, the rear one at `x = −l`, so the car-body points above them move by
//! `z ± lθ`. Each center plate carries the static share `P = Mg/2` plus a linear spring-damper
//! on its deflection increment `Δ = d − (z ± lθ)` (`d` the bolster-center displacement):
//! `F = P + kΔ + cΔ̇`, the force of the bolster on the car body (+ up, compressive).
//!
//! Over a communication step the bolster displacements and velocities are polynomials of
//! degree ≤ 3 in time (value plus the FMI input derivatives). Appending their derivative chains
//! and a constant to the body state makes the whole system linear and autonomous, so one
//! matrix exponential per step size advances it exactly, and Van Loan's block exponential gives
//! the center-plate work and the damper dissipation over the step as exact quadratic forms.

use std::sync::{Arc, Mutex};

use nalgebra::DMatrix;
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

/// The four bolster-center inputs, in this order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BolsterInput {
    /// Front bolster-center displacement [m].
    FrontDisplacement = 0,
    /// Front bolster-center velocity [m/s].
    FrontVelocity = 1,
    /// Rear bolster-center displacement [m].
    RearDisplacement = 2,
    /// Rear bolster-center velocity [m/s].
    RearVelocity = 3,
}

/// Body state: bounce, bounce velocity, pitch, pitch rate.
pub type BodyState = [f64; 4];

/// Each input as a polynomial over the coming step: value and time derivatives 1..=3.
pub type InputJets = [[f64; 4]; 4];

/// Largest |value| of the state's quantities (body state, work, dissipation): far beyond what
/// valid parameters and inputs reach, far below where the outputs' products (forces ≤ 1e12 ·
/// 1e100, energies ≤ 1e9 · 1e200) overflow.
pub const MAX_STATE: f64 = 1e100;

const ONE: usize = 4;
const N: usize = 5 + 16;

fn chain(input: usize, order: usize) -> usize {
    5 + 4 * input + order
}

/// Exact step operators for one step size.
#[derive(Debug, Clone)]
struct StepOperators {
    h: f64,
    transition: DMatrix<f64>,
    work: DMatrix<f64>,
    dissipation: DMatrix<f64>,
}

/// The operators computed in this process, shared by all car bodies (instances, the copies a
/// rollback restores): the key is the bits of the system matrix, the two forms and `h`, so a
/// hit returns exactly what computing anew would. Small: a few parameter sets and step sizes.
type OperatorKey = (Vec<u64>, u64);
static SHARED_OPERATORS: Mutex<Vec<(OperatorKey, Arc<StepOperators>)>> = Mutex::new(Vec::new());
const SHARED_OPERATORS_KEPT: usize = 16;

/// The car body between communication points.
#[derive(Debug, Clone)]
pub struct CarBody {
    params: CarBodyParameters,
    time: f64,
    body: BodyState,
    center_plate_work: f64,
    damping_energy: f64,
    system: DMatrix<f64>,
    work_form: DMatrix<f64>,
    dissipation_form: DMatrix<f64>,
    operators: Option<Arc<StepOperators>>,
}

/// Everything needed to rebuild a [`CarBody`] bit-identically.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CarBodyState {
    /// Parameters.
    pub params: CarBodyParameters,
    /// Time [s].
    pub time: f64,
    /// Body state.
    pub body: BodyState,
    /// Work done on the car body and center plates by the bolsters since the start [J].
    pub center_plate_work: f64,
    /// Energy dissipated in the center-plate dampers since the start [J].
    pub damping_energy: f64,
    /// The step size [s] of the cached step operators, if any: a rebuilt body computes them
    /// for the same size, so it goes on bit-identically (see `CarBody::operators`).
    pub step_size: Option<f64>,
}

/// Center-plate deflection increments Δ and rates Δ̇ (front, rear) as rows over the
/// augmented state.
fn deflection_rows(p: &CarBodyParameters) -> [([f64; N], [f64; N]); 2] {
    let l = p.bogie_half_spacing;
    let mut out = [([0.0; N], [0.0; N]); 2];
    for (side, sign) in [(0usize, 1.0), (1usize, -1.0)] {
        let (d, v) = (chain(2 * side, 0), chain(2 * side + 1, 0));
        let (delta, rate) = &mut out[side];
        delta[d] = 1.0;
        delta[0] = -1.0;
        delta[2] = -sign * l;
        rate[v] = 1.0;
        rate[1] = -1.0;
        rate[3] = -sign * l;
    }
    out
}

impl CarBody {
    /// A car body at `start_time` in `body` state; validates the parameters.
    pub fn new(
        params: CarBodyParameters,
        start_time: f64,
        body: BodyState,
    ) -> Result<Self, String> {
        params.validate()?;
        if !start_time.is_finite() {
            return Err(format!("the start time {start_time} must be finite"));
        }
        let max = limits::LENGTH.1;
        limits::magnitude("initial_bounce_displacement", body[0], max, "m")?;
        limits::magnitude(
            "initial_bounce_velocity",
            body[1],
            limits::MAX_VELOCITY,
            "m/s",
        )?;
        limits::magnitude("initial_pitch_angle", body[2], max, "rad")?;
        limits::magnitude(
            "initial_pitch_velocity",
            body[3],
            limits::MAX_VELOCITY,
            "rad/s",
        )?;
        let (k, c) = (params.center_plate_stiffness, params.center_plate_damping);
        let p = params.static_center_plate_load();
        let rows = deflection_rows(&params);
        let mut a = DMatrix::<f64>::zeros(N, N);
        a[(0, 1)] = 1.0;
        a[(2, 3)] = 1.0;
        // Forces F_i = P·1 + kΔ_i + cΔ̇_i; M z'' = F_f + F_r − Mg, J θ'' = l (F_f − F_r).
        let l = params.bogie_half_spacing;
        for (side, sign) in [(0usize, 1.0), (1usize, -1.0)] {
            let (delta, rate) = &rows[side];
            for j in 0..N {
                let f = k * delta[j] + c * rate[j];
                a[(1, j)] += f / params.mass;
                a[(3, j)] += sign * l * f / params.pitch_inertia;
            }
            a[(1, ONE)] += p / params.mass;
            a[(3, ONE)] += sign * l * p / params.pitch_inertia;
        }
        a[(1, ONE)] -= params.gravity;
        for input in 0..4 {
            for order in 0..3 {
                a[(chain(input, order), chain(input, order + 1))] = 1.0;
            }
        }
        // Power into the subsystem: Σ F_i v_i; damper power: c Σ Δ̇_i².
        let mut w = DMatrix::<f64>::zeros(N, N);
        let mut d = DMatrix::<f64>::zeros(N, N);
        for (side, (delta, rate)) in rows.iter().enumerate() {
            let v = chain(2 * side + 1, 0);
            let mut force = [0.0; N];
            for j in 0..N {
                force[j] = k * delta[j] + c * rate[j];
            }
            force[ONE] += p;
            for j in 0..N {
                // Symmetric form of force·v.
                w[(j, v)] += 0.5 * force[j];
                w[(v, j)] += 0.5 * force[j];
                for m in 0..N {
                    d[(j, m)] += c * rate[j] * rate[m];
                }
            }
        }
        Ok(Self {
            params,
            time: start_time,
            body,
            center_plate_work: 0.0,
            damping_energy: 0.0,
            system: a,
            work_form: w,
            dissipation_form: d,
            operators: None,
        })
    }

    /// Rebuilds a car body from a saved state.
    pub fn from_state(s: &CarBodyState) -> Result<Self, String> {
        Self::check_state(s)?;
        let mut b = Self::new(s.params, s.time, [0.0; 4])?;
        b.body = s.body;
        b.center_plate_work = s.center_plate_work;
        b.damping_energy = s.damping_energy;
        if let Some(h) = s.step_size {
            b.check_step_size(h)?;
            b.operators(h);
        }
        Ok(b)
    }

    /// The state's quantities are finite and within ±[`MAX_STATE`] (then every output is finite).
    pub fn check_state(s: &CarBodyState) -> Result<(), String> {
        let values = [s.body[0], s.body[1], s.body[2], s.body[3]];
        let integrals = [s.center_plate_work, s.damping_energy];
        if values
            .iter()
            .chain(&integrals)
            .any(|v| !(v.is_finite() && v.abs() <= MAX_STATE))
        {
            return Err(format!(
                "the car-body state holds a value that is not finite or beyond ±{MAX_STATE:e}"
            ));
        }
        Ok(())
    }

    /// The state to save.
    pub fn state(&self) -> CarBodyState {
        CarBodyState {
            params: self.params,
            time: self.time,
            body: self.body,
            center_plate_work: self.center_plate_work,
            damping_energy: self.damping_energy,
            step_size: self.operators.as_ref().map(|o| o.h),
        }
    }

    /// Parameters.
    pub fn params(&self) -> &CarBodyParameters {
        &self.params
    }

    /// Time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Bounce, bounce velocity, pitch, pitch rate.
    pub fn body(&self) -> &BodyState {
        &self.body
    }

    /// Work done on car body + center plates by the bolsters since the start [J].
    pub fn center_plate_work(&self) -> f64 {
        self.center_plate_work
    }

    /// Energy dissipated in the center-plate dampers since the start [J].
    pub fn damping_energy(&self) -> f64 {
        self.damping_energy
    }

    /// The operators of a step of `h`. Those of the cached step size serve while `h` differs
    /// from it by no more than the rounding of the time itself (a host's steps `(tc + h) − t`
    /// differ from its `h` in the last bits of `t`): the state then moves by `ẋ δ` with
    /// `|δ| ≤ 4 ε (|t| + h)`, the same as an error of one ulp in the time.
    fn operators(&mut self, h: f64) -> Option<&StepOperators> {
        let tolerance = 4.0 * f64::EPSILON * (self.time.abs() + h);
        let fresh = match &self.operators {
            Some(o) => (o.h - h).abs() > tolerance,
            None => true,
        };
        if fresh {
            self.operators = Some(self.shared_operators(h));
        }
        self.operators.as_deref()
    }

    /// The operators of exactly `h`, from the process-wide table or computed (and kept there).
    fn shared_operators(&self, h: f64) -> Arc<StepOperators> {
        let key: OperatorKey = (
            [&self.system, &self.work_form, &self.dissipation_form]
                .iter()
                .flat_map(|m| m.iter().map(|x| x.to_bits()))
                .collect(),
            h.to_bits(),
        );
        if let Ok(table) = SHARED_OPERATORS.lock() {
            if let Some((_, o)) = table.iter().find(|(k, _)| *k == key) {
                return Arc::clone(o);
            }
        }
        let o = Arc::new(self.compute_operators(h));
        if let Ok(mut table) = SHARED_OPERATORS.lock() {
            if table.len() >= SHARED_OPERATORS_KEPT {
                table.remove(0);
            }
            table.push((key, Arc::clone(&o)));
        }
        o
    }

    /// e^{Ah} and the Van Loan work and dissipation forms of a step of `h`.
    fn compute_operators(&self, h: f64) -> StepOperators {
        let ah = &self.system * h;
        let transition = ah.clone().exp();
        let van_loan = |q: &DMatrix<f64>| -> DMatrix<f64> {
            // exp([[−Aᵀ, Q], [0, A]] h) = [[·, G], [0, e^{Ah}]]; ∫₀ʰ e^{Aᵀs} Q e^{As} ds = e^{Ah}ᵀ G.
            let mut c = DMatrix::<f64>::zeros(2 * N, 2 * N);
            c.view_mut((0, 0), (N, N)).copy_from(&(-ah.transpose()));
            c.view_mut((0, N), (N, N)).copy_from(&(q * h));
            c.view_mut((N, N), (N, N)).copy_from(&ah);
            let e = c.exp();
            let g = e.view((0, N), (N, N)).into_owned();
            transition.transpose() * g
        };
        let work = van_loan(&self.work_form);
        let dissipation = van_loan(&self.dissipation_form);
        StepOperators {
            h,
            transition,
            work,
            dissipation,
        }
    }

    fn augmented(&self, inputs: &InputJets) -> nalgebra::DVector<f64> {
        let mut x = nalgebra::DVector::<f64>::zeros(N);
        for (i, v) in self.body.iter().enumerate() {
            x[i] = *v;
        }
        x[ONE] = 1.0;
        for (input, jet) in inputs.iter().enumerate() {
            for (order, v) in jet.iter().enumerate() {
                x[chain(input, order)] = *v;
            }
        }
        x
    }

    /// A step size is finite, > 0 and within the work limit of one call.
    fn check_step_size(&self, h: f64) -> Result<(), String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("step size {h} must be finite and > 0"));
        }
        let half_periods = self.params.fastest_rate() * h / std::f64::consts::PI;
        if half_periods > limits::MAX_HALF_PERIODS_PER_STEP {
            return Err(format!(
                "a step of {h:e} s is beyond the work limit of one call: it spans {half_periods:.3e} \
                 half-periods of the fastest motion, at most {:e}; valid steps at these parameters \
                 are up to {:.6e} s",
                limits::MAX_HALF_PERIODS_PER_STEP,
                limits::MAX_HALF_PERIODS_PER_STEP * std::f64::consts::PI
                    / self.params.fastest_rate()
            ));
        }
        Ok(())
    }

    /// Advances exactly by `h` > 0 with the bolster-center inputs given as polynomials over
    /// the step (value and derivatives 1..=3 at the current time).
    pub fn step(&mut self, h: f64, inputs: &InputJets) -> Result<(), String> {
        self.check_step_size(h)?;
        if inputs.iter().flatten().any(|v| !v.is_finite()) {
            return Err("the bolster inputs must be finite".into());
        }
        let x0 = self.augmented(inputs);
        let ops = self
            .operators(h)
            .ok_or("internal error: no step operators")?;
        let x1 = &ops.transition * &x0;
        let dw = x0.dot(&(&ops.work * &x0));
        let dd = x0.dot(&(&ops.dissipation * &x0));
        let body = [x1[0], x1[1], x1[2], x1[3]];
        if body.iter().any(|v| !v.is_finite()) {
            return Err("the car-body state is not finite".into());
        }
        self.body = body;
        self.center_plate_work += dw;
        self.damping_energy += dd;
        self.time += h;
        Ok(())
    }

    /// Center-plate forces (front, rear) of the bolsters on the car body [N], + up.
    pub fn center_plate_forces(&self, inputs: &[f64; 4]) -> [f64; 2] {
        let (delta, rate) = self.deflections(inputs);
        let p = self.params.static_center_plate_load();
        let (k, c) = (
            self.params.center_plate_stiffness,
            self.params.center_plate_damping,
        );
        [
            p + k * delta[0] + c * rate[0],
            p + k * delta[1] + c * rate[1],
        ]
    }

    /// Deflection increments and rates (front, rear).
    fn deflections(&self, inputs: &[f64; 4]) -> ([f64; 2], [f64; 2]) {
        let [z, zd, th, thd] = self.body;
        let l = self.params.bogie_half_spacing;
        (
            [inputs[0] - (z + l * th), inputs[2] - (z - l * th)],
            [inputs[1] - (zd + l * thd), inputs[3] - (zd - l * thd)],
        )
    }

    /// Bounce and pitch accelerations [m/s², rad/s²] with the current inputs.
    pub fn accelerations(&self, inputs: &[f64; 4]) -> [f64; 2] {
        let [ff, fr] = self.center_plate_forces(inputs);
        let p = &self.params;
        [
            (ff + fr) / p.mass - p.gravity,
            p.bogie_half_spacing * (ff - fr) / p.pitch_inertia,
        ]
    }

    /// Kinetic energy of the car body [J].
    pub fn kinetic_energy(&self) -> f64 {
        let [_, zd, _, thd] = self.body;
        0.5 * self.params.mass * zd * zd + 0.5 * self.params.pitch_inertia * thd * thd
    }

    /// Potential energy [J]: gravity M g z plus the center-plate springs Σ (PΔ + kΔ²/2)
    /// (zero at the static equilibrium on bolsters at zero).
    pub fn potential_energy(&self, inputs: &[f64; 4]) -> f64 {
        let (delta, _) = self.deflections(inputs);
        let p = self.params.static_center_plate_load();
        let k = self.params.center_plate_stiffness;
        self.params.mass * self.params.gravity * self.body[0]
            + delta.iter().map(|d| p * d + 0.5 * k * d * d).sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn van_loan_work_matches_fine_quadrature() {
        let p = CarBodyParameters {
            center_plate_damping: 3.0e5,
            ..Default::default()
        };
        let mut b = CarBody::new(p, 0.0, [1e-3, 0.02, 1e-4, -0.003]).unwrap();
        let jets = [
            [0.002, 0.01, -0.3, 2.0],
            [0.01, -0.3, 2.0, 5.0],
            [-0.001, 0.02, 0.4, -1.0],
            [0.02, 0.4, -1.0, 3.0],
        ];
        let h = 2e-3;
        // Reference: many small exact steps of the sampled polynomial inputs, power by Simpson.
        let mut fine = b.clone();
        let n = 2000;
        let dt = h / n as f64;
        let mut work = 0.0;
        let power = |c: &CarBody, s: f64| {
            let u = eval(&jets, s);
            let f = c.center_plate_forces(&u);
            f[0] * u[1] + f[1] * u[3]
        };
        for i in 0..n {
            let s0 = i as f64 * dt;
            let p0 = power(&fine, s0);
            let mut mid = fine.clone();
            mid.step(dt / 2.0, &shift(&jets, s0)).unwrap();
            let pm = power(&mid, s0 + dt / 2.0);
            fine.step(dt, &shift(&jets, s0)).unwrap();
            let p1 = power(&fine, s0 + dt);
            work += dt / 6.0 * (p0 + 4.0 * pm + p1);
        }
        b.step(h, &jets).unwrap();
        assert!((b.center_plate_work() - work).abs() < 1e-9 * work.abs().max(1.0));
        for i in 0..4 {
            assert!((b.body()[i] - fine.body()[i]).abs() < 1e-12 * (1.0 + b.body()[i].abs()));
        }
    }

    fn eval(jets: &InputJets, s: f64) -> [f64; 4] {
        let mut u = [0.0; 4];
        for (i, j) in jets.iter().enumerate() {
            u[i] = j[0] + j[1] * s + j[2] * s * s / 2.0 + j[3] * s * s * s / 6.0;
        }
        u
    }

    fn shift(jets: &InputJets, s: f64) -> InputJets {
        let mut out = [[0.0; 4]; 4];
        for (i, j) in jets.iter().enumerate() {
            out[i] = [
                j[0] + j[1] * s + j[2] * s * s / 2.0 + j[3] * s * s * s / 6.0,
                j[1] + j[2] * s + j[3] * s * s / 2.0,
                j[2] + j[3] * s,
                j[3],
            ];
        }
        out
    }

    #[test]
    fn reused_operators_on_a_host_grid_agree_with_fresh_ones_to_the_rounding_of_time() {
        // A master's grid tc = k h: the effective steps (tc + h) − t differ from h in the last
        // bits of t. Reference: fresh operators for every effective step (a rebuilt body).
        let p = CarBodyParameters {
            center_plate_damping: 3.0e5,
            ..Default::default()
        };
        let h = 1e-4;
        let mut cached = CarBody::new(p, 0.0, [1e-3, 0.02, 1e-4, -0.003]).unwrap();
        let mut fresh = cached.clone();
        let mut differing_steps = 0;
        let mut worst: f64 = 0.0;
        for k in 0..2000 {
            let t = cached.time();
            // The grid; every 50th step ends 1e-10 s early (the next one catches up): sizes
            // that must not reuse the grid's operators (a loose tolerance fails the bound).
            let early = if k % 50 == 49 { 1e-10 } else { 0.0 };
            let h_eff = ((k + 1) as f64 * h - early) - t;
            differing_steps += usize::from(h_eff != h && (h_eff - h).abs() < 1e-15);
            let s = (k as f64 * h * 40.0).sin();
            let jets = [[1e-3 * s, 0.04 * s, 0.0, 0.0]; 4];
            cached.step(h_eff, &jets).unwrap();
            let state = CarBodyState {
                step_size: None,
                ..fresh.state()
            };
            let mut rebuilt = CarBody::from_state(&state).unwrap();
            rebuilt.step(h_eff, &jets).unwrap();
            fresh = rebuilt;
            for (a, b) in cached.body().iter().zip(fresh.body()) {
                worst = worst.max((a - b).abs());
            }
        }
        eprintln!("{differing_steps} steps off the grid's h; worst difference {worst:e} m");
        assert!(
            differing_steps > 100,
            "the grid must exercise the tolerance: {differing_steps}"
        );
        // Per step |ẋ| · 4 ε (t + h) with |ẋ| < 0.1, summed over the steps: below 2e-14.
        assert!(
            worst < 2e-14,
            "cached and fresh operators differ by {worst:e}"
        );
        let dw = (cached.center_plate_work() - fresh.center_plate_work()).abs();
        assert!(
            dw < 1e-9 * fresh.center_plate_work().abs().max(1.0),
            "work differs by {dw:e}"
        );
    }
}
