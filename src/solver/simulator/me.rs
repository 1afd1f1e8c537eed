//! Model Exchange: the host integrates the continuous states (Y_b, Ẏ_b, the friction energy
//! and the two displacement integrals) from their derivatives; the simulator gives those, the
//! event indicators and the event iteration. The mode decisions are the Co-Simulation
//! solver's (`decide`, `stick_guards`, `exit_direction`, `switch`), taken at the state the
//! host located.

use super::*;

/// Continuous states: Y_b, Ẏ_b, friction energy, ∫Y_b dt, ∫Y_b² dt.
pub const ME_STATES: usize = 5;

/// Event indicators: the slide's velocity zero, contact, and up to 8 stick guards.
pub const ME_INDICATORS: usize = 10;

/// The time within which a host's located event counts as the zero of its indicator [s]: a
/// value within this of its zero by its slope is taken as zero.
pub const ME_EVENT_TIME_TOLERANCE: f64 = 1e-9;

/// The largest count of completed periods the event iteration sets at once: 2^53, counted
/// exactly in an f64.
const MAX_EXACT_PERIODS: f64 = 9_007_199_254_740_992.0;

/// True when the function with the Taylor jet `j` (value, first and second derivatives) is
/// negative just after now, a value within [`ME_EVENT_TIME_TOLERANCE`] of its zero counting
/// as zero (the host located the event to its own tolerance).
fn leaves_after(j: [f64; 3]) -> bool {
    let tolerance = j[1].abs() * ME_EVENT_TIME_TOLERANCE;
    if j[0].abs() <= tolerance {
        sign_after([0.0, j[1], j[2]]) < 0.0
    } else {
        j[0] < 0.0
    }
}

/// What one event iteration did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeUpdate {
    /// The mode switched (the event, for the log).
    pub event: Option<Event>,
    /// A continuous state was re-initialized (Ẏ_b := 0 at a velocity zero).
    pub states_changed: bool,
    /// Excitation periods completed at this instant.
    pub periods: u64,
}

impl Simulator {
    /// The continuous states.
    pub fn me_states(&self) -> [f64; ME_STATES] {
        let (s, i) = (&self.state, self.statistics());
        [
            s.bolster_displacement,
            s.bolster_velocity,
            i.friction_energy,
            i.integral_displacement,
            i.integral_displacement_squared,
        ]
    }

    /// Sets the time and the continuous states as the host has them (the statistics settled at
    /// the host's values); the discrete state (mode, counts) stays. Refused, with nothing changed, when the result is not bounded.
    pub fn me_set(&mut self, time: f64, x: &[f64; ME_STATES]) -> Result<(), ModelError> {
        let mut next = self.state;
        next.time = time;
        [
            next.bolster_displacement,
            next.bolster_velocity,
            next.friction_energy,
            next.integral_displacement,
            next.integral_displacement_squared,
        ] = *x;
        // The host's values are the integrals now: nothing of a closed form is pending.
        next.statistics_mark = StatisticsMark::Settled;
        next.check_bounded()?;
        self.state = next;
        Ok(())
    }

    /// Sets the inputs the host has set, without any decision (a mode changes only in the
    /// event iteration).
    pub fn me_set_inputs(&mut self, inputs: InputTrajectory) {
        self.disarm();
        self.state.inputs = inputs;
        self.signals_memo.set(None);
        self.active = None;
    }

    /// Ÿ_b of the sliding law `dir` at the current state.
    fn me_acceleration(&self, dir: SlidingDirection) -> f64 {
        let y = self.state.bolster_displacement;
        let load = self.loading(y, self.state.time);
        let m = self.coefficients.mode(dir);
        ModeCoefficients::eval(
            &m.acceleration,
            y,
            load.apparent_gravity(&self.params),
            load.bolster_external_force,
        )
    }

    /// The derivatives of the continuous states at the current time, states and inputs.
    pub fn me_derivatives(&self) -> [f64; ME_STATES] {
        let s = &self.state;
        let y = s.bolster_displacement;
        match s.mode {
            Mode::Stick => [0.0, 0.0, 0.0, y, y * y],
            Mode::Slide(dir) => {
                let v = s.bolster_velocity;
                let load = self.loading(y, s.time);
                let forces =
                    ContactForces::sliding(&self.params, self.coefficients.mode(dir), &load);
                [
                    v,
                    self.me_acceleration(dir),
                    forces.friction_power(&self.params, v),
                    y,
                    y * y,
                ]
            }
        }
    }

    /// The smaller normal force at the current state [N].
    fn me_normal_force(&self) -> f64 {
        let f = self.outputs_forces();
        f.normal_side_frame.min(f.normal_bolster)
    }

    fn outputs_forces(&self) -> ContactForces {
        let s = &self.state;
        let y = s.bolster_displacement;
        match s.mode {
            Mode::Slide(dir) => ContactForces::sliding(
                &self.params,
                self.coefficients.mode(dir),
                &self.loading(y, s.time),
            ),
            Mode::Stick => self.stuck_forces(y, s.time),
        }
    }

    /// The event indicators; an event is a crossing to ≤ 0, and none is 0 just after an
    /// event iteration. 0: while sliding, s·Ẏ_b + max(0, s·Ÿ_b)/ω (its first zero is the
    /// velocity zero; positive when a slide leaves rest). 1: the smaller normal force, negated
    /// while a loss of contact goes on (`contact_lost`). 2–9: the stick guards of the rule.
    /// Inactive slots are 1.
    pub fn me_indicators(&self, contact_lost: bool) -> [f64; ME_INDICATORS] {
        let mut z = [1.0; ME_INDICATORS];
        let s = &self.state;
        let nonzero = |v: f64| if v == 0.0 { f64::MIN_POSITIVE } else { v };
        match s.mode {
            Mode::Slide(dir) => {
                let sign = dir.sign();
                let tau = 1.0
                    / limits::fastest_angular_frequency(
                        &self.coefficients,
                        self.excitation_angular_frequency(),
                    );
                let a = self.me_acceleration(dir);
                z[0] = nonzero(sign * s.bolster_velocity + tau * (sign * a).max(0.0));
            }
            Mode::Stick => {
                let g = self.stick_guards(s.bolster_displacement, s.time);
                for k in 0..g.len {
                    z[2 + k] = nonzero(g.signals[k].value(0.0));
                }
            }
        }
        let n = self.me_normal_force();
        z[1] = nonzero(if contact_lost { -n } else { n });
        z
    }

    /// True when a normal force is negative at the current state.
    pub fn me_contact_lost(&self) -> bool {
        self.me_normal_force() < 0.0
    }

    /// One event iteration at the current time and states: completed excitation periods,
    /// then the mode switch that is due (a stick exit, or the velocity zero of a slide with
    /// Ẏ_b := 0 and the stick rule's decision), decided as the Co-Simulation solver decides.
    /// A second call at the same instant finds nothing to do.
    pub fn me_update(&mut self) -> MeUpdate {
        let mut u = MeUpdate::default();
        // A jump of the host's time may cross many periods (fmi2SetTime(1e9) crosses 7e9 at
        // 7 Hz): all but the last two are counted at once (their period integrals are those
        // of now, as if counted one by one), at most 2^53 (an exact count); the last ones
        // one by one, a bounded number of rounds (at a time so large that a period does not
        // change it, the boundary never passes and the statistics stop, as in Co-Simulation).
        if self
            .next_period_boundary()
            .is_some_and(|tp| tp <= self.state.time + ME_EVENT_TIME_TOLERANCE)
        {
            let s = &mut self.state;
            let crossed = ((s.time - s.start_time) * self.excitation.frequency - 2.0).floor();
            if crossed > s.completed_periods as f64 {
                let n = crossed.min(MAX_EXACT_PERIODS) as u64;
                u.periods += n - s.completed_periods;
                s.completed_periods = n;
                s.period_integral_displacement = s.integral_displacement;
                s.period_integral_displacement_squared = s.integral_displacement_squared;
            }
        }
        // A host reaches the time event to its rounding: within the tolerance counts.
        for _ in 0..8 {
            let Some(tp) = self.next_period_boundary() else {
                break;
            };
            if tp > self.state.time + ME_EVENT_TIME_TOLERANCE {
                break;
            }
            let s = &mut self.state;
            s.completed_periods += 1;
            s.period_integral_displacement = s.integral_displacement;
            s.period_integral_displacement_squared = s.integral_displacement_squared;
            u.periods += 1;
        }
        let (t, y) = (self.state.time, self.state.bolster_displacement);
        match self.state.mode {
            Mode::Stick => {
                let g = self.stick_guards(y, t);
                let exit = (0..g.len).find(|&k| {
                    let j = g.signals[k].jet(0.0);
                    leaves_after([j[0], j[1], j[2]])
                });
                if let Some(k) = exit {
                    let dir = g.exit[k].unwrap_or_else(|| self.exit_direction(y, t));
                    u.states_changed = self.state.bolster_velocity != 0.0;
                    u.event = Some(self.switch(EventKind::StickExit, Mode::Slide(dir), t, y));
                }
            }
            Mode::Slide(dir) => {
                let sign = dir.sign();
                let (v, a) = (self.state.bolster_velocity, self.me_acceleration(dir));
                if leaves_after([sign * v, sign * a, 0.0]) {
                    u.states_changed = v != 0.0;
                    self.state.bolster_velocity = 0.0;
                    let to = self.decide(y, t);
                    u.event = Some(self.switch(EventKind::VelocityZero, to, t, y));
                }
            }
        }
        u
    }

    /// The next time event: the end of the excitation period (statistics of the isolation
    /// rate).
    pub fn me_next_event_time(&self) -> Option<f64> {
        self.next_period_boundary()
            .filter(|&tp| tp > self.state.time)
    }

    /// Nominal magnitudes of the continuous states: the excitation amplitude (or the static
    /// deflection) for Y_b, that times the fastest angular frequency for Ẏ_b, and their
    /// products with the static normal force, the period and the amplitude for the others.
    pub fn me_nominals(&self) -> [f64; ME_STATES] {
        let y_static =
            (self.params.gravity / self.params.natural_angular_frequency().powi(2)).abs();
        let y = self.excitation.amplitude.max(y_static).max(1e-4);
        let w = limits::fastest_angular_frequency(
            &self.coefficients,
            self.excitation_angular_frequency(),
        );
        let period = if self.excitation.frequency > 0.0 {
            (1.0 / self.excitation.frequency).max(1.0)
        } else {
            1.0
        };
        let weight = self.params.bolster_mass * self.params.gravity;
        [y, y * w, (weight * y).max(1e-9), y * period, y * y * period]
    }
}
