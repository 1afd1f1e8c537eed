//! The host's model of an FMU instance: the FMI 2.0 Co-Simulation state machine as these FMUs
//! implement it (crates/fmi2-slave/src/instance.rs, `allowed` masks; exports.rs for the
//! functions that check no state), plus what the host knows about time and logging.
//!
//! Transitions follow the FMUs' documented behaviour: a call returning fmi2Error changes
//! nothing (the host may correct it and go on), so the Error state is never entered;
//! fmi2Discard from fmi2DoStep moves to StepFailed; fmi2Fatal (a caught panic) moves to Fatal,
//! where the masked functions return fmi2Fatal.

/// The states of an FMI 2.0 Co-Simulation slave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Machine {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    /// Never entered by these FMUs (fmi2DoStep is synchronous); kept for the masks.
    StepCanceled,
    Terminated,
    /// Never entered: a refused call leaves the state as it was.
    Error,
    Fatal,
}

use Machine as M;

/// What the state machine says about a call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gate {
    /// Allowed in this state (the arguments may still be refused).
    Allowed,
    /// Not allowed: must return fmi2Error (fmi2Fatal in Fatal).
    Refused,
    /// Not provided at all: always fmi2Error (fmi2Fatal also accepted in Fatal).
    AlwaysError,
}

/// The states in which `function` is allowed, as the FMUs implement it.
pub fn gate(function: &str, m: Machine) -> Gate {
    let any = |states: &[Machine]| {
        if states.contains(&m) {
            Gate::Allowed
        } else {
            Gate::Refused
        }
    };
    let not_fatal = [
        M::Instantiated,
        M::InitializationMode,
        M::StepComplete,
        M::StepFailed,
        M::StepCanceled,
        M::Terminated,
        M::Error,
    ];
    match function {
        "fmi2SetDebugLogging" | "fmi2Reset" | "fmi2GetFMUstate" | "fmi2SetFMUstate" => {
            any(&not_fatal)
        }
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => any(&[M::Instantiated]),
        "fmi2ExitInitializationMode" => any(&[M::InitializationMode]),
        "fmi2DoStep" => any(&[M::StepComplete]),
        "fmi2Terminate" => any(&[M::StepComplete, M::StepFailed, M::StepCanceled, M::Error]),
        "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" => any(&[
            M::InitializationMode,
            M::StepComplete,
            M::StepFailed,
            M::StepCanceled,
            M::Terminated,
            M::Error,
        ]),
        "fmi2SetReal"
        | "fmi2SetInteger"
        | "fmi2SetBoolean"
        | "fmi2SetString"
        | "fmi2SetRealInputDerivatives" => {
            any(&[M::Instantiated, M::InitializationMode, M::StepComplete])
        }
        "fmi2GetRealOutputDerivatives" => any(&[
            M::StepComplete,
            M::StepFailed,
            M::StepCanceled,
            M::Terminated,
            M::Error,
        ]),
        "fmi2GetStatus" | "fmi2GetRealStatus" | "fmi2GetBooleanStatus" => any(&[
            M::StepComplete,
            M::StepFailed,
            M::StepCanceled,
            M::Terminated,
        ]),
        // No state check in exports.rs: allowed even in Fatal.
        "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate"
        | "fmi2FreeInstance" => Gate::Allowed,
        "fmi2GetDirectionalDerivative"
        | "fmi2CancelStep"
        | "fmi2GetIntegerStatus"
        | "fmi2GetStringStatus" => Gate::AlwaysError,
        _ => Gate::Allowed,
    }
}

/// What a saved FMU state (and so fmi2SetFMUstate) carries, as far as the host models it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Info {
    pub machine: Machine,
    /// The FMU's current time (valid from StepComplete on).
    pub time: f64,
    pub start: f64,
    pub stop: Option<f64>,
}

impl Info {
    /// A fresh (or reset) instance.
    pub fn fresh() -> Self {
        Self {
            machine: M::Instantiated,
            time: 0.0,
            start: 0.0,
            stop: None,
        }
    }
}

/// The logging configuration of an instance, as far as fmi2Error messages go (FMI 2.0
/// section 2.1.5 and the brief): errors reach the host's logger whatever loggingOn says,
/// until the host switches `logStatusError` (or `logAll`) off by name with
/// fmi2SetDebugLogging(fmi2False, ...); naming it with fmi2True, or fmi2True with no
/// categories, switches it on again.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Logging {
    /// The instance has a logger and an environment this host can attribute messages to.
    pub attributable: bool,
    /// logStatusError is switched on.
    pub errors: bool,
    /// An fmi2SetDebugLogging call was accepted (P7 findings are then grouped: they most
    /// likely share the one cause, the category semantics).
    pub reconfigured: bool,
}

impl Logging {
    /// True when an fmi2Error message must reach this host's logger.
    pub fn errors_visible(&self) -> bool {
        self.attributable && self.errors
    }

    /// The configuration after an accepted fmi2SetDebugLogging(on, categories).
    pub fn configured(self, on: bool, categories: &[&str]) -> Self {
        let named = categories
            .iter()
            .any(|c| *c == "logAll" || *c == "logStatusError");
        let errors = if named || (categories.is_empty() && on) {
            on
        } else {
            self.errors
        };
        Self {
            errors,
            reconfigured: true,
            ..self
        }
    }
}
