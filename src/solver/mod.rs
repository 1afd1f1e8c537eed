//! Nonsmooth integration of the two-mode equation with stick: modes, certified events,
//! closed-form motion, the paper's RK4 for comparison. Knows the model's coefficients, not FMI.

mod events;
mod exact;
mod mode;
mod pair;
mod signal;
mod simulator;
mod state;
mod trig;

pub use events::{first_zero, sign_after, GuardJet, ROOT_TOLERANCE};
pub use exact::{Motion, SlideSegment, TrigCache};
pub use mode::{Method, Mode, StickRule};
pub use signal::{Jet, Signal};
pub use simulator::{
    Advance, Event, EventKind, MeUpdate, Outputs, Simulator, SolverOptions, Statistics,
    ME_EVENT_TIME_TOLERANCE, ME_INDICATORS, ME_STATES,
};
pub use state::{
    Anchor, Excitation, ExcitationSource, Horizon, InputTrajectory, SolverState, StatisticsMark,
};

/// A reproducible uniform generator on [0, 1) for the unit tests (xorshift64).
#[cfg(test)]
fn test_uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}
