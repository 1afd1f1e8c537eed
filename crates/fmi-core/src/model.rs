//! The traits a model implements for the front ends. Value references reaching these methods
//! exist, have the asked type and may be accessed in the current state: the front ends check
//! that. The names are FMI 3.0's (`Float64`, `Int32`); FMI 2.0's Real and Integer are the same
//! types, and an FMI 3.0 enumeration is an `Int32` here (the front end converts).

use serde::{Deserialize, Serialize};

use crate::log::Log;
use crate::variables::{BaseType, Causality, ModelInfo};

/// The interface an instance was created for; fixed at instantiation. In Co-Simulation the
/// model owns time and its continuous states; in Model Exchange the host does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Interface {
    /// The model integrates itself (`do_step`).
    CoSimulation,
    /// The host integrates the model's derivatives.
    ModelExchange,
}

/// What the host says of the experiment (FMI 2.0 `fmi2SetupExperiment`, FMI 3.0
/// `fmi3EnterInitializationMode`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// Start time [s].
    pub start_time: f64,
    /// Stop time [s], if the host defines one.
    pub stop_time: Option<f64>,
    /// Relative tolerance, if the host defines one.
    pub tolerance: Option<f64>,
}

impl Experiment {
    /// An experiment that only fixes its start time.
    pub fn starting_at(start_time: f64) -> Self {
        Self {
            start_time,
            stop_time: None,
            tolerance: None,
        }
    }
}

/// What a front end drives, whatever the FMI version and interface.
pub trait Model: Sized + Clone {
    /// Identity, variables, units.
    fn info() -> &'static ModelInfo;
    /// A model at its start values, for `interface`.
    fn new(interface: Interface) -> Self;
    /// Value of a Float64 (FMI 2.0 Real) variable; outputs are computed on demand.
    fn get_float64(&self, vr: u32) -> Result<f64, String>;
    /// Value of an Int32 (FMI 2.0 Integer) variable.
    fn get_int32(&self, vr: u32) -> Result<i32, String>;
    /// Value of a Boolean variable.
    fn get_boolean(&self, vr: u32) -> Result<bool, String>;
    /// Sets a Float64 parameter or input.
    fn set_float64(&mut self, vr: u32, value: f64) -> Result<(), String>;
    /// Sets an Int32 parameter or input.
    fn set_int32(&mut self, vr: u32, value: i32) -> Result<(), String>;
    /// Sets a Boolean parameter or input.
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String>;
    /// Validates the parameters and builds the simulation at `experiment.start_time`.
    fn initialize(&mut self, experiment: &Experiment, log: Log) -> Result<(), String>;
    /// Current simulation time [s].
    fn time(&self) -> f64;
    /// Checks that every Float64 output is finite; a front end calls it after every call that
    /// succeeds on an initialized model (initialization, restore, set of inputs) and refuses
    /// the call, restoring the instance, when it fails. The default reads each Float64 output
    /// with [`Model::get_float64`]; a model may check a bound on its state instead when that
    /// implies finite outputs.
    fn check_outputs(&self) -> Result<(), String> {
        for v in Self::info().variables {
            let is_real_output =
                v.causality == Causality::Output && v.kind.base() == BaseType::Float64;
            if is_real_output {
                let x = self.get_float64(v.value_reference)?;
                if !x.is_finite() {
                    return Err(format!("output {} would be {x}", v.name));
                }
            }
        }
        Ok(())
    }
    /// Handles what is due at the current instant (Model Exchange event iteration, a switch
    /// a Co-Simulation step left to event mode); a second call at the same instant with the
    /// same inputs changes nothing. The default: a model without discrete states.
    fn update_discrete_states(&mut self, _log: Log) -> Result<DiscreteUpdate, String> {
        Ok(DiscreteUpdate::default())
    }
    /// ∂`unknown`/∂`known` at the current point in the current mode (directional and adjoint
    /// derivatives are built from it). The default: not provided.
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String> {
        Err(format!(
            "partial derivatives are not provided (unknown {unknown}, known {known})"
        ))
    }
    /// Serializes the complete state (portable, versioned).
    fn save(&self) -> Vec<u8>;
    /// Restores a state written by [`Model::save`]; rejects corrupt data and anything that
    /// [`Model::initialize`] would refuse (parameters, magnitudes), with a message.
    fn restore(bytes: &[u8]) -> Result<Self, String>;
}

/// How far a step may go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepStop {
    /// To the end of the step, events handled inside (FMI 2.0; FMI 3.0 without early return).
    AtTarget,
    /// To the first event at most. `defer_switch`: stop at the event with the switch still to
    /// do, [`Model::update_discrete_states`] applying it in event mode; else stop just after the switch.
    AtEvent {
        /// Leave the switch to event mode.
        defer_switch: bool,
    },
}

/// Where a step ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepEnd {
    /// At the end of the step.
    Reached,
    /// Early, at an event at `time` (only when asked with [`StepStop::AtEvent`]); `deferred`:
    /// the switch waits for event mode.
    Event {
        /// Event time [s].
        time: f64,
        /// The switch is still to do.
        deferred: bool,
    },
    /// Early, at `time`, after which the model cannot go on (the reason is logged).
    Terminate {
        /// Time up to which the step is valid [s].
        time: f64,
    },
}

/// How a step ended, and whether a warning was logged on the way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Where it ended.
    pub end: StepEnd,
    /// A warning was logged (the step's status is a warning).
    pub warning: bool,
}

impl StepReport {
    /// Reached the end of the step without warning.
    pub const REACHED: StepReport = StepReport {
        end: StepEnd::Reached,
        warning: false,
    };
}

/// A model that integrates itself over communication steps.
pub trait CoSimulation: Model {
    /// Integrates [time, time + h] (or to where `stop` says) with the inputs set since the
    /// last step, as a transaction: `Ok` leaves every Float64 output finite
    /// ([`Model::check_outputs`] passes), `Err` leaves the model exactly as it was.
    /// [`transactional_step`] gives both to any step. `h`, not an end time: the front end
    /// computes it once, so every front end steps with the same arithmetic.
    fn do_step(&mut self, h: f64, stop: StepStop, log: Log) -> Result<StepReport, String>;
    /// Sets the `order`-th time derivative (≥ 1) of a Float64 input for the next step (FMI
    /// 2.0 only: `fmi2SetRealInputDerivatives`).
    fn set_input_derivative(&mut self, vr: u32, order: i32, value: f64) -> Result<(), String>;
    /// The `order`-th time derivative (≥ 1) of a Float64 output at the current time.
    fn output_derivative(&self, vr: u32, order: i32) -> Result<f64, String>;
}

/// What one event iteration decided ([`Model::update_discrete_states`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DiscreteUpdate {
    /// Another iteration is needed at this instant.
    pub again: bool,
    /// The model cannot go on; the reason.
    pub terminate: Option<String>,
    /// The continuous states were re-initialized.
    pub states_changed: bool,
    /// The nominals of the continuous states changed.
    pub nominals_changed: bool,
    /// The next time event, if one is known.
    pub next_event_time: Option<f64>,
    /// A warning was logged.
    pub warning: bool,
}

/// A model whose continuous states a host integrates. Its states and their derivatives are
/// declared in the variable table ([`crate::variables::Variable::derivative_of`]) and its
/// number of event indicators in [`ModelInfo::model_exchange`]; a model without a Model
/// Exchange interface (`model_exchange: None`) implements this trait with the defaults, which
/// a front end never calls. `x`, `dx`, `z` and `n` have the lengths the declarations give.
pub trait ModelExchange: Model {
    /// Sets the time of the next evaluation [s]: finite and bounded, else refused with the
    /// model unchanged.
    fn set_time(&mut self, _time: f64) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    /// Writes the continuous states into `x`.
    fn continuous_states(&self, _x: &mut [f64]) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    /// Sets the continuous states; refuses non-finite or unbounded values with the model
    /// unchanged. Never changes a discrete state.
    fn set_continuous_states(&mut self, _x: &[f64]) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    /// Nominal magnitudes of the continuous states (positive).
    fn nominals(&self, _n: &mut [f64]) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    /// The state derivatives at the current time, states and inputs (a pure function: hosts
    /// evaluate it at earlier times too).
    fn derivatives(&self, _dx: &mut [f64]) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    /// The event indicators: an event is a change of sign.
    fn event_indicators(&self, _z: &mut [f64]) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    /// After an accepted integrator step: `true` asks the host for event mode now.
    fn completed_integrator_step(&mut self, _log: Log) -> Result<bool, String> {
        Ok(false)
    }
}

const NO_MODEL_EXCHANGE: &str = "this model has no Model Exchange interface";

/// Runs `step` on `model` and puts back the copy taken before it unless the step succeeds
/// with every Float64 output finite: a [`CoSimulation::do_step`] with the transaction it
/// promises, for a model that has no cheaper way to undo a step (one copy per step, none
/// moved back when the step succeeds).
pub fn transactional_step<M: Model>(
    model: &mut M,
    step: impl FnOnce(&mut M) -> Result<StepReport, String>,
) -> Result<StepReport, String> {
    let before = model.clone();
    let result = step(model).and_then(|report| {
        model
            .check_outputs()
            .map(|()| report)
            .map_err(|e| format!("the step is refused: {e}"))
    });
    if result.is_err() {
        *model = before;
    }
    result
}
