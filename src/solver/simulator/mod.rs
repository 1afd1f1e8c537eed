//! The simulator: advances a [`SolverState`] through its events to any time.

use serde::{Deserialize, Serialize};

use super::events::{first_zero, sign_after, GuardJet};
use super::exact::{
    angles_at, motion_with_angles, DirectForm, Motion, SlideSegment, SlideStatistics, TrigCache,
};
use super::pair::F2;
use super::trig::sin_cos;
use super::{
    Excitation, ExcitationSource, Horizon, InputTrajectory, Method, Mode, Signal, SolverState,
    StatisticsMark, StickRule,
};
use crate::model::limits;
use crate::model::{
    isolation_rate_db, Coefficients, ContactForces, Loading, ModeCoefficients, ModelError,
    Parameters, SlidingDirection, StaticLine, WedgeAngles,
};

mod advance;
mod forcing;
mod grid;
mod me;
mod outputs;
mod quadrature;
mod rk4;
mod slide;
mod statistics;
mod stick;
#[cfg(test)]
mod tests;

use advance::*;
use grid::*;
pub use me::{MeUpdate, ME_EVENT_TIME_TOLERANCE, ME_INDICATORS, ME_STATES};
pub use outputs::Outputs;
use outputs::*;
use quadrature::*;
use slide::*;
pub use statistics::Statistics;
use stick::*;

/// Choices of the numerical method and the stick rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolverOptions {
    /// Integration method.
    pub method: Method,
    /// Stick rule at ẏ = 0.
    pub stick_rule: StickRule,
    /// Integrate friction energy and displacement statistics (isolation rate).
    pub track_statistics: bool,
    /// Stop `advance_to` at the exact time a normal force turns negative while sliding.
    pub stop_at_contact_loss: bool,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            method: Method::Exact,
            stick_rule: StickRule::Band,
            track_statistics: true,
            stop_at_contact_loss: false,
        }
    }
}

/// What made the mode change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// Ẏ_b reached zero while sliding.
    VelocityZero,
    /// The forcing left the stick region.
    StickExit,
}

/// One mode switch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Event time [s].
    pub time: f64,
    /// Cause.
    pub kind: EventKind,
    /// Mode before.
    pub from: Mode,
    /// Mode after.
    pub to: Mode,
    /// Bolster displacement at the event [m].
    pub bolster_displacement: f64,
}

/// How an advance ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Advance {
    /// The target time was reached.
    Completed,
    /// A normal force turned negative (only with `stop_at_contact_loss`); the state is at `time`.
    ContactLost {
        /// Exact time of the loss of contact [s].
        time: f64,
    },
}

/// The friction-wedge suspension in time.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulator {
    params: Parameters,
    coefficients: Coefficients,
    options: SolverOptions,
    excitation: Excitation,
    state: SolverState,
    active: Option<Active>,
    /// Initial bolster displacement and velocity.
    initial: (f64, f64),
    /// Last forcing signals computed, with their time (inputs and excitation are fixed for a
    /// given state; cleared whenever the inputs change).
    signals_memo: std::cell::Cell<Option<(f64, Signal, Signal)>>,
    /// The armed fast path.
    grid: Grid,
    /// The closed-form statistics of the current slide, set with it (`None`: quadrature, or
    /// statistics not tracked).
    slide_stats: Option<SlideStatistics>,
    /// X_w / Y_b = tan γ · Γ (a parameter's function: computed once).
    horizontal_ratio: f64,
    /// The angles' functions the statics of a stick and the outputs need (computed once).
    wedge_angles: WedgeAngles,
    /// The isolation rates of the last completed period count and its integrals (they change
    /// only at period boundaries).
    isolation_memo: std::cell::Cell<Option<IsolationMemo>>,
}

impl Simulator {
    /// Validates everything and puts the system at its initial state at t = 0.
    pub fn new(
        params: Parameters,
        excitation: Excitation,
        options: SolverOptions,
        initial_displacement: f64,
        initial_velocity: f64,
    ) -> Result<Self, ModelError> {
        let coefficients = Coefficients::for_parameters(&params)?;
        let max_frequency = limits::ANGULAR_FREQUENCY.1 / (2.0 * std::f64::consts::PI);
        limits::within(
            "excitation_amplitude",
            excitation.amplitude,
            (0.0, limits::MAX_LENGTH),
            "m",
        )?;
        limits::within(
            "excitation_frequency",
            excitation.frequency,
            (0.0, max_frequency),
            "Hz",
        )?;
        limits::magnitude(
            "initial_bolster_displacement",
            initial_displacement,
            limits::MAX_LENGTH,
            "m",
        )?;
        limits::magnitude(
            "initial_bolster_velocity",
            initial_velocity,
            limits::MAX_VELOCITY,
            "m/s",
        )?;
        let mut sim = Self {
            params,
            coefficients,
            options,
            excitation,
            state: SolverState::initial(initial_displacement, initial_velocity),
            active: None,
            initial: (initial_displacement, initial_velocity),
            signals_memo: std::cell::Cell::new(None),
            grid: Grid::OFF,
            slide_stats: None,
            horizontal_ratio: params.side_frame_angle.tan() * params.wedge_displacement_ratio(),
            wedge_angles: WedgeAngles::of(&params),
            isolation_memo: std::cell::Cell::new(None),
        };
        sim.decide_initial_mode();
        Ok(sim)
    }

    /// The mode at the start, from the initial velocity, else by the stick rule with the
    /// current inputs.
    pub(super) fn decide_initial_mode(&mut self) {
        let (t, y, v) = (
            self.state.time,
            self.state.bolster_displacement,
            self.state.bolster_velocity,
        );
        self.state.mode = if v > 0.0 {
            Mode::Slide(SlidingDirection::Up)
        } else if v < 0.0 {
            Mode::Slide(SlidingDirection::Down)
        } else {
            self.decide(y, t)
        };
        self.state.fresh_start = v == 0.0;
        self.state.stick_count = u64::from(self.state.mode == Mode::Stick);
        self.active = None;
    }

    /// Restarts from the initial state at `start_time` with the current inputs (their
    /// polynomials taken about `start_time`), deciding the initial mode there.
    pub fn start_at(&mut self, start_time: f64) -> Result<(), ModelError> {
        limits::magnitude("startTime", start_time, limits::MAX_STATE, "s")?;
        self.disarm();
        let mut inputs = self.state.inputs;
        inputs.reference_time = start_time;
        let mut state = SolverState::initial(self.initial.0, self.initial.1);
        state.time = start_time;
        state.start_time = start_time;
        state.anchor.time = start_time;
        state.inputs = inputs;
        self.state = state;
        self.signals_memo.set(None);
        self.decide_initial_mode();
        Ok(())
    }

    /// The parameters.
    pub fn parameters(&self) -> &Parameters {
        &self.params
    }

    /// The coefficients of both sliding modes.
    pub fn coefficients(&self) -> &Coefficients {
        &self.coefficients
    }

    /// The excitation.
    pub fn excitation(&self) -> &Excitation {
        &self.excitation
    }

    /// The options.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Changes the options (method, stick rule, statistics, contact-loss stop) from now on.
    pub fn set_options(&mut self, options: SolverOptions) {
        if options == self.options {
            // Nothing to re-derive: the armed grid path stays armed.
            return;
        }
        self.disarm();
        // The statistics so far, by the closed form of the mode they were marked in.
        self.settle_statistics();
        if options != self.options {
            // Guards and certified horizons depend on the options.
            self.active = None;
            self.state.horizon = Horizon::Unknown;
        }
        self.options = options;
        self.arm();
    }

    /// The state.
    pub fn state(&self) -> &SolverState {
        &self.state
    }

    /// Replaces the state (restoring a saved one); rejects non-finite values.
    pub fn set_state(&mut self, state: SolverState) -> Result<(), ModelError> {
        state.check_bounded()?;
        self.disarm();
        let previous = std::mem::replace(&mut self.state, state);
        self.active = None;
        self.slide_stats = None;
        self.signals_memo.set(None);
        if !self.statistics_mark_fits() {
            self.state = previous;
            self.signals_memo.set(None);
            return Err(ModelError::other(
                "state",
                "the statistics mark is not finite or does not fit the mode (a slide's needs \
                 the closed form of its statistics)",
            ));
        }
        if self.options.method != Method::Exact {
            // The paper's RK4 adds its own steps' integrals.
            self.settle_statistics();
        }
        Ok(())
    }

    /// Sets the host inputs for the coming advance; when they describe other functions of
    /// time, the current mode's closed form is re-rooted at the current state.
    pub fn set_inputs(&mut self, inputs: InputTrajectory) {
        if self.state.inputs.same_function(&inputs) {
            // The same functions of time (constants, whatever their reference time): the
            // closed form, its horizon, the forcing signals and the armed grid path still hold.
            self.state.inputs = inputs;
            return;
        }
        self.disarm();
        // The statistics up to now, by the closed form of the old inputs.
        self.settle_statistics();
        self.state.inputs = inputs;
        self.signals_memo.set(None);
        self.reanchor();
        // At rest the stick rule decides with the new inputs at once, so the outputs read
        // before the next step belong to the motion that follows.
        if self.options.method == Method::Exact && self.state.bolster_velocity == 0.0 {
            let (t, y) = (self.state.time, self.state.bolster_displacement);
            let to = self.decide(y, t);
            if to != self.state.mode {
                self.state.mode = to;
                self.state.fresh_start = to != Mode::Stick;
                self.state.event_count += 1;
                if to == Mode::Stick {
                    self.state.stick_count += 1;
                }
            }
        }
        self.arm();
    }

    pub(super) fn reanchor(&mut self) {
        self.state.anchor = super::Anchor {
            time: self.state.time,
            displacement: self.state.bolster_displacement,
            velocity: self.state.bolster_velocity,
        };
        self.state.trig = super::TrigCache::default();
        self.state.quadrature_trig = [super::TrigCache::default(); 6];
        self.state.horizon = Horizon::Unknown;
        self.active = None;
    }

    /// The angular frequency of the internal excitation (0 with external inputs) [rad/s].
    pub(super) fn excitation_angular_frequency(&self) -> f64 {
        match self.excitation.source {
            ExcitationSource::InternalHarmonic => self.excitation.angular_frequency(),
            ExcitationSource::Inputs => 0.0,
        }
    }

    pub(super) fn next_period_boundary(&self) -> Option<f64> {
        let e = &self.excitation;
        if !self.options.track_statistics
            || e.source != ExcitationSource::InternalHarmonic
            || e.frequency <= 0.0
        {
            return None;
        }
        Some(self.state.start_time + (self.state.completed_periods + 1) as f64 / e.frequency)
    }
}
