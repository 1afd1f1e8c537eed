//! The outputs and jets at the current time, the isolation rates of eq (22).

use super::*;

/// Every derived quantity at the current time.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Outputs {
    /// Time [s].
    pub time: f64,
    /// Y_b relative to the side frame [m].
    pub bolster_displacement: f64,
    /// Ẏ_b [m/s].
    pub bolster_velocity: f64,
    /// Ÿ_b [m/s²] (0 while stuck).
    pub bolster_acceleration: f64,
    /// Y_w = Γ Y_b [m] (constraints 1a, 1b).
    pub wedge_vertical_displacement: f64,
    /// X_w = tan γ Y_w [m] (1a).
    pub wedge_horizontal_displacement: f64,
    /// Contact forces on one wedge (while stuck: the midpoint of the admissible set).
    pub forces: ContactForces,
    /// Vertical force of the suspension on the side frame, + down [N].
    pub force_on_side_frame: f64,
    /// Energy dissipated by friction [J].
    pub friction_energy: f64,
    /// Stuck.
    pub sticking: bool,
    /// Stick intervals entered.
    pub stick_count: u64,
    /// +1 up, -1 down, 0 stuck.
    pub sliding_direction: i32,
    /// A normal force is negative.
    pub contact_lost: bool,
    /// Side-frame displacement Y_s [m].
    pub excitation_displacement: f64,
    /// Side-frame velocity [m/s].
    pub excitation_velocity: f64,
    /// Side-frame acceleration [m/s²].
    pub excitation_acceleration: f64,
    /// External force on the bolster [N].
    pub bolster_external_force: f64,
    /// Eq (22) over the completed periods, RMS about the mean [dB].
    pub isolation_rate: f64,
    /// Eq (22) over the completed periods, RMS including the static offset [dB].
    pub isolation_rate_with_offset: f64,
    /// Completed excitation periods.
    pub completed_periods: u64,
}

/// Completed periods and the bits of their two integrals, with the isolation rates of eq (22).
pub(super) type IsolationMemo = ([u64; 3], (f64, f64));

impl Simulator {
    /// Y_b and its first three time derivatives now (zero rates while stuck).
    pub fn bolster_jet(&self) -> [f64; 4] {
        let y = self.state.bolster_displacement;
        let Mode::Slide(dir) = self.state.mode else {
            return [y, 0.0, 0.0, 0.0];
        };
        let m = self.coefficients.mode(dir);
        let t = self.state.time;
        let acc = self.base_acceleration(t).jet(0.0);
        let force = self.external_force(t).jet(0.0);
        let v = self.state.bolster_velocity;
        let q = self.params.gravity + acc[0];
        let a = ModeCoefficients::eval(&m.acceleration, y, q, force[0]);
        let j = -m.f * v - m.l * acc[1] + m.e * force[1];
        [y, v, a, j]
    }

    /// Side-frame displacement, velocity and acceleration now, each with its first two time
    /// derivatives (of its own signal: with inputs, of the host's polynomial for it).
    pub fn excitation_jets(&self) -> [[f64; 3]; 3] {
        let t = self.state.time;
        match self.excitation.source {
            ExcitationSource::InternalHarmonic => {
                let w = self.excitation.angular_frequency();
                let x = Signal {
                    omega: w,
                    cos_amplitude: self.excitation.amplitude,
                    sin_amplitude: 0.0,
                    poly: [0.0; 4],
                };
                let j = x.jet(t);
                [
                    [j[0], j[1], j[2]],
                    [j[1], j[2], j[3]],
                    [j[2], j[3], w.powi(4) * j[0]],
                ]
            }
            ExcitationSource::Inputs => {
                let i = &self.state.inputs;
                let dt = t - i.reference_time;
                let f = |s: &Signal| {
                    let j = s.jet(dt);
                    [j[0], j[1], j[2]]
                };
                [
                    f(&i.side_frame_displacement),
                    f(&i.side_frame_velocity),
                    f(&i.side_frame_acceleration),
                ]
            }
        }
    }

    /// Every output at the current time.
    pub fn outputs(&self) -> Outputs {
        let s = &self.state;
        let p = &self.params;
        let t = s.time;
        let y = s.bolster_displacement;
        let load = self.loading(y, t);
        let (forces, acc) = match s.mode {
            Mode::Slide(dir) => {
                let m = self.coefficients.mode(dir);
                let q = load.apparent_gravity(p);
                (
                    ContactForces::sliding(p, m, &load),
                    ModeCoefficients::eval(&m.acceleration, y, q, load.bolster_external_force),
                )
            }
            Mode::Stick => (self.stuck_forces(y, t), 0.0),
        };
        let [yd, vd, ad] = match self.excitation.source {
            ExcitationSource::InternalHarmonic => self.excitation.harmonic_motion(t),
            ExcitationSource::Inputs => {
                let i = &s.inputs;
                let dt = t - i.reference_time;
                [
                    i.side_frame_displacement.value(dt),
                    i.side_frame_velocity.value(dt),
                    i.side_frame_acceleration.value(dt),
                ]
            }
        };
        let gam = self.wedge_angles.displacement_ratio();
        let (iso, iso_offset) = self.isolation_rates();
        let horizontal = self.horizontal_ratio;
        Outputs {
            time: t,
            bolster_displacement: y,
            bolster_velocity: s.bolster_velocity,
            bolster_acceleration: acc,
            wedge_vertical_displacement: gam * y,
            wedge_horizontal_displacement: horizontal * y,
            forces,
            force_on_side_frame: forces.force_on_side_frame_with(p, &self.wedge_angles, y),
            friction_energy: self.statistics().friction_energy,
            sticking: s.mode == Mode::Stick,
            stick_count: s.stick_count,
            sliding_direction: s.mode.sign(),
            contact_lost: forces.contact_lost(),
            excitation_displacement: yd,
            excitation_velocity: vd,
            excitation_acceleration: ad,
            bolster_external_force: load.bolster_external_force,
            isolation_rate: iso,
            isolation_rate_with_offset: iso_offset,
            completed_periods: s.completed_periods,
        }
    }

    /// Eq (22) over the completed periods: (about the mean, with the static offset) [dB];
    /// 0 before the first period completes, within ±300 dB (`isolation_rate_db`).
    pub(super) fn isolation_rates(&self) -> (f64, f64) {
        let s = &self.state;
        let key = [
            s.completed_periods,
            s.period_integral_displacement.to_bits(),
            s.period_integral_displacement_squared.to_bits(),
        ];
        match self.isolation_memo.get() {
            Some((k, rates)) if k == key => rates,
            _ => {
                let rates = self.isolation_rates_uncached();
                self.isolation_memo.set(Some((key, rates)));
                rates
            }
        }
    }

    pub(super) fn isolation_rates_uncached(&self) -> (f64, f64) {
        let s = &self.state;
        let e = &self.excitation;
        if s.completed_periods == 0 || e.frequency <= 0.0 || e.amplitude <= 0.0 {
            return (0.0, 0.0);
        }
        let p = &self.params;
        let w0 = p.natural_angular_frequency();
        let scale = w0 * w0 / p.gravity;
        let duration = s.completed_periods as f64 / e.frequency;
        let mean = s.period_integral_displacement / duration;
        let mean_square = s.period_integral_displacement_squared / duration;
        let a = scale * e.amplitude;
        let psi = e.angular_frequency() / w0;
        let db = |rms: f64| isolation_rate_db(scale * rms, a, psi);
        (
            db((mean_square - mean * mean).max(0.0).sqrt()),
            db(mean_square.max(0.0).sqrt()),
        )
    }
}
