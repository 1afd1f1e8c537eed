//! The solver's state: plain data, serde — this is the FMU state.

use serde::{Deserialize, Serialize};

use super::{Mode, Signal};
use crate::model::{limits, ModelError};

/// Where the side-frame motion comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ExcitationSource {
    /// `Y_s = A cos(2π f t)` (eq 8).
    #[default]
    InternalHarmonic,
    /// The host's side-frame acceleration input, polynomial over each step.
    Inputs,
}

/// The base excitation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Excitation {
    /// Source of the side-frame motion.
    pub source: ExcitationSource,
    /// Amplitude A of the internal harmonic [m].
    pub amplitude: f64,
    /// Frequency f of the internal harmonic [Hz].
    pub frequency: f64,
}

impl Default for Excitation {
    fn default() -> Self {
        Self {
            source: ExcitationSource::InternalHarmonic,
            amplitude: 0.015,
            frequency: 7.0,
        }
    }
}

impl Excitation {
    /// Angular frequency ω = 2π f [rad/s].
    pub fn angular_frequency(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.frequency
    }

    /// Side-frame displacement, velocity and acceleration of the internal harmonic at `t`.
    pub fn harmonic_motion(&self, t: f64) -> [f64; 3] {
        let w = self.angular_frequency();
        let (s, c) = (w * t).sin_cos();
        let a = self.amplitude;
        [a * c, -a * w * s, -a * w * w * c]
    }
}

/// Host inputs as polynomials in `t - reference_time` (value and derivatives set at the
/// communication point `reference_time`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct InputTrajectory {
    /// Time the polynomials are expanded about [s].
    pub reference_time: f64,
    /// Side-frame displacement Y_s [m] (reported, not integrated).
    pub side_frame_displacement: Signal,
    /// Side-frame velocity Ẏ_s [m/s] (reported, not integrated).
    pub side_frame_velocity: Signal,
    /// Side-frame acceleration Ÿ_s [m/s²] (drives the relative motion).
    pub side_frame_acceleration: Signal,
    /// External vertical force on the bolster, + up [N].
    pub bolster_external_force: Signal,
}

/// Where the closed form of the current mode is rooted: the mode's local signals and motion
/// are expanded about this point, so continuing from a restored state repeats the arithmetic
/// of the uninterrupted run exactly.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Anchor {
    /// Time [s].
    pub time: f64,
    /// Y_b at that time [m].
    pub displacement: f64,
    /// Ẏ_b at that time [m/s].
    pub velocity: f64,
}

impl InputTrajectory {
    /// True when every input is a constant.
    #[inline]
    pub fn is_constant(&self) -> bool {
        let constant = |s: &Signal| {
            let [_, a, b, c] = s.poly;
            !s.has_harmonic() & (a == 0.0) & (b == 0.0) & (c == 0.0)
        };
        constant(&self.side_frame_displacement)
            & constant(&self.side_frame_velocity)
            & constant(&self.side_frame_acceleration)
            & constant(&self.bolster_external_force)
    }

    /// True when both describe the same functions of time (constant signals match whatever
    /// their reference time).
    pub fn same_function(&self, other: &InputTrajectory) -> bool {
        let pairs = [
            (
                &self.side_frame_displacement,
                &other.side_frame_displacement,
            ),
            (&self.side_frame_velocity, &other.side_frame_velocity),
            (
                &self.side_frame_acceleration,
                &other.side_frame_acceleration,
            ),
            (&self.bolster_external_force, &other.bolster_external_force),
        ];
        if self.is_constant() && other.is_constant() {
            pairs.iter().all(|(a, b)| a.poly[0] == b.poly[0])
        } else {
            self == other
        }
    }
}

/// What a certified event search has established about the current mode's local times
/// ahead (reset whenever the mode, its anchor or the options change). Part of the state: the
/// located zero depends (within the root tolerance) on where the search started, so a
/// restored state must take the same decisions as the uninterrupted run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum Horizon {
    /// Nothing yet.
    #[default]
    Unknown,
    /// No zero of any guard up to this local time.
    ClearUntil(f64),
    /// The first zero is at this local time (guard index; for slides 0 = velocity, 1 = contact).
    ZeroAt(f64, u32),
}

impl Horizon {
    /// For a piece `[s_a, s_b]`: `Some(None)` when known clear, `Some(Some(z, k))` when the
    /// known first zero lies inside, `None` when a search is needed.
    pub(crate) fn lookup(self, s_a: f64, s_b: f64) -> Option<Option<(f64, u32)>> {
        match self {
            Horizon::ClearUntil(c) if s_b <= c => Some(None),
            Horizon::ZeroAt(z, _) if s_b < z => Some(None),
            Horizon::ZeroAt(z, k) if z >= s_a => Some(Some((z, k))),
            _ => None,
        }
    }
}

/// Where the tracked statistics were last brought up to date (numerics.md §7). The state's
/// integrals (`friction_energy`, `integral_displacement`, `integral_displacement_squared`)
/// hold their values at this point; from there to the state's time they are the current
/// mode's closed form, added in one evaluation when the mode ends, at an excitation-period
/// boundary, when the inputs change, and computed (not stored) when read
/// (`Simulator::statistics`). Part of the state, so a restored state adds the same doubles.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum StatisticsMark {
    /// The integrals are up to date.
    #[default]
    Settled,
    /// Stuck since `time` (Y_b constant since then).
    Stick {
        /// Absolute time [s].
        time: f64,
    },
    /// Sliding in the closed form of the statistics since local time `s` of the mode.
    Slide {
        /// Local time [s].
        s: f64,
        /// Y_b there [m].
        displacement: f64,
        /// Ẏ_b there [m/s].
        velocity: f64,
        /// The lanes `[sin θ1, sin θ2]`, `[cos θ1, cos θ2]` of the segment's angles there.
        sin: [f64; 2],
        cos: [f64; 2],
    },
}

impl StatisticsMark {
    /// True when its values are within ±[`limits::MAX_STATE`] and its sines and cosines
    /// within ±1 (checked for a restored state; the simulator marks bounded states only).
    pub fn is_bounded(&self) -> bool {
        let within = |x: &f64, bound: f64| x.abs() <= bound;
        match self {
            StatisticsMark::Settled => true,
            StatisticsMark::Stick { time } => within(time, limits::MAX_STATE),
            StatisticsMark::Slide {
                s,
                displacement,
                velocity,
                sin,
                cos,
            } => {
                [s, displacement, velocity]
                    .iter()
                    .all(|x| within(x, limits::MAX_STATE))
                    && sin.iter().chain(cos).all(|x| within(x, 1.0))
            }
        }
    }
}

/// Everything that evolves in time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolverState {
    /// Time t [s].
    pub time: f64,
    /// Start time of the simulation [s] (excitation periods are counted from it).
    pub start_time: f64,
    /// Bolster displacement relative to the side frame Y_b [m].
    pub bolster_displacement: f64,
    /// Bolster velocity relative to the side frame Ẏ_b [m/s].
    pub bolster_velocity: f64,
    /// Current mode.
    pub mode: Mode,
    /// True when the current mode began at `time` with Ẏ_b = 0 (a slide leaving rest).
    pub fresh_start: bool,
    /// Stick intervals entered since the start.
    pub stick_count: u64,
    /// Mode switches since the start.
    pub event_count: u64,
    /// Energy dissipated by friction on all faces of the suspension since the start [J]. This
    /// and the next two hold their values at `statistics_mark`; `Simulator::statistics` adds
    /// the closed form since.
    pub friction_energy: f64,
    /// ∫ Y_b dt since the start [m s].
    pub integral_displacement: f64,
    /// ∫ Y_b² dt since the start [m² s].
    pub integral_displacement_squared: f64,
    /// Completed excitation periods.
    pub completed_periods: u64,
    /// ∫ Y_b dt at the end of the last completed period [m s].
    pub period_integral_displacement: f64,
    /// ∫ Y_b² dt at the end of the last completed period [m² s].
    pub period_integral_displacement_squared: f64,
    /// Where the three integrals above were last brought up to date.
    pub statistics_mark: StatisticsMark,
    /// Host inputs over the current step.
    pub inputs: InputTrajectory,
    /// Root of the current mode's closed form.
    pub anchor: Anchor,
    /// Trigonometric values of the last evaluation of the closed form.
    pub trig: super::exact::TrigCache,
    /// The same for each Gauss–Legendre node of the statistics (nodes of consecutive equal
    /// steps advance by rotation too).
    pub quadrature_trig: [super::exact::TrigCache; 6],
    /// The certified event horizon of the current mode.
    pub horizon: Horizon,
}

impl SolverState {
    /// `Ok` when every continuous quantity (time, displacement, velocity, the integrals) is
    /// finite and within ±[`limits::MAX_STATE`], and the inputs' reference time within
    /// [`limits::MAX_INPUT_SPAN`] of the time: with valid parameters and bounded inputs, every
    /// output is then finite (each is a sum of products of these, the parameters and the
    /// inputs; the property test `tests/output_bounds.rs` checks it over the whole ranges).
    #[inline]
    pub fn check_bounded(&self) -> Result<(), ModelError> {
        // The span from the inputs' reference time, scaled so that its bound is MAX_STATE too.
        let span =
            (self.time - self.inputs.reference_time) * (limits::MAX_STATE / limits::MAX_INPUT_SPAN);
        let values = [
            span,
            self.time,
            self.bolster_displacement,
            self.bolster_velocity,
            self.friction_energy,
            self.integral_displacement,
            self.integral_displacement_squared,
            self.period_integral_displacement,
            self.period_integral_displacement_squared,
            self.inputs.reference_time,
        ];
        // NaN fails the comparison; one pass without branches.
        if values
            .iter()
            .fold(true, |ok, v| ok & (v.abs() <= limits::MAX_STATE))
        {
            Ok(())
        } else {
            Err(self.unbounded(&values))
        }
    }

    #[cold]
    #[inline(never)]
    fn unbounded(&self, values: &[f64; 10]) -> ModelError {
        const NAMES: [&str; 10] = [
            "",
            "time",
            "bolster_displacement",
            "bolster_velocity",
            "friction_energy",
            "integral_displacement",
            "integral_displacement_squared",
            "period_integral_displacement",
            "period_integral_displacement_squared",
            "inputs.reference_time",
        ];
        let culprit = NAMES
            .iter()
            .zip(values)
            .position(|(_, v)| v.is_nan() || v.abs() > limits::MAX_STATE);
        let message = match culprit {
            Some(0) => format!(
                "the state's time {:e} s is further than {:e} s from the inputs' reference_time \
                 {:e} s",
                self.time,
                limits::MAX_INPUT_SPAN,
                self.inputs.reference_time
            ),
            k => {
                let k = k.unwrap_or(1);
                format!(
                    "the state's {} = {:e} is not finite or beyond ±{:e}",
                    NAMES[k],
                    values[k],
                    limits::MAX_STATE
                )
            }
        };
        ModelError::other("state", message)
    }

    /// At rest or moving at `t = 0`; the mode is decided by the simulator.
    pub fn initial(displacement: f64, velocity: f64) -> Self {
        Self {
            time: 0.0,
            start_time: 0.0,
            bolster_displacement: displacement,
            bolster_velocity: velocity,
            mode: Mode::Stick,
            fresh_start: false,
            stick_count: 0,
            event_count: 0,
            friction_energy: 0.0,
            integral_displacement: 0.0,
            integral_displacement_squared: 0.0,
            completed_periods: 0,
            period_integral_displacement: 0.0,
            period_integral_displacement_squared: 0.0,
            statistics_mark: StatisticsMark::Settled,
            inputs: InputTrajectory::default(),
            anchor: Anchor {
                time: 0.0,
                displacement,
                velocity,
            },
            trig: super::exact::TrigCache::default(),
            quadrature_trig: [super::exact::TrigCache::default(); 6],
            horizon: Horizon::Unknown,
        }
    }
}
