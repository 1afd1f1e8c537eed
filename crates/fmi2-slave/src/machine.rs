//! The FMI 2.0 state machine of both interfaces (Co-Simulation and Model Exchange): its
//! states, the states each function may be called in (per-function masks) and the status
//! codes.

use serde::{Deserialize, Serialize};

/// The states of an FMI 2.0 instance (the Co-Simulation ones, then Model Exchange's own;
/// serialized by position in the FMU state).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MachineState {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// fmi2DoStep returned fmi2Discard.
    StepFailed,
    /// A step was canceled (never entered: steps are synchronous).
    StepCanceled,
    /// After fmi2Terminate.
    Terminated,
    /// After fmi2Error from a step.
    Error,
    /// After a panic or fmi2Fatal: only fmi2FreeInstance.
    Fatal,
    /// Model Exchange: after initialization or fmi2EnterEventMode.
    EventMode,
    /// Model Exchange: between fmi2EnterContinuousTimeMode and the next event.
    ContinuousTimeMode,
}

impl MachineState {
    /// This state's bit in the allowed-state masks.
    pub const fn bit(self) -> u32 {
        1 << (self as u32)
    }
}

/// Allowed-state masks, one per function (FMI 2.0 standard, section 4.2.4).
pub mod allowed {
    use super::MachineState as S;

    const fn m(states: &[S]) -> u32 {
        let mut mask = 0;
        let mut i = 0;
        while i < states.len() {
            mask |= states[i].bit();
            i += 1;
        }
        mask
    }

    /// Every state but Fatal.
    pub const NOT_FATAL: u32 = m(&[
        S::Instantiated,
        S::InitializationMode,
        S::StepComplete,
        S::StepFailed,
        S::StepCanceled,
        S::Terminated,
        S::Error,
        S::EventMode,
        S::ContinuousTimeMode,
    ]);
    /// fmi2SetupExperiment, fmi2EnterInitializationMode.
    pub const INSTANTIATED: u32 = m(&[S::Instantiated]);
    /// fmi2ExitInitializationMode.
    pub const INIT: u32 = m(&[S::InitializationMode]);
    /// fmi2DoStep.
    pub const STEP: u32 = m(&[S::StepComplete]);
    /// fmi2Terminate.
    pub const TERMINATE: u32 = m(&[
        S::StepComplete,
        S::StepFailed,
        S::StepCanceled,
        S::Error,
        S::EventMode,
        S::ContinuousTimeMode,
    ]);
    /// fmi2Get* of variables.
    pub const GET: u32 = m(&[
        S::InitializationMode,
        S::StepComplete,
        S::StepFailed,
        S::StepCanceled,
        S::Terminated,
        S::Error,
        S::EventMode,
        S::ContinuousTimeMode,
    ]);
    /// fmi2Set* of variables (which variables: `Instance::set`).
    pub const SET: u32 = m(&[
        S::Instantiated,
        S::InitializationMode,
        S::StepComplete,
        S::EventMode,
        S::ContinuousTimeMode,
    ]);
    /// fmi2SetTime.
    pub const SET_TIME: u32 = m(&[S::EventMode, S::ContinuousTimeMode]);
    /// fmi2EnterEventMode.
    pub const ENTER_EVENT_MODE: u32 = m(&[S::EventMode, S::ContinuousTimeMode]);
    /// fmi2NewDiscreteStates, fmi2EnterContinuousTimeMode.
    pub const EVENT_MODE: u32 = m(&[S::EventMode]);
    /// fmi2SetContinuousStates, fmi2CompletedIntegratorStep.
    pub const CONTINUOUS_TIME_MODE: u32 = m(&[S::ContinuousTimeMode]);
    /// fmi2GetDerivatives, fmi2GetEventIndicators, fmi2GetContinuousStates.
    pub const ME_GET: u32 = m(&[S::EventMode, S::ContinuousTimeMode, S::Terminated, S::Error]);
    /// fmi2GetNominalsOfContinuousStates.
    pub const NOMINALS: u32 = m(&[
        S::Instantiated,
        S::EventMode,
        S::ContinuousTimeMode,
        S::Terminated,
        S::Error,
    ]);
    /// fmi2GetRealOutputDerivatives.
    pub const OUTPUT_DERIVATIVES: u32 = m(&[
        S::StepComplete,
        S::StepFailed,
        S::StepCanceled,
        S::Terminated,
        S::Error,
    ]);
    /// fmi2Get*Status.
    pub const STATUS: u32 = m(&[
        S::StepComplete,
        S::StepFailed,
        S::StepCanceled,
        S::Terminated,
    ]);
}

/// Result of a checked call: `Err(status)` has already been logged.
pub type Call<T = ()> = Result<T, Status>;

/// The status codes, as returned to the host.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// fmi2OK.
    Ok,
    /// fmi2Warning.
    Warning,
    /// fmi2Discard.
    Discard,
    /// fmi2Error.
    Error,
    /// fmi2Fatal.
    Fatal,
}

/// The state's name in messages.
pub fn name(state: MachineState) -> &'static str {
    match state {
        MachineState::Instantiated => "Instantiated",
        MachineState::InitializationMode => "InitializationMode",
        MachineState::StepComplete => "StepComplete",
        MachineState::StepFailed => "StepFailed",
        MachineState::StepCanceled => "StepCanceled",
        MachineState::Terminated => "Terminated",
        MachineState::Error => "Error",
        MachineState::Fatal => "Fatal",
        MachineState::EventMode => "EventMode",
        MachineState::ContinuousTimeMode => "ContinuousTimeMode",
    }
}
