//! The host's model of an FMU instance: the FMI 2.0 state machine of both interfaces as these
//! FMUs implement it (crates/fmi2-slave/src/machine.rs, `allowed` masks; instance/ for the
//! interface checks; exports/ for the functions that check no state), plus what the host
//! knows about time and logging. Model Exchange: Instantiated -> InitializationMode -> (exit)
//! EventMode <-> ContinuousTimeMode -> Terminated.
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
    /// Model Exchange: after initialization or fmi2EnterEventMode.
    EventMode,
    /// Model Exchange: after fmi2EnterContinuousTimeMode.
    ContinuousTimeMode,
}

use Machine as M;

/// The Co-Simulation functions a Model Exchange instance refuses whatever its state.
const CO_SIMULATION_ONLY: &[&str] = &[
    "fmi2DoStep",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetBooleanStatus",
];

/// True for the ten Model Exchange functions.
pub fn is_model_exchange(function: &str) -> bool {
    matches!(
        function,
        "fmi2EnterEventMode"
            | "fmi2NewDiscreteStates"
            | "fmi2EnterContinuousTimeMode"
            | "fmi2CompletedIntegratorStep"
            | "fmi2SetTime"
            | "fmi2SetContinuousStates"
            | "fmi2GetDerivatives"
            | "fmi2GetEventIndicators"
            | "fmi2GetContinuousStates"
            | "fmi2GetNominalsOfContinuousStates"
    )
}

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

/// What the state machine of an instance of either interface (`me`: Model Exchange) says
/// about `function` in state `m`: a function of the other interface is refused in any state
/// (the interface is checked before the state, so with fmi2Error even in Fatal).
pub fn gate(function: &str, m: Machine, me: bool) -> Gate {
    if foreign(function, me) {
        return Gate::Refused;
    }
    state_gate(function, m)
}

/// True when `function` belongs to the other interface than the instance's (`me`: Model
/// Exchange).
pub fn foreign(function: &str, me: bool) -> bool {
    if me {
        CO_SIMULATION_ONLY.contains(&function)
    } else {
        is_model_exchange(function)
    }
}

/// The states in which `function` is allowed, as the FMUs implement it.
fn state_gate(function: &str, m: Machine) -> Gate {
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
        M::EventMode,
        M::ContinuousTimeMode,
    ];
    let events = [M::EventMode, M::ContinuousTimeMode];
    match function {
        "fmi2SetDebugLogging" | "fmi2Reset" | "fmi2GetFMUstate" | "fmi2SetFMUstate" => {
            any(&not_fatal)
        }
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => any(&[M::Instantiated]),
        "fmi2ExitInitializationMode" => any(&[M::InitializationMode]),
        "fmi2DoStep" => any(&[M::StepComplete]),
        "fmi2Terminate" => any(&[
            M::StepComplete,
            M::StepFailed,
            M::StepCanceled,
            M::Error,
            M::EventMode,
            M::ContinuousTimeMode,
        ]),
        "fmi2GetReal"
        | "fmi2GetInteger"
        | "fmi2GetBoolean"
        | "fmi2GetString"
        | "fmi2GetDirectionalDerivative" => any(&[
            M::InitializationMode,
            M::StepComplete,
            M::StepFailed,
            M::StepCanceled,
            M::Terminated,
            M::Error,
            M::EventMode,
            M::ContinuousTimeMode,
        ]),
        "fmi2SetReal"
        | "fmi2SetInteger"
        | "fmi2SetBoolean"
        | "fmi2SetString"
        | "fmi2SetRealInputDerivatives" => any(&[
            M::Instantiated,
            M::InitializationMode,
            M::StepComplete,
            M::EventMode,
            M::ContinuousTimeMode,
        ]),
        "fmi2SetTime" | "fmi2EnterEventMode" => any(&events),
        "fmi2NewDiscreteStates" | "fmi2EnterContinuousTimeMode" => any(&[M::EventMode]),
        "fmi2SetContinuousStates" | "fmi2CompletedIntegratorStep" => any(&[M::ContinuousTimeMode]),
        "fmi2GetDerivatives" | "fmi2GetEventIndicators" | "fmi2GetContinuousStates" => {
            any(&[M::EventMode, M::ContinuousTimeMode, M::Terminated, M::Error])
        }
        "fmi2GetNominalsOfContinuousStates" => any(&[
            M::Instantiated,
            M::EventMode,
            M::ContinuousTimeMode,
            M::Terminated,
            M::Error,
        ]),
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
        "fmi2CancelStep" | "fmi2GetIntegerStatus" | "fmi2GetStringStatus" => Gate::AlwaysError,
        _ => Gate::Allowed,
    }
}

/// What a saved FMU state (and so fmi2SetFMUstate) carries, as far as the host models it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Info {
    /// A Model Exchange instance (else Co-Simulation).
    pub me: bool,
    pub machine: Machine,
    /// The FMU's current time (valid from StepComplete or EventMode on).
    pub time: f64,
    pub start: f64,
    pub stop: Option<f64>,
}

impl Info {
    /// A fresh (or reset) instance of the interface `me` (Model Exchange) or Co-Simulation.
    pub fn fresh(me: bool) -> Self {
        Self {
            me,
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
