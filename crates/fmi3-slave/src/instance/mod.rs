//! One FMU instance: the FMI 3.0 Co-Simulation state machine around a model of the `fmi_core`
//! contract (life cycle in `lifecycle.rs`, values in `values.rs`, the step in `step.rs`,
//! derivatives in `derivatives.rs`, the FMU state in `snapshot.rs`).

use fmi_core::variables::Variable;
use fmi_core::{Experiment, Interface, LogCategory};

mod derivatives;
mod lifecycle;
mod model_exchange;
mod snapshot;
mod step;
mod values;
pub use step::StepOutcome;

pub use super::logging::Logger;
pub use super::machine::{allowed, Call, MachineState, Status};
use super::model_description::TIME_REFERENCE;
use super::model_description::{indicator_index, with_article, Fmi3Type, INDICATOR, TIME};
use crate::Fmi3Model;

/// One instance.
pub struct Instance<M: Fmi3Model> {
    /// Logger of this instance.
    pub logger: Logger,
    /// State machine.
    pub state: MachineState,
    /// The interface it was instantiated for.
    interface: Interface,
    model: M,
    experiment: Experiment,
    /// Addresses of the FMU states this instance handed out and has not freed.
    pub saved_states: fmi_core::SavedStates,
}

impl<M: Fmi3Model> Instance<M> {
    /// A fresh instance for `interface`.
    pub fn new(logger: Logger, interface: Interface) -> Self {
        Self {
            logger,
            state: MachineState::Instantiated,
            interface,
            model: M::new(interface),
            experiment: Experiment::starting_at(0.0),
            saved_states: fmi_core::SavedStates::default(),
        }
    }

    /// Logs an error and returns fmi3Error, leaving the instance as it was.
    #[cold]
    pub fn error(&self, function: &str, message: &str) -> Status {
        self.logger
            .log(LogCategory::Error, &format!("{function}: {message}"));
        Status::Error
    }

    /// Checks that `function` may be called now.
    #[inline]
    pub fn check(&self, function: &str, mask: u32) -> Call {
        if self.state.bit() & mask != 0 {
            return Ok(());
        }
        Err(self.refuse_in_state(function))
    }

    /// A function this FMU does not provide: refused with `why` (fmi3Fatal in state Fatal).
    pub fn refuse(&self, function: &str, why: &str) -> Status {
        match self.check(function, allowed::NOT_FATAL) {
            Err(s) => s,
            Ok(()) => self.error(function, why),
        }
    }

    #[cold]
    #[inline(never)]
    fn refuse_in_state(&self, function: &str) -> Status {
        if self.state == MachineState::Fatal {
            self.logger.log(
                LogCategory::Error,
                &format!(
                    "{function}: the instance is in state Fatal; only fmi3FreeInstance is allowed"
                ),
            );
            return Status::Fatal;
        }
        self.error(
            function,
            &format!("not allowed in state {}", self.state.name()),
        )
    }

    /// After a successful initialization (and before termination).
    fn initialized(&self) -> bool {
        matches!(
            self.state,
            MachineState::StepMode | MachineState::EventMode | MachineState::ContinuousTimeMode
        )
    }

    /// The interface the instance was instantiated for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// Checks that the instance was instantiated for `interface`, the interface of `function`.
    pub fn interface_is(&self, interface: Interface, function: &str) -> Call {
        if self.interface == interface {
            return Ok(());
        }
        Err(self.refuse(
            function,
            &format!(
                "{function} is a {} function; this instance is {}",
                interface_name(interface),
                interface_name(self.interface)
            ),
        ))
    }

    /// The variable `vr` if it has the FMI 3.0 type `ty` (the independent variable `time`,
    /// [`TIME`], is not in the model's table).
    fn variable(&self, function: &str, vr: u32, ty: Fmi3Type) -> Call<&'static Variable> {
        if vr == TIME_REFERENCE && ty == Fmi3Type::Float64 {
            return Ok(&TIME);
        }
        if indicator_index(M::info(), vr).is_some() && ty == Fmi3Type::Float64 {
            return Ok(&INDICATOR);
        }
        match M::info().variable(vr) {
            Some(v) if Fmi3Type::of(v) == ty => Ok(v),
            found => Err(self.refuse_variable(function, vr, ty, found)),
        }
    }

    #[cold]
    #[inline(never)]
    fn refuse_variable(
        &self,
        function: &str,
        vr: u32,
        ty: Fmi3Type,
        found: Option<&Variable>,
    ) -> Status {
        let message = match found {
            None if vr == TIME_REFERENCE => format!(
                "value reference {vr} (time) is a Float64, not {}",
                with_article(ty)
            ),
            None => format!("unknown value reference {vr}"),
            Some(v) => format!(
                "value reference {vr} ({}) is {}, not {}",
                v.name,
                with_article(Fmi3Type::of(v)),
                with_article(ty)
            ),
        };
        self.error(function, &message)
    }
}

/// The interface's name in messages.
pub fn interface_name(interface: Interface) -> &'static str {
    match interface {
        Interface::CoSimulation => "Co-Simulation",
        Interface::ModelExchange => "Model Exchange",
    }
}
