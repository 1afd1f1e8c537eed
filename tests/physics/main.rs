//! Physics core tests, one module per topic, in one test binary (`cargo test --release --test
//! physics`): the force balance and its closed form (`coefficients`), the closed-form slide
//! segments (`slide_segments`), the certified root finder (`first_zero`), event times
//! (`event_times`), the energy balance (`energy`), the paper's results (`paper`), step
//! independence (`step_independence`), robustness on random parameter sets
//! (`random_parameter_sets`), the statics of the stuck wedge (`stuck_statics`).
//!
//! Every check compares against a reference computed independently in these files (or in
//! `common`, tests/common/): textbook closed forms, hand-written force balances, numerical
//! integration, quadrature, or values published in the paper — never against numbers printed by
//! the code.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

// The independent reference mathematics and the simulator helpers the modules share.
#[path = "../common/mod.rs"]
mod common;

mod coefficients;
mod energy;
mod event_times;
mod first_zero;
mod paper;
mod random_parameter_sets;
mod slide_segments;
mod step_independence;
mod stuck_statics;
