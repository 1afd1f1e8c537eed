//! The model contract every FMI front end drives, whatever the FMI version and interface: the
//! traits a model implements ([`Model`], [`CoSimulation`], [`ModelExchange`]), the declaration
//! of its variables ([`variables!`], [`integer_codes!`]), the sink its messages go to
//! ([`LogSink`]), and the portable state blob. Nothing here names an FMI C type: the front ends
//! (`fmi2_slave` for FMI 2.0) translate calls, statuses and callbacks, and a model crate
//! depends on this crate only.

pub mod checks;
mod codes;
mod declare;
mod log;
mod model;
mod saved_states;
pub mod state_blob;
pub mod variables;

pub use log::{Log, LogCategory, LogSink};
pub use model::{
    transactional_step, CoSimulation, DiscreteUpdate, Experiment, Interface, Model, ModelExchange,
    StepEnd, StepReport, StepStop,
};
pub use saved_states::SavedStates;

/// The model's part of `generationTool` in a [`variables::ModelInfo`]: the name and version of
/// the crate that invokes it (expanded there); each front end adds its own name.
#[macro_export]
macro_rules! generation_tool {
    () => {
        concat!(env!("CARGO_PKG_NAME"), " ", env!("CARGO_PKG_VERSION"))
    };
}
