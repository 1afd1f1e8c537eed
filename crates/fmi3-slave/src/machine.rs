//! The FMI 3.0 state machine of Co-Simulation and Model Exchange as far as this front end
//! goes: its states, the states each function may be called in (per-function masks) and the
//! status codes. Co-Simulation's event mode, intermediate update, configuration and
//! reconfiguration mode are never entered (the functions leading there are refused), so they
//! have no state here yet; `EventMode` is Model Exchange's.

use serde::{Deserialize, Serialize};

/// The states of an instance (serialized by position in the FMU state).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MachineState {
    /// After fmi3InstantiateCoSimulation or fmi3Reset.
    Instantiated,
    /// Between fmi3EnterInitializationMode and fmi3ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi3DoStep.
    StepMode,
    /// fmi3DoStep returned fmi3Discard with terminateSimulation: only fmi3Terminate goes on.
    StepDiscarded,
    /// After fmi3Terminate.
    Terminated,
    /// After fmi3Error from a step the model could not make sense of.
    Error,
    /// After a panic or fmi3Fatal: only fmi3FreeInstance.
    Fatal,
    /// Model Exchange: after initialization or fmi3EnterEventMode.
    EventMode,
    /// Model Exchange: between fmi3EnterContinuousTimeMode and the next event.
    ContinuousTimeMode,
}

impl MachineState {
    /// This state's bit in the allowed-state masks.
    pub const fn bit(self) -> u32 {
        1 << (self as u32)
    }

    /// The state's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            MachineState::Instantiated => "Instantiated",
            MachineState::InitializationMode => "InitializationMode",
            MachineState::StepMode => "StepMode",
            MachineState::StepDiscarded => "StepMode (after fmi3Discard)",
            MachineState::Terminated => "Terminated",
            MachineState::Error => "Error",
            MachineState::Fatal => "Fatal",
            MachineState::EventMode => "EventMode",
            MachineState::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }
}

/// Allowed-state masks, one per function (FMI 3.0 standard, section 4.3).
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
        S::StepMode,
        S::StepDiscarded,
        S::Terminated,
        S::Error,
        S::EventMode,
        S::ContinuousTimeMode,
    ]);
    /// fmi3EnterInitializationMode.
    pub const INSTANTIATED: u32 = m(&[S::Instantiated]);
    /// fmi3ExitInitializationMode.
    pub const INIT: u32 = m(&[S::InitializationMode]);
    /// fmi3DoStep.
    pub const STEP: u32 = m(&[S::StepMode]);
    /// fmi3Terminate.
    pub const TERMINATE: u32 = m(&[
        S::StepMode,
        S::StepDiscarded,
        S::Error,
        S::EventMode,
        S::ContinuousTimeMode,
    ]);
    /// fmi3Get* of variables, directional and adjoint derivatives.
    pub const GET: u32 = m(&[
        S::InitializationMode,
        S::StepMode,
        S::StepDiscarded,
        S::Terminated,
        S::Error,
        S::EventMode,
        S::ContinuousTimeMode,
    ]);
    /// fmi3Set* of variables (which variables: `Instance::set`).
    pub const SET: u32 = m(&[
        S::Instantiated,
        S::InitializationMode,
        S::StepMode,
        S::EventMode,
        S::ContinuousTimeMode,
    ]);
    /// fmi3GetOutputDerivatives.
    pub const OUTPUT_DERIVATIVES: u32 =
        m(&[S::StepMode, S::StepDiscarded, S::Terminated, S::Error]);
    /// fmi3SetTime, fmi3EnterEventMode (Model Exchange).
    pub const EVENT_OR_CONTINUOUS: u32 = m(&[S::EventMode, S::ContinuousTimeMode]);
    /// fmi3UpdateDiscreteStates, fmi3EnterContinuousTimeMode.
    pub const EVENT_MODE: u32 = m(&[S::EventMode]);
    /// fmi3SetContinuousStates, fmi3CompletedIntegratorStep.
    pub const CONTINUOUS_TIME_MODE: u32 = m(&[S::ContinuousTimeMode]);
    /// fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators, fmi3GetContinuousStates.
    pub const ME_GET: u32 = m(&[S::EventMode, S::ContinuousTimeMode, S::Terminated, S::Error]);
    /// fmi3GetNominalsOfContinuousStates.
    pub const NOMINALS: u32 = m(&[
        S::Instantiated,
        S::EventMode,
        S::ContinuousTimeMode,
        S::Terminated,
        S::Error,
    ]);
}

/// Result of a checked call: `Err(status)` has already been logged.
pub type Call<T = ()> = Result<T, Status>;

/// The status codes, as returned to the host.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// fmi3OK.
    Ok,
    /// fmi3Warning.
    Warning,
    /// fmi3Discard.
    Discard,
    /// fmi3Error.
    Error,
    /// fmi3Fatal.
    Fatal,
}
