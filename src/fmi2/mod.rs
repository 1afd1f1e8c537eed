//! The FMI 2.0 Co-Simulation layer: a generic slave (instance state machine, value-reference
//! checks, logging, FMU state, the C API) driving any [`SlaveModel`]. It knows nothing of
//! friction: the friction-wedge model plugs in through [`crate::fmu`].

mod exports;
mod instance;
mod logging;
pub mod model_description;
pub mod state_blob;
pub mod variables;

pub use logging::LogCategory;

use variables::ModelInfo;

/// How a communication step ended, seen from the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// Reached tc + h.
    Completed,
    /// Reached tc + h, with a warning already logged.
    CompletedWithWarning,
    /// Stopped early at `last_successful_time`: the model cannot go on (fmi2Discard).
    Discarded {
        /// Time up to which the step is valid [s].
        last_successful_time: f64,
    },
}

/// Where a model sends its messages during a call.
pub trait LogSink {
    /// True when messages of `category` reach the host (check before formatting).
    fn enabled(&self, category: LogCategory) -> bool;
    /// Sends one message.
    fn log(&self, category: LogCategory, message: &str);
}

/// Log sink handed to the model during a call.
pub type Log<'a> = &'a dyn LogSink;

/// What an FMU model provides to the generic slave. Value references reaching these methods
/// exist, have the right type and may be accessed in the current state.
pub trait SlaveModel: Sized + Clone {
    /// Identity, variables, units.
    fn info() -> &'static ModelInfo;
    /// A model at its start values.
    fn new() -> Self;
    /// Value of a Real variable (outputs computed on demand).
    fn get_real(&self, vr: u32) -> Result<f64, String>;
    /// Value of an Integer variable.
    fn get_integer(&self, vr: u32) -> Result<i32, String>;
    /// Value of a Boolean variable.
    fn get_boolean(&self, vr: u32) -> Result<bool, String>;
    /// Sets a Real parameter or input.
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String>;
    /// Sets an Integer parameter or input.
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String>;
    /// Sets a Boolean parameter or input.
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String>;
    /// Sets the `order`-th time derivative (≥ 1) of a Real input for the next step.
    fn set_real_input_derivative(&mut self, vr: u32, order: i32, value: f64) -> Result<(), String>;
    /// The `order`-th time derivative (≥ 1) of a Real output at the current time.
    fn real_output_derivative(&self, vr: u32, order: i32) -> Result<f64, String>;
    /// Validates the parameters and builds the simulation at `start_time`.
    fn initialize(&mut self, start_time: f64, log: Log) -> Result<(), String>;
    /// Current simulation time [s].
    fn time(&self) -> f64;
    /// Integrates [time, time + h] with the inputs set since the last step.
    fn do_step(&mut self, h: f64, log: Log) -> Result<StepOutcome, String>;
    /// Serializes the complete state (portable, versioned).
    fn save(&self) -> Vec<u8>;
    /// Restores a state written by [`SlaveModel::save`]; rejects corrupt data.
    fn restore(bytes: &[u8]) -> Result<Self, String>;
}
