//! The BUILT FMU (target/fmu/FrictionWedge.fmu) loaded and driven through a real FMI 2.0
//! importer, the `fmi` crate (the host: tests/common/fmi_host.rs), one module per topic, in one
//! test binary: the default experiment (`default_run`), the FMU state and fmi2Reset (`state`),
//! wrong call sequences and arguments (`wrong_sequences`), independent instances
//! (`instances`), fmi2Discard, step sizes, logging, start and stop time (`stepping`), and the
//! FMU as Model Exchange integrated by an RK4 host against its Co-Simulation run
//! (`model_exchange`).
//!
//! Build the FMU first: `scripts/build-fmu --host-only`, then
//! `cargo test --release --test fmi_host`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../common/fmi_host.rs"]
mod host;

mod default_run;
mod instances;
mod model_exchange;
mod state;
mod stepping;
mod wrong_sequences;
