//! The FMI 2.0 Co-Simulation layer: a generic slave (instance state machine, value-reference
//! checks, logging, FMU state, the C API) driving any [`SlaveModel`]. It knows nothing of the
//! models it drives: a model crate declares its variables with [`variables!`], implements
//! [`SlaveModel`] and invokes [`export_fmi2!`] once in its cdylib to get the 34 `extern "C"`
//! functions of FMI 2.0 Co-Simulation.

pub mod abi;
pub mod checks;
mod codes;
mod declare;
pub mod docs;
#[doc(hidden)]
pub mod exports;
mod instance;
mod logging;
mod machine;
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
    /// Integrates [time, time + h] with the inputs set since the last step, as a transaction:
    /// `Ok` leaves every Real output finite ([`SlaveModel::check_outputs`] passes), `Err`
    /// leaves the model exactly as it was. [`transactional_step`] gives both to any step.
    fn do_step(&mut self, h: f64, log: Log) -> Result<StepOutcome, String>;
    /// Checks that every Real output is finite; the generic layer calls it after every call
    /// that succeeds on an initialized model (initialization, restore, set of inputs) and
    /// refuses the call, restoring the instance, when it fails. The default reads each Real
    /// output with [`SlaveModel::get_real`]; a model may check a bound on its state instead
    /// when that implies finite outputs.
    fn check_outputs(&self) -> Result<(), String> {
        for v in Self::info().variables {
            let is_real_output = v.causality == variables::Causality::Output
                && v.kind.base() == variables::BaseType::Real;
            if is_real_output {
                let x = self.get_real(v.value_reference)?;
                if !x.is_finite() {
                    return Err(format!("output {} would be {x}", v.name));
                }
            }
        }
        Ok(())
    }
    /// Serializes the complete state (portable, versioned).
    fn save(&self) -> Vec<u8>;
    /// Restores a state written by [`SlaveModel::save`]; rejects corrupt data and anything that
    /// [`SlaveModel::initialize`] would refuse (parameters, magnitudes), with a message.
    fn restore(bytes: &[u8]) -> Result<Self, String>;
}

/// Runs `step` on a copy of `model` and keeps the copy only when the step succeeds with every
/// Real output finite: a [`SlaveModel::do_step`] with the transaction it promises, for a
/// model that has no cheaper way to undo a step.
pub fn transactional_step<M: SlaveModel>(
    model: &mut M,
    step: impl FnOnce(&mut M) -> Result<StepOutcome, String>,
) -> Result<StepOutcome, String> {
    let mut next = model.clone();
    let outcome = step(&mut next)?;
    next.check_outputs()
        .map_err(|e| format!("the step is refused: {e}"))?;
    *model = next;
    Ok(outcome)
}

/// `generationTool` for a model's [`variables::ModelInfo`]: the name and version of the crate
/// that invokes it (expanded there), and this layer.
#[macro_export]
macro_rules! generation_tool {
    () => {
        concat!(
            env!("CARGO_PKG_NAME"),
            " ",
            env!("CARGO_PKG_VERSION"),
            " (fmi2-slave, fmu-build)"
        )
    };
}

#[doc(hidden)]
pub use fmi2_link;

/// Exports the 34 functions of the FMI 2.0 Co-Simulation C API for the model type `$model`
/// (a [`SlaveModel`]). Invoke it exactly once per cdylib: the symbols are `#[no_mangle]`.
/// Every function runs inside `catch_unwind` and checks its instance pointer against the
/// live instances of the library. The functions and their signatures are those of
/// `fmi2_link::fmi2_functions!`, each calling the generic function of the same name in
/// [`exports`].
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[doc(hidden)]
        type __Fmi2Model = $model;

        #[doc(hidden)]
        #[allow(non_snake_case)]
        mod __fmi2_exports {
            use ::std::ffi::c_char;
            use $crate::abi::*;

            $crate::fmi2_link::fmi2_functions!($crate::__fmi2_export_functions);
        }
    };
}

/// The `#[no_mangle]` wrappers of [`export_fmi2!`], one per signature.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_export_functions {
    ($(fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
                unsafe { $crate::exports::$name::<super::__Fmi2Model>($($arg),*) }
            }
        )*
    };
}
