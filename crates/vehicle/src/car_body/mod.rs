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

use crate::common::limits;

mod parameters;
#[cfg(test)]
mod tests;

pub use parameters::CarBodyParameters;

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
