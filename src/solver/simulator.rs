//! The simulator: advances a [`SolverState`] through its events to any time.

use serde::{Deserialize, Serialize};

use super::events::{first_zero, sign_after, GuardJet};
use super::exact::{
    angles_at, cached_angles, DirectForm, Motion, SlideSegment, SlideStatistics, TrigCache,
};
use super::trig::sin_cos;
use super::{
    Excitation, ExcitationSource, Horizon, InputTrajectory, Method, Mode, Signal, SolverState,
    StickRule,
};
use crate::model::limits;
use crate::model::{
    isolation_rate_db, Coefficients, ContactForces, Loading, ModeCoefficients, ModelError,
    Parameters, SlidingDirection, StaticLine,
};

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

/// Work limit of one call of `advance_to`: half-periods of the fastest motion (both sliding
/// modes' natural frequencies and the excitation) that one call may span. At the Table 1
/// parameters that is a span of about 3000 s; a longer call is refused before any work.
pub const MAX_HALF_PERIODS_PER_ADVANCE: f64 = 1e5;
/// Work limit of one call with the paper's RK4: its fixed steps (0.001 in τ = ω0 t).
pub const MAX_RK4_STEPS_PER_ADVANCE: f64 = 1e7;
/// Mode switches per half-period of the fastest motion that a non-Zeno motion stays below
/// (a slide between two velocity zeros lasts about a half-period; a stick ends where a
/// forcing signal crosses a guard), and the switches allowed in any call on top of them
/// (guards crossed by the cubic input polynomials, starts and ends of pieces). More in one
/// call means accumulating events or lost precision: the call is refused.
const EVENTS_PER_HALF_PERIOD: f64 = 16.0;
const EVENTS_PER_ADVANCE: f64 = 256.0;

/// Gauss–Legendre 6-point nodes and weights on [-1, 1].
const GL6: [(f64, f64); 6] = [
    (-0.932_469_514_203_152, 0.171_324_492_379_170_35),
    (-0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
    (-0.238_619_186_083_196_9, 0.467_913_934_572_691),
    (0.238_619_186_083_196_9, 0.467_913_934_572_691),
    (0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
    (0.932_469_514_203_152, 0.171_324_492_379_170_35),
];

enum Piece {
    ToEnd,
    Event(Event),
    ContactLost(f64),
}

/// Guards of the stick mode: each must stay ≥ 0; at most 8 (Coulomb pairs).
#[derive(Debug, Clone, Copy, PartialEq)]
struct StickGuards {
    signals: [Signal; 8],
    exit: [Option<SlidingDirection>; 8],
    len: usize,
}

/// The closed form of the current mode, derived from the anchor (a cache: never serialized,
/// rebuilt identically from the state).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Active {
    Slide {
        anchor: f64,
        dir: SlidingDirection,
        seg: SlideSegment,
        acc: Signal,
        force: Signal,
        /// Local time of the current state and, when known, the motion there.
        last: (f64, Option<Motion>),
    },
    Stick {
        anchor: f64,
        guards: StickGuards,
        acc: Signal,
        force: Signal,
    },
}

/// What the grid path does in the current mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum GridKind {
    /// Stuck: only the time moves.
    Stick,
    /// Sliding, the direct form advanced by rotation.
    Direct,
    /// Sliding, the sinc form (near resonance).
    General,
    /// Statistics tracked: the step's integrals too (`Grid::tracked` says stuck or direct).
    Tracked,
}

/// The certified fast path of `advance_to`, armed after each slow call when the closed form
/// is cached and a search has certified local times ahead (a cache derived from the state and
/// [`Active`], like it: never serialized). One grid step then touches only this and the
/// state; while armed, `Active::Slide::last` is stale and `s` holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Grid {
    /// Local times `s ≤ limit` are certified free of events (−∞: disarmed).
    limit: f64,
    /// The anchor time of the mode.
    anchor: f64,
    /// Local time of the last grid step (−∞: none since armed).
    s: f64,
    kind: GridKind,
    form: DirectForm,
    /// The rotation cache's step tolerance for a direct form (-1 otherwise: no rotation).
    tolerance: f64,
    /// With [`GridKind::Tracked`]: [`GridKind::Stick`] or [`GridKind::Direct`] (a slide then
    /// has the statistics' closed form).
    tracked: GridKind,
}

impl Grid {
    const OFF: Grid = Grid {
        limit: f64::NEG_INFINITY,
        anchor: 0.0,
        s: f64::NEG_INFINITY,
        kind: GridKind::Stick,
        form: DirectForm::ZERO,
        tolerance: -1.0,
        tracked: GridKind::Stick,
    };

    /// Disarms (the rest is not read until armed again).
    fn off(&mut self) {
        self.limit = f64::NEG_INFINITY;
        self.s = f64::NEG_INFINITY;
    }
}

/// Completed periods and the bits of their two integrals, with the isolation rates of eq (22).
type IsolationMemo = ([u64; 3], (f64, f64));

/// Everything a grid step changes, to undo it.
#[derive(Clone, Copy)]
struct GridUndo {
    /// The grid's last step and rotation tolerance (the rest stays).
    grid: (f64, f64),
    trig: TrigCache,
    time: f64,
    displacement: f64,
    velocity: f64,
    fresh_start: bool,
    statistics: [f64; 3],
}

impl GridUndo {
    fn of(sim: &Simulator) -> Self {
        let s = &sim.state;
        Self {
            grid: (sim.grid.s, sim.grid.tolerance),
            trig: s.trig,
            time: s.time,
            displacement: s.bolster_displacement,
            velocity: s.bolster_velocity,
            fresh_start: s.fresh_start,
            statistics: [
                s.friction_energy,
                s.integral_displacement,
                s.integral_displacement_squared,
            ],
        }
    }

    fn apply(&self, sim: &mut Simulator) {
        let s = &mut sim.state;
        (sim.grid.s, sim.grid.tolerance) = self.grid;
        s.trig = self.trig;
        s.time = self.time;
        s.bolster_displacement = self.displacement;
        s.bolster_velocity = self.velocity;
        s.fresh_start = self.fresh_start;
        [
            s.friction_energy,
            s.integral_displacement,
            s.integral_displacement_squared,
        ] = self.statistics;
    }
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
            isolation_memo: std::cell::Cell::new(None),
        };
        sim.decide_initial_mode();
        Ok(sim)
    }

    /// The mode at the start, from the initial velocity, else by the stick rule with the
    /// current inputs.
    fn decide_initial_mode(&mut self) {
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
        self.state = state;
        self.active = None;
        self.signals_memo.set(None);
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

    fn reanchor(&mut self) {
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

    /// Advances to `t_end` through every event, calling `on_event` for each mode switch.
    #[inline(always)]
    pub fn advance_to(
        &mut self,
        t_end: f64,
        on_event: &mut dyn FnMut(&Event),
    ) -> Result<Advance, ModelError> {
        // NaN and times before now fail this test and are rejected below; +∞ is never
        // covered by a certified horizon.
        if t_end >= self.state.time && self.grid_step(t_end) {
            return Ok(Advance::Completed);
        }
        self.advance_slow(t_end, on_event)
    }

    /// The grid path of [`Simulator::advance_to`] as a transaction: when `t_end` is within the
    /// certified horizon of the cached closed form (no event, no period boundary, nothing to
    /// integrate), advances there and keeps the step if `accept` takes the new state, else
    /// puts everything back as it was. `None`, with nothing done, off the grid path.
    #[inline(always)]
    pub fn try_grid_advance<E>(
        &mut self,
        t_end: f64,
        accept: impl FnOnce(&SolverState) -> Result<(), E>,
    ) -> Option<Result<(), E>> {
        if !(t_end >= self.state.time && t_end - self.grid.anchor <= self.grid.limit) {
            return None;
        }
        let undo = GridUndo::of(self);
        self.grid_step(t_end);
        Some(accept(&self.state).inspect_err(|_| undo.apply(self)))
    }

    /// [`Simulator::advance_to`] off the grid path: disarmed, through the pieces, rearmed.
    #[inline(never)]
    fn advance_slow(
        &mut self,
        t_end: f64,
        on_event: &mut dyn FnMut(&Event),
    ) -> Result<Advance, ModelError> {
        self.disarm();
        let result = self.advance_through(t_end, on_event);
        self.arm();
        result
    }

    /// [`Simulator::advance_to`] beyond the fast path: pieces, searches and events.
    fn advance_through(
        &mut self,
        t_end: f64,
        on_event: &mut dyn FnMut(&Event),
    ) -> Result<Advance, ModelError> {
        if !t_end.is_finite() || t_end < self.state.time {
            return Err(ModelError::invalid(
                "time",
                t_end,
                "finite and ≥ the current time",
            ));
        }
        let max_events = self.event_budget(t_end - self.state.time)?;
        let mut events = 0u64;
        while self.state.time < t_end {
            let t_a = self.state.time;
            let (t_b, boundary) = match self.next_period_boundary() {
                Some(tp) if tp <= t_end && tp > t_a => (tp, true),
                _ => (t_end, false),
            };
            let piece = match self.options.method {
                Method::Exact => match self.state.mode {
                    Mode::Slide(dir) => self.slide_piece(dir, t_a, t_b),
                    Mode::Stick => self.stick_piece(t_a, t_b - t_a),
                },
                Method::PaperRk4 => self.rk4_piece(t_a, t_b),
            };
            match piece {
                Piece::ToEnd => {
                    self.state.time = t_b;
                    if boundary {
                        self.state.completed_periods += 1;
                        self.state.period_integral_displacement = self.state.integral_displacement;
                        self.state.period_integral_displacement_squared =
                            self.state.integral_displacement_squared;
                    }
                }
                Piece::Event(e) => {
                    events += 1;
                    on_event(&e);
                    if events > max_events {
                        return Err(ModelError::other(
                            "time",
                            format!(
                                "more than {max_events} mode switches before t = {t_end} (the \
                                 bound for this span at these parameters): the motion is Zeno \
                                 (accumulating events) or has lost its precision at t = {}",
                                self.state.time
                            ),
                        ));
                    }
                }
                Piece::ContactLost(t) => return Ok(Advance::ContactLost { time: t }),
            }
        }
        Ok(Advance::Completed)
    }

    /// The most mode switches that a call spanning `span` seconds may take, or an error when
    /// the span exceeds the work limit of one call.
    fn event_budget(&self, span: f64) -> Result<u64, ModelError> {
        let fastest = limits::fastest_angular_frequency(
            &self.coefficients,
            self.excitation_angular_frequency(),
        );
        let half_periods = fastest * span / std::f64::consts::PI;
        let limit_span = MAX_HALF_PERIODS_PER_ADVANCE * std::f64::consts::PI / fastest;
        if half_periods > MAX_HALF_PERIODS_PER_ADVANCE {
            return Err(ModelError::other(
                "time",
                format!(
                    "a step of {span:e} s is beyond the work limit of one call: it spans \
                     {half_periods:.3e} half-periods of the fastest motion ({fastest:.6e} rad/s), \
                     at most {MAX_HALF_PERIODS_PER_ADVANCE:e}; valid steps at these parameters \
                     are up to {limit_span:.6e} s"
                ),
            ));
        }
        let mut budget = EVENTS_PER_HALF_PERIOD * half_periods + EVENTS_PER_ADVANCE;
        if self.options.method == Method::PaperRk4 {
            let dt = self.rk4_step();
            let steps = span / dt;
            if steps > MAX_RK4_STEPS_PER_ADVANCE {
                return Err(ModelError::other(
                    "time",
                    format!(
                        "a step of {span:e} s is beyond the work limit of one call: the paper's \
                         RK4 would take {steps:.3e} steps of {dt:.6e} s, at most \
                         {MAX_RK4_STEPS_PER_ADVANCE:e}; valid steps at these parameters are up \
                         to {:.6e} s",
                        MAX_RK4_STEPS_PER_ADVANCE * dt
                    ),
                ));
            }
            // Each RK4 step can switch at most once.
            budget += steps;
        }
        Ok(budget.ceil() as u64)
    }

    /// The paper's fixed RK4 step, 0.001 in τ = ω0 t [s].
    fn rk4_step(&self) -> f64 {
        0.001 / self.params.natural_angular_frequency()
    }

    /// The angular frequency of the internal excitation (0 with external inputs) [rad/s].
    fn excitation_angular_frequency(&self) -> f64 {
        match self.excitation.source {
            ExcitationSource::InternalHarmonic => self.excitation.angular_frequency(),
            ExcitationSource::Inputs => 0.0,
        }
    }

    /// The common case on a fine grid (see [`Grid`]): `t_end` within the certified horizon of
    /// the cached closed form, nothing to integrate: evaluate (or, stuck, just move the time)
    /// and return. The same arithmetic as the slow path's evaluation.
    #[inline(always)]
    fn grid_step(&mut self, t_end: f64) -> bool {
        let grid = &mut self.grid;
        let s_b = t_end - grid.anchor;
        let covered = s_b <= grid.limit;
        if !covered {
            return false;
        }
        if grid.kind == GridKind::Tracked {
            self.grid_step_with_statistics(s_b, t_end);
            return true;
        }
        if grid.kind != GridKind::Stick {
            self.grid_slide_to(s_b);
        }
        self.state.time = t_end;
        true
    }

    /// The slide's state at local time `s_b` on the grid path (by rotation, else off it), set.
    #[inline(always)]
    fn grid_slide_to(&mut self, s_b: f64) -> (f64, f64) {
        let grid = &self.grid;
        // Only a direct form has a tolerance ≥ 0.
        let rotated = grid
            .form
            .rotated_state(&mut self.state.trig, s_b, grid.tolerance);
        let (y, v) = match rotated {
            Some(state) => state,
            None => self.grid_general(s_b),
        };
        self.grid.s = s_b;
        self.state.bolster_displacement = y;
        self.state.bolster_velocity = v;
        self.state.fresh_start = false;
        (y, v)
    }

    /// [`Simulator::grid_step`] with the statistics: the same evaluation, and the step's
    /// closed-form integrals (a slide is armed with statistics only when it has them).
    #[inline(never)]
    fn grid_step_with_statistics(&mut self, s_b: f64, t_end: f64) {
        let grid = &self.grid;
        // Armed with statistics, a slide always has their closed form (see `arm`).
        if grid.tracked != GridKind::Stick {
            let s0 = self.state.time - grid.anchor;
            let start = (self.state.bolster_displacement, self.state.bolster_velocity);
            let angles0 = cached_angles(&self.state.trig);
            let end = self.grid_slide_to(s_b);
            let angles1 = cached_angles(&self.state.trig);
            let increments = self
                .slide_stats
                .as_ref()
                .map(|stats| stats.increments((s0, s_b), (angles0, angles1), start, end));
            if let Some((e, iy, iy2)) = increments {
                self.add_statistics(e, iy, iy2);
            }
        } else {
            let (y, len) = (self.state.bolster_displacement, t_end - self.state.time);
            self.add_statistics(0.0, y * len, y * y * len);
        }
        self.state.time = t_end;
    }

    /// Adds a piece's friction energy, ∫Y_b and ∫Y_b².
    #[inline(always)]
    fn add_statistics(&mut self, energy: f64, int_y: f64, int_y2: f64) {
        self.state.friction_energy += energy;
        self.state.integral_displacement += int_y;
        self.state.integral_displacement_squared += int_y2;
    }

    /// A grid step of a slide the rotation does not cover (a new step, the 128th rotation,
    /// the sinc form).
    #[inline(never)]
    fn grid_general(&mut self, s: f64) -> (f64, f64) {
        let state = match &self.active {
            Some(Active::Slide { seg, .. }) => seg.state_cached_general(&mut self.state.trig, s),
            // Never armed without the slide cached.
            _ => (self.state.bolster_displacement, self.state.bolster_velocity),
        };
        if self.grid.kind == GridKind::Direct || self.grid.tracked == GridKind::Direct {
            // The evaluation may have cached a new step.
            self.grid.tolerance = self.state.trig.step_tolerance();
        }
        state
    }

    /// Arms the grid path when the closed form of the current mode is cached at the current
    /// state and a search has certified local times ahead.
    fn arm(&mut self) {
        self.grid.off();
        if self.options.method != Method::Exact {
            return;
        }
        let track = self.options.track_statistics;
        let anchor = self.state.anchor.time;
        let s_a = self.state.time - anchor;
        let limit = match self.state.horizon {
            Horizon::ClearUntil(c) => c,
            Horizon::ZeroAt(z, _) => z.next_down(),
            Horizon::Unknown => return,
        };
        let (kind, form) = match (self.state.mode, &self.active) {
            (Mode::Stick, Some(Active::Stick { anchor: a, .. })) if *a == anchor => {
                (GridKind::Stick, DirectForm::ZERO)
            }
            (
                Mode::Slide(dir),
                Some(Active::Slide {
                    anchor: a,
                    dir: d,
                    seg,
                    last,
                    ..
                }),
            ) if *a == anchor && *d == dir && last.0 == s_a => match seg.direct_form() {
                Some(form) => (GridKind::Direct, form),
                None => (GridKind::General, DirectForm::ZERO),
            },
            _ => return,
        };
        let tolerance = if kind == GridKind::Direct {
            self.state.trig.step_tolerance()
        } else {
            -1.0
        };
        // With statistics a slide needs their closed form and the angles at the current state.
        let closed = kind == GridKind::Direct && self.slide_stats.is_some();
        if track && kind != GridKind::Stick && !(closed && self.state.trig.holds(s_a)) {
            return;
        }
        // Steps reaching the next excitation-period boundary take the slow path: a local time
        // below the rounded boundary means an absolute time below it (rounding is monotone).
        let limit = match self.next_period_boundary() {
            Some(boundary) if track => limit.min((boundary - anchor).next_down()),
            _ => limit,
        };
        self.grid = Grid {
            limit,
            anchor,
            s: f64::NEG_INFINITY,
            kind: if track { GridKind::Tracked } else { kind },
            form,
            tolerance,
            tracked: kind,
        };
    }

    /// Leaves the grid path: `Active::Slide::last` takes the grid's last step.
    fn disarm(&mut self) {
        if self.grid.s != f64::NEG_INFINITY {
            if let Some(Active::Slide { last, .. }) = &mut self.active {
                *last = (self.grid.s, None);
            }
        }
        self.grid.off();
    }

    fn next_period_boundary(&self) -> Option<f64> {
        let e = &self.excitation;
        if !self.options.track_statistics
            || e.source != ExcitationSource::InternalHarmonic
            || e.frequency <= 0.0
        {
            return None;
        }
        Some(self.state.start_time + (self.state.completed_periods + 1) as f64 / e.frequency)
    }

    /// Base acceleration and external force as signals in local time from `t`, memoized
    /// for the last `t` (an event asks for them several times at one instant).
    fn forcing_signals(&self, t: f64) -> (Signal, Signal) {
        if let Some((tm, acc, force)) = self.signals_memo.get() {
            if tm == t {
                return (acc, force);
            }
        }
        let pair = (
            self.base_acceleration_uncached(t),
            self.external_force_uncached(t),
        );
        self.signals_memo.set(Some((t, pair.0, pair.1)));
        pair
    }

    /// Side-frame acceleration Ÿ_s as a signal in local time from `t`.
    fn base_acceleration(&self, t: f64) -> Signal {
        self.forcing_signals(t).0
    }

    /// External bolster force as a signal in local time from `t`.
    fn external_force(&self, t: f64) -> Signal {
        self.forcing_signals(t).1
    }

    fn base_acceleration_uncached(&self, t: f64) -> Signal {
        match self.excitation.source {
            ExcitationSource::InternalHarmonic => {
                let w = self.excitation.angular_frequency();
                Signal {
                    omega: w,
                    cos_amplitude: -self.excitation.amplitude * w * w,
                    sin_amplitude: 0.0,
                    poly: [0.0; 4],
                }
                .shifted(t)
            }
            ExcitationSource::Inputs => {
                let i = &self.state.inputs;
                i.side_frame_acceleration.shifted(t - i.reference_time)
            }
        }
    }

    fn external_force_uncached(&self, t: f64) -> Signal {
        let i = &self.state.inputs;
        i.bolster_external_force.shifted(t - i.reference_time)
    }

    /// r(s) of `Ÿ_b + f Y_b = r` in the mode `dir`, with the base acceleration and force signals.
    fn mode_forcing(&self, dir: SlidingDirection, t: f64) -> (Signal, Signal, Signal) {
        let (acc, force) = self.forcing_signals(t);
        (self.mode_forcing_from(dir, &acc, &force), acc, force)
    }

    /// r(s) of the mode `dir` from the base acceleration and force signals.
    fn mode_forcing_from(&self, dir: SlidingDirection, acc: &Signal, force: &Signal) -> Signal {
        let m = self.coefficients.mode(dir);
        let mut r = Signal::combine(-m.l, acc, m.e, force);
        r.poly[0] += -m.h - m.l * self.params.gravity;
        r
    }

    /// Ÿ_b the law of `dir` would give at rest at `y`, as a signal from `t`.
    fn acceleration_at_rest(&self, dir: SlidingDirection, y: f64, t: f64) -> Signal {
        let (acc, force) = self.forcing_signals(t);
        self.acceleration_at_rest_from(dir, y, &acc, &force)
    }

    fn acceleration_at_rest_from(
        &self,
        dir: SlidingDirection,
        y: f64,
        acc: &Signal,
        force: &Signal,
    ) -> Signal {
        let mut r = self.mode_forcing_from(dir, acc, force);
        r.poly[0] -= self.coefficients.mode(dir).f * y;
        r
    }

    /// The band decision at rest (eqs 20–21): slide where the direction's own law accelerates
    /// the bolster that way, else stick; ties by the one-sided sign of the Taylor jet.
    fn band_choice(&self, y: f64, t: f64) -> Mode {
        let (acc, force) = self.forcing_signals(t);
        let up = self
            .acceleration_at_rest_from(SlidingDirection::Up, y, &acc, &force)
            .jet(0.0);
        let down = self
            .acceleration_at_rest_from(SlidingDirection::Down, y, &acc, &force)
            .jet(0.0);
        let up_ok = sign_after([up[0], up[1], up[2]]) > 0.0;
        let down_ok = sign_after([down[0], down[1], down[2]]) < 0.0;
        match (up_ok, down_ok) {
            (true, true) => {
                // Only possible with a tensile normal force (contact lost): take the stronger.
                if up[0].abs() >= down[0].abs() {
                    Mode::Slide(SlidingDirection::Up)
                } else {
                    Mode::Slide(SlidingDirection::Down)
                }
            }
            (true, false) => Mode::Slide(SlidingDirection::Up),
            (false, true) => Mode::Slide(SlidingDirection::Down),
            (false, false) => Mode::Stick,
        }
    }

    /// The direction to slide in when the stick is left at `t`.
    fn exit_direction(&self, y: f64, t: f64) -> SlidingDirection {
        match self.band_choice(y, t) {
            Mode::Slide(d) => d,
            Mode::Stick => {
                let up = self
                    .acceleration_at_rest(SlidingDirection::Up, y, t)
                    .value(0.0);
                let down = self
                    .acceleration_at_rest(SlidingDirection::Down, y, t)
                    .value(0.0);
                if up + down > 0.0 {
                    SlidingDirection::Up
                } else {
                    SlidingDirection::Down
                }
            }
        }
    }

    /// The mode after ẏ = 0 at (y, t).
    fn decide(&self, y: f64, t: f64) -> Mode {
        let band = self.band_choice(y, t);
        match self.options.stick_rule {
            StickRule::Band => band,
            StickRule::Coulomb => {
                let g = self.stick_guards(y, t);
                let admissible = g.signals[..g.len].iter().all(|s| {
                    let j = s.jet(0.0);
                    sign_after([j[0], j[1], j[2]]) >= 0.0
                });
                if admissible {
                    Mode::Stick
                } else {
                    Mode::Slide(self.exit_direction(y, t))
                }
            }
        }
    }

    /// The functions that must stay ≥ 0 while stuck at `y`, as signals from `t`.
    fn stick_guards(&self, y: f64, t: f64) -> StickGuards {
        let mut g = StickGuards {
            signals: [Signal::default(); 8],
            exit: [None; 8],
            len: 0,
        };
        match self.options.stick_rule {
            StickRule::Band => {
                let up = self.acceleration_at_rest(SlidingDirection::Up, y, t);
                let down = self.acceleration_at_rest(SlidingDirection::Down, y, t);
                g.signals[0] = Signal::combine(-1.0, &up, 0.0, &Signal::default());
                g.exit[0] = Some(SlidingDirection::Up);
                g.signals[1] = down;
                g.exit[1] = Some(SlidingDirection::Down);
                g.len = 2;
            }
            StickRule::Coulomb => {
                // Each inequality a + b F_b ≤ 0 has a affine in (Ÿ_s, F), b constant.
                let load = |acc: f64, force: f64| Loading {
                    bolster_displacement: y,
                    side_frame_acceleration: acc,
                    bolster_external_force: force,
                };
                let base = StaticLine::new(&self.params, &load(0.0, 0.0)).coulomb_inequalities();
                let d_acc = StaticLine::new(&self.params, &load(1.0, 0.0)).coulomb_inequalities();
                let d_force = StaticLine::new(&self.params, &load(0.0, 1.0)).coulomb_inequalities();
                let acc = self.base_acceleration(t);
                let force = self.external_force(t);
                // a_k(s) as a signal: k0 + kA Ÿ_s(s) + kF F(s); dividing by b gives the bound.
                let bound = |k: usize, scale: f64| {
                    let mut s = Signal::combine(
                        scale * (d_acc[k][0] - base[k][0]),
                        &acc,
                        scale * (d_force[k][0] - base[k][0]),
                        &force,
                    );
                    s.poly[0] += scale * base[k][0];
                    s
                };
                let mut push = |s: Signal| {
                    if g.len < g.signals.len() {
                        g.signals[g.len] = s;
                        g.len += 1;
                    }
                };
                for i in 0..4 {
                    let bi = base[i][1];
                    if bi == 0.0 {
                        push(bound(i, -1.0));
                        continue;
                    }
                    if bi > 0.0 {
                        continue;
                    }
                    // lower bound F_b ≥ -a_i/b_i; pair with every upper bound F_b ≤ -a_j/b_j
                    for (j, bj) in base.iter().map(|b| b[1]).enumerate() {
                        if bj > 0.0 {
                            let upper = bound(j, -1.0 / bj);
                            let lower = bound(i, -1.0 / bi);
                            push(Signal::combine(1.0, &upper, -1.0, &lower));
                        }
                    }
                }
            }
        }
        g
    }

    fn slide_piece(&mut self, dir: SlidingDirection, t_a: f64, t_b: f64) -> Piece {
        let h = t_b - t_a;
        let anchor = self.state.anchor;
        let cached = matches!(self.active, Some(Active::Slide { anchor: a, dir: d, .. }) if a == anchor.time && d == dir);
        if !cached {
            let m = self.coefficients.mode(dir);
            let (r, acc, force) = self.mode_forcing(dir, anchor.time);
            let seg = SlideSegment::new(m.f, r, anchor.displacement, anchor.velocity);
            let last = (0.0, Some(seg.initial_motion()));
            // (`set_options` drops the segment, so this follows the option.)
            let stats = if self.options.track_statistics {
                SlideStatistics::new(
                    &seg,
                    &acc,
                    &force,
                    m.l,
                    &m.friction_power_per_speed,
                    self.params.gravity,
                    dir.sign(),
                )
            } else {
                None
            };
            self.active = Some(Active::Slide {
                anchor: anchor.time,
                dir,
                seg,
                acc,
                force,
                last,
            });
            self.slide_stats = stats;
        }
        let s_a = t_a - anchor.time;
        let fresh = self.state.fresh_start;
        // Search (only when the certified horizon does not already cover this piece).
        let (zero, m_a, new_horizon) = {
            let Some(Active::Slide {
                seg,
                acc,
                force,
                last,
                ..
            }) = &self.active
            else {
                return Piece::ToEnd;
            };
            let m_a = match last {
                (s, Some(m)) if *s == s_a => *m,
                _ => seg
                    .motion_from_cache(&self.state.trig, s_a)
                    .unwrap_or_else(|| seg.motion(s_a)),
            };
            match self.state.horizon.lookup(s_a, s_a + h) {
                Some(known) => (known.map(|(z, k)| (z - s_a, k == 1)), m_a, None),
                None => {
                    let window = h.max(self.lookahead());
                    let found = self.slide_search(dir, seg, acc, force, s_a, &m_a, fresh, window);
                    let hz = match found {
                        Some((z, contact)) => Horizon::ZeroAt(s_a + z, u32::from(contact)),
                        None => Horizon::ClearUntil(s_a + window),
                    };
                    (found.filter(|(z, _)| *z <= h), m_a, Some(hz))
                }
            }
        };
        let end = zero.map_or(h, |(s, _)| s);
        let track = self.options.track_statistics;
        let g = self.params.gravity;
        let law = &self.coefficients.mode(dir).friction_power_per_speed;
        let Some(Active::Slide {
            seg,
            acc,
            force,
            last,
            ..
        }) = &mut self.active
        else {
            return Piece::ToEnd;
        };
        if let Some(hz) = new_horizon {
            self.state.horizon = hz;
        }
        // The piece ends at the zero or at t_b (in local time as the grid path computes it).
        let s_end = if zero.is_some() {
            s_a + end
        } else {
            t_b - anchor.time
        };
        let closed = if track {
            self.slide_stats.as_ref()
        } else {
            None
        };
        let quadrature = (track && closed.is_none()).then(|| {
            let caches = &mut self.state.quadrature_trig;
            slide_integrals(law, seg, acc, force, g, s_a, end, caches)
        });
        let angles0 = closed.map(|_| angles_at(seg, &self.state.trig, s_a));
        let velocity_zero = matches!(zero, Some((_, false)));
        let mo = if end == 0.0 {
            m_a
        } else if velocity_zero {
            // A velocity zero: the mode switches and the rotation cache is reset, so the
            // event point is evaluated without it (the same doubles).
            seg.motion(s_end)
        } else {
            seg.motion_cached(&mut self.state.trig, s_end)
        };
        let closed_form = match (closed, angles0) {
            (Some(st), Some(angles0)) if end > 0.0 => {
                let angles1 = if velocity_zero {
                    angles_at(seg, &TrigCache::default(), s_end)
                } else {
                    cached_angles(&self.state.trig)
                };
                let ends = ((m_a.y, m_a.v), (mo.y, mo.v));
                Some(st.increments((s_a, s_end), (angles0, angles1), ends.0, ends.1))
            }
            _ => None,
        };
        *last = (s_end, Some(mo));
        if let Some((e, iy, iy2)) = quadrature.or(closed_form) {
            self.add_statistics(e, iy, iy2);
        }
        self.state.bolster_displacement = mo.y;
        self.state.fresh_start = fresh && end == 0.0;
        match zero {
            None => {
                self.state.bolster_velocity = mo.v;
                Piece::ToEnd
            }
            Some((s, true)) => {
                self.state.bolster_velocity = mo.v;
                self.state.time = t_a + s;
                Piece::ContactLost(t_a + s)
            }
            Some((s, false)) => {
                let t = t_a + s;
                self.state.bolster_velocity = 0.0;
                self.state.time = t;
                let to = self.decide(mo.y, t);
                Piece::Event(self.switch(EventKind::VelocityZero, to, t, mo.y))
            }
        }
    }

    /// How far ahead a search certifies: one period of the fastest oscillation, when the
    /// inputs are known beyond the current step (constant); else only the step.
    fn lookahead(&self) -> f64 {
        let inputs = &self.state.inputs;
        let constant = |s: &Signal| s.poly[1..] == [0.0; 3];
        if !(constant(&inputs.side_frame_acceleration) && constant(&inputs.bolster_external_force))
        {
            return 0.0;
        }
        let fastest = limits::fastest_angular_frequency(
            &self.coefficients,
            self.excitation.angular_frequency(),
        );
        2.0 * std::f64::consts::PI / fastest
    }

    /// First zero (relative to `s_a`, within `window`) of the sliding velocity or, with
    /// `stop_at_contact_loss`, of a normal force; `true` marks a contact loss.
    #[allow(clippy::too_many_arguments)]
    fn slide_search(
        &self,
        dir: SlidingDirection,
        seg: &SlideSegment,
        acc: &Signal,
        force: &Signal,
        s_a: f64,
        m_a: &Motion,
        fresh: bool,
        window: f64,
    ) -> Option<(f64, bool)> {
        let sgn = dir.sign();
        let (amax, jmax, smax) = seg.motion_bounds_from(m_a, s_a, window);
        let start: GuardJet = if fresh {
            let a = self
                .acceleration_at_rest(dir, m_a.y, s_a + self.state.anchor.time)
                .jet(0.0);
            let g1 = (sgn * a[0]).max(0.0);
            let g2 = if g1 == 0.0 {
                (sgn * a[1]).max(0.0)
            } else {
                sgn * a[1]
            };
            [0.0, g1, g2]
        } else {
            [sgn * m_a.v, sgn * m_a.a, sgn * m_a.j]
        };
        let vel = |s: f64| {
            if s == 0.0 {
                start
            } else {
                let mo = seg.motion(s_a + s);
                [sgn * mo.v, sgn * mo.a, sgn * mo.j]
            }
        };
        let mut zero = first_zero(vel, window, jmax, smax).map(|s| (s, false));
        if self.options.stop_at_contact_loss {
            let m = self.coefficients.mode(dir);
            let ab = acc.bounds_from(s_a, window, false);
            let fb = force.bounds_from(s_a, window, false);
            let g = self.params.gravity;
            for law in [m.normal_side_frame, m.normal_bolster] {
                let normal_at = |s: f64, mo: &Motion| {
                    let aj = base_acceleration_at(acc, seg, s, mo);
                    let fj = force.jet_at_phase(s, 1.0, 0.0);
                    [
                        law[0] * mo.y + law[1] * (g + aj[0]) + law[2] * fj[0] + law[3],
                        law[0] * mo.v + law[1] * aj[1] + law[2] * fj[1],
                        law[0] * mo.a + law[1] * aj[2] + law[2] * fj[2],
                    ]
                };
                let n0 = normal_at(s_a, m_a);
                let normal = |s: f64| {
                    if s == 0.0 {
                        n0
                    } else {
                        normal_at(s_a + s, &seg.motion(s_a + s))
                    }
                };
                let m2 = law[0].abs() * amax + law[1].abs() * ab[2] + law[2].abs() * fb[2];
                let m3 = law[0].abs() * jmax + law[1].abs() * ab[3] + law[2].abs() * fb[3];
                let limit = zero.map_or(window, |(z, _)| z);
                if let Some(s) = first_zero(normal, limit, m2, m3) {
                    if zero.is_none_or(|(z, _)| s < z) {
                        zero = Some((s, true));
                    }
                }
            }
        }
        zero
    }

    fn switch(&mut self, kind: EventKind, to: Mode, t: f64, y: f64) -> Event {
        let from = self.state.mode;
        self.state.mode = to;
        self.state.event_count += 1;
        self.state.bolster_velocity = 0.0;
        self.state.fresh_start = to != Mode::Stick;
        if to == Mode::Stick {
            self.state.stick_count += 1;
        }
        self.reanchor();
        Event {
            time: t,
            kind,
            from,
            to,
            bolster_displacement: y,
        }
    }

    fn stick_piece(&mut self, t_a: f64, h: f64) -> Piece {
        let y = self.state.bolster_displacement;
        let anchor = self.state.anchor.time;
        let cached = matches!(self.active, Some(Active::Stick { anchor: a, .. }) if a == anchor);
        if !cached {
            let guards = self.stick_guards(y, anchor);
            let acc = self.base_acceleration(anchor);
            let force = self.external_force(anchor);
            self.active = Some(Active::Stick {
                anchor,
                guards,
                acc,
                force,
            });
        }
        // By reference: the guards are large.
        let Some(Active::Stick {
            guards, acc, force, ..
        }) = &self.active
        else {
            return Piece::ToEnd;
        };
        let s_a = t_a - anchor;
        let first = match self.state.horizon.lookup(s_a, s_a + h) {
            Some(known) => known.map(|(z, k)| (z - s_a, k as usize)),
            None => {
                let (sin, cos) = if acc.has_harmonic() {
                    sin_cos(acc.omega * s_a)
                } else {
                    (0.0, 1.0)
                };
                if self.options.stop_at_contact_loss {
                    // With the band rule a stuck state may lack admissible forces; checked
                    // at every search (the Coulomb rule's guards exclude it).
                    let load = Loading {
                        bolster_displacement: y,
                        side_frame_acceleration: acc.jet_at_phase(s_a, cos, sin)[0],
                        bolster_external_force: force.value(s_a),
                    };
                    if StaticLine::new(&self.params, &load)
                        .stuck_forces()
                        .contact_lost()
                    {
                        return Piece::ContactLost(t_a);
                    }
                }
                let window = h.max(self.lookahead());
                let mut first: Option<(f64, usize)> = None;
                for (k, sig) in guards.signals[..guards.len].iter().enumerate() {
                    let b = sig.bounds_from(s_a, window, false);
                    let j0 = sig.jet_at_phase(s_a, cos, sin);
                    let jet = |s: f64| {
                        let j = if s == 0.0 { j0 } else { sig.jet(s_a + s) };
                        [j[0], j[1], j[2]]
                    };
                    let limit = first.map_or(window, |(z, _)| z);
                    let closed = if sign_after([j0[0], j0[1], j0[2]]) < 0.0 {
                        Some(Some(0.0))
                    } else {
                        sig.harmonic_first_zero(s_a, limit)
                    };
                    let zero = closed.unwrap_or_else(|| first_zero(jet, limit, b[2], b[3]));
                    if let Some(s) = zero {
                        if first.is_none_or(|(z, _)| s < z) {
                            first = Some((s, k));
                        }
                    }
                }
                self.state.horizon = match first {
                    Some((z, k)) => Horizon::ZeroAt(s_a + z, k as u32),
                    None => Horizon::ClearUntil(s_a + window),
                };
                first.filter(|(z, _)| *z <= h)
            }
        };
        let end = first.map_or(h, |(s, _)| s);
        if self.options.track_statistics {
            self.state.integral_displacement += y * end;
            self.state.integral_displacement_squared += y * y * end;
        }
        match first {
            None => Piece::ToEnd,
            Some((s, k)) => {
                let t = t_a + s;
                self.state.time = t;
                let dir = guards.exit[k].unwrap_or_else(|| self.exit_direction(y, t));
                Piece::Event(self.switch(EventKind::StickExit, Mode::Slide(dir), t, y))
            }
        }
    }

    /// The paper's method: classical RK4 with a fixed step of 0.001 in τ = ω0 t; a mode switch
    /// when ẏ changes sign within a step, applied at its end (first order at events).
    fn rk4_piece(&mut self, t_a: f64, t_b: f64) -> Piece {
        let dt = self.rk4_step();
        let steps = ((t_b - t_a) / dt).ceil().max(1.0) as u64;
        let h = (t_b - t_a) / steps as f64;
        for k in 0..steps {
            let t0 = t_a + k as f64 * h;
            let t1 = if k + 1 == steps {
                t_b
            } else {
                t_a + (k + 1) as f64 * h
            };
            let y0 = self.state.bolster_displacement;
            let dir = match self.state.mode {
                Mode::Slide(dir) => dir,
                Mode::Stick => match self.decide(y0, t0) {
                    Mode::Slide(dir) => {
                        self.state.time = t0;
                        return Piece::Event(self.switch(
                            EventKind::StickExit,
                            Mode::Slide(dir),
                            t0,
                            y0,
                        ));
                    }
                    Mode::Stick => {
                        if self.options.track_statistics {
                            self.state.integral_displacement += y0 * (t1 - t0);
                            self.state.integral_displacement_squared += y0 * y0 * (t1 - t0);
                        }
                        self.state.time = t1;
                        continue;
                    }
                },
            };
            let m = *self.coefficients.mode(dir);
            let (r, acc, force) = self.mode_forcing(dir, t0);
            let hk = t1 - t0;
            let f = |s: f64, y: f64| r.value(s) - m.f * y;
            let v0 = self.state.bolster_velocity;
            let k1 = (v0, f(0.0, y0));
            let k2 = (v0 + 0.5 * hk * k1.1, f(0.5 * hk, y0 + 0.5 * hk * k1.0));
            let k3 = (v0 + 0.5 * hk * k2.1, f(0.5 * hk, y0 + 0.5 * hk * k2.0));
            let k4 = (v0 + hk * k3.1, f(hk, y0 + hk * k3.0));
            let y1 = y0 + hk / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            let v1 = v0 + hk / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            if self.options.track_statistics {
                let g = self.params.gravity;
                let law = m.friction_power_per_speed;
                let power = |s: f64, y: f64, v: f64| {
                    v.abs() * ModeCoefficients::eval(&law, y, g + acc.value(s), force.value(s))
                };
                self.state.friction_energy += 0.5 * hk * (power(0.0, y0, v0) + power(hk, y1, v1));
                self.state.integral_displacement += 0.5 * hk * (y0 + y1);
                self.state.integral_displacement_squared += 0.5 * hk * (y0 * y0 + y1 * y1);
            }
            self.state.bolster_displacement = y1;
            self.state.time = t1;
            self.state.fresh_start = false;
            if self.options.stop_at_contact_loss {
                // First order, like the method: checked at the end of each step.
                let q = self.params.gravity + acc.value(hk);
                let fe = force.value(hk);
                let lost = [m.normal_side_frame, m.normal_bolster]
                    .iter()
                    .any(|law| ModeCoefficients::eval(law, y1, q, fe) < 0.0);
                if lost {
                    self.state.bolster_velocity = v1;
                    return Piece::ContactLost(t1);
                }
            }
            if dir.sign() * v1 > 0.0 {
                self.state.bolster_velocity = v1;
                continue;
            }
            self.state.bolster_velocity = 0.0;
            let to = self.decide(y1, t1);
            if to != Mode::Slide(dir) {
                return Piece::Event(self.switch(EventKind::VelocityZero, to, t1, y1));
            }
        }
        self.state.time = t_b;
        Piece::ToEnd
    }

    fn loading(&self, y: f64, t: f64) -> Loading {
        Loading {
            bolster_displacement: y,
            side_frame_acceleration: self.base_acceleration(t).value(0.0),
            bolster_external_force: self.external_force(t).value(0.0),
        }
    }

    fn stuck_forces(&self, y: f64, t: f64) -> ContactForces {
        StaticLine::new(&self.params, &self.loading(y, t)).stuck_forces()
    }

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
        let gam = p.wedge_displacement_ratio();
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
            force_on_side_frame: forces.force_on_side_frame(p, y),
            friction_energy: s.friction_energy,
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
    /// 0 before the first period completes, clamped at -300 dB for a motionless response.
    fn isolation_rates(&self) -> (f64, f64) {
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

    fn isolation_rates_uncached(&self) -> (f64, f64) {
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
        let db = |rms: f64| isolation_rate_db(scale * rms, a, psi).max(-300.0);
        (
            db((mean_square - mean * mean).max(0.0).sqrt()),
            db(mean_square.max(0.0).sqrt()),
        )
    }
}

/// Gauss–Legendre 4-point nodes and weights on [-1, 1].
const GL4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_85),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_85),
];

/// Friction energy, ∫Y_b and ∫Y_b² over the local times [s0, s0 + len] of a slide, by
/// Gauss–Legendre quadrature: 4 points when the piece spans ≤ 0.1 rad of the fastest
/// frequency in the integrand (Ω + ν), else 6 points per sub-interval of ≤ 1 rad (relative
/// quadrature error below 1e-14 either way).
#[allow(clippy::too_many_arguments)]
fn slide_integrals(
    law: &[f64; 4],
    seg: &SlideSegment,
    acc: &Signal,
    force: &Signal,
    g: f64,
    s0: f64,
    len: f64,
    caches: &mut [super::TrigCache; 6],
) -> (f64, f64, f64) {
    if len <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let fastest = seg.omega2.sqrt() + acc.omega.abs();
    let span = len * fastest;
    let (nodes, subs): (&[(f64, f64)], usize) = if span <= 0.1 {
        (&GL4, 1)
    } else {
        (&GL6, (span.ceil() as usize).clamp(1, 1 << 20))
    };
    let width = len / subs as f64;
    let (mut e, mut iy, mut iy2) = (0.0, 0.0, 0.0);
    for k in 0..subs {
        let mid = s0 + (k as f64 + 0.5) * width;
        for (&(x, w), cache) in nodes.iter().zip(caches.iter_mut()) {
            let s = mid + 0.5 * width * x;
            // On a uniform grid each node moves by the step: its sines and cosines rotate.
            let mo = if subs == 1 {
                seg.motion_cached(cache, s)
            } else {
                seg.motion(s)
            };
            let q = g + base_acceleration_at(acc, seg, s, &mo)[0];
            let p = mo.v.abs() * ModeCoefficients::eval(law, mo.y, q, force.value(s));
            e += w * p;
            iy += w * mo.y;
            iy2 += w * mo.y * mo.y;
        }
    }
    let half = 0.5 * width;
    (half * e, half * iy, half * iy2)
}

/// The base-acceleration jet at `s`, reusing the harmonic phase of the motion when the
/// segment's forcing carries the same harmonic.
fn base_acceleration_at(acc: &Signal, seg: &SlideSegment, s: f64, mo: &Motion) -> super::Jet {
    if acc.has_harmonic() && seg.forcing.has_harmonic() && acc.omega == seg.forcing.omega {
        acc.jet_at_phase(s, mo.cos_nu, mo.sin_nu)
    } else {
        acc.jet(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A state saved at any communication point continues bit-identically, also in the middle
    /// of a slide whose event was certified by a search started before the save.
    #[test]
    fn restored_states_continue_bit_identically_everywhere() -> Result<(), ModelError> {
        let opts = SolverOptions {
            stop_at_contact_loss: true,
            ..SolverOptions::default()
        };
        let new = || Simulator::new(Parameters::default(), Excitation::default(), opts, 0.0, 0.0);
        let (n, run) = (1000, 40);
        let mut sim = new()?;
        let mut states = Vec::with_capacity(n);
        let mut trace = Vec::with_capacity(n);
        let bits = |s: &SolverState| {
            (
                s.bolster_displacement.to_bits(),
                s.bolster_velocity.to_bits(),
                s.friction_energy.to_bits(),
            )
        };
        for k in 1..=n {
            states.push(*sim.state());
            sim.advance_to(k as f64 * 1e-3, &mut |_| {})?;
            trace.push(bits(sim.state()));
        }
        for start in (0..n - run).step_by(3) {
            let mut restored = new()?;
            restored.set_state(states[start])?;
            for k in start + 1..=start + run {
                restored.advance_to(k as f64 * 1e-3, &mut |_| {})?;
                assert_eq!(
                    bits(restored.state()),
                    trace[k - 1],
                    "restored at step {start}, differs after step {k}"
                );
            }
        }
        Ok(())
    }
}
