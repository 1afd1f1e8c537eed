//! One FMU instance: the FMI 2.0 state machine around a model of the `fmi_core` contract, for
//! the interface it was instantiated for (Co-Simulation here, Model Exchange's own calls in
//! `model_exchange.rs`).

use serde::{Deserialize, Serialize};

use fmi_core::state_blob;
use fmi_core::variables::{BaseType, Causality, Variable};
use fmi_core::{Experiment, Interface, LogCategory, StepEnd, StepReport, StepStop};

mod directional;
mod model_exchange;
mod snapshot;
pub use model_exchange::EventInfo;

use super::logging::Logger;
pub use super::machine::{allowed, name, Call, MachineState, Status};
use super::model_description::type_element;
use crate::Fmi2Model;

/// Format version of the serialized instance state.
pub const STATE_FORMAT_VERSION: u16 = 2;

/// One instance.
pub struct Instance<M: Fmi2Model> {
    /// Logger of this instance.
    pub logger: Logger,
    /// The interface it was instantiated for.
    interface: Interface,
    /// State machine.
    pub state: MachineState,
    model: M,
    experiment: Experiment,
    terminated: bool,
    last_successful_time: f64,
    /// Addresses of the FMU states this instance handed out and has not freed.
    pub saved_states: fmi_core::SavedStates,
    /// Position in `M::info().variables` of each value reference up to the largest
    /// (`u16::MAX`: none), for a lookup without a search.
    index: Box<[u16]>,
}

/// The dense index of [`Instance::index`].
fn variable_index(variables: &[Variable]) -> Box<[u16]> {
    let len = variables
        .iter()
        .map(|v| v.value_reference as usize + 1)
        .max()
        .unwrap_or(0);
    let mut index = vec![u16::MAX; len];
    for (i, v) in variables.iter().enumerate() {
        index[v.value_reference as usize] = u16::try_from(i).unwrap_or(u16::MAX);
    }
    index.into_boxed_slice()
}

impl<M: Fmi2Model> Instance<M> {
    /// A fresh instance for `interface`.
    pub fn new(logger: Logger, interface: Interface) -> Self {
        Self {
            logger,
            interface,
            state: MachineState::Instantiated,
            model: M::new(interface),
            experiment: Experiment::starting_at(0.0),
            terminated: false,
            last_successful_time: 0.0,
            saved_states: fmi_core::SavedStates::default(),
            index: variable_index(M::info().variables),
        }
    }

    /// Logs an error and returns fmi2Error, leaving the instance as it was.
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

    /// Checks that `function`, a Co-Simulation function, is called on a Co-Simulation
    /// instance.
    fn co_simulation(&self, function: &str) -> Call {
        self.interface_is(Interface::CoSimulation, function)
    }

    /// Checks that the instance was instantiated for `interface`.
    #[inline]
    fn interface_is(&self, interface: Interface, function: &str) -> Call {
        if self.interface == interface {
            return Ok(());
        }
        Err(self.refuse_interface(interface, function))
    }

    #[cold]
    #[inline(never)]
    fn refuse_interface(&self, interface: Interface, function: &str) -> Status {
        self.error(
            function,
            &format!(
                "{function} is a {} function; this instance is {}",
                interface_name(interface),
                interface_name(self.interface)
            ),
        )
    }

    /// After a successful initialization (and before termination).
    fn initialized(&self) -> bool {
        matches!(
            self.state,
            MachineState::StepComplete | MachineState::EventMode | MachineState::ContinuousTimeMode
        )
    }

    #[cold]
    #[inline(never)]
    fn refuse_in_state(&self, function: &str) -> Status {
        if self.state == MachineState::Fatal {
            self.logger.log(
                LogCategory::Error,
                &format!(
                    "{function}: the instance is in state Fatal; only fmi2FreeInstance is allowed"
                ),
            );
            return Status::Fatal;
        }
        self.error(
            function,
            &format!("not allowed in state {}", name(self.state)),
        )
    }

    #[inline]
    fn variable(&self, function: &str, vr: u32, base: BaseType) -> Call<&'static Variable> {
        let found = self
            .index
            .get(vr as usize)
            .and_then(|&i| M::info().variables.get(usize::from(i)));
        match found {
            Some(v) if v.kind.base() == base => Ok(v),
            _ => Err(self.refuse_variable(function, vr, base)),
        }
    }

    #[cold]
    #[inline(never)]
    fn refuse_variable(&self, function: &str, vr: u32, base: BaseType) -> Status {
        match M::info().variable(vr) {
            None => self.error(function, &format!("unknown value reference {vr}")),
            Some(v) => self.error(
                function,
                &format!(
                    "value reference {vr} ({}) is a {}, not a {}",
                    v.name,
                    type_element(v.kind.base()),
                    type_element(base)
                ),
            ),
        }
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        if let Err(s) = self.check("fmi2SetDebugLogging", allowed::NOT_FATAL) {
            return s;
        }
        match self.logger.configure(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => self.error("fmi2SetDebugLogging", &e),
        }
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Status {
        if let Err(s) = self.check("fmi2SetupExperiment", allowed::INSTANTIATED) {
            return s;
        }
        if !start.is_finite() {
            return self.error(
                "fmi2SetupExperiment",
                &format!("startTime = {start} is not finite"),
            );
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return self.error(
                    "fmi2SetupExperiment",
                    &format!("stopTime = {stop} must be finite and ≥ startTime = {start}"),
                );
            }
        }
        self.experiment = Experiment {
            start_time: start,
            stop_time: stop,
            tolerance,
        };
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check("fmi2EnterInitializationMode", allowed::INSTANTIATED) {
            return s;
        }
        self.state = MachineState::InitializationMode;
        Status::Ok
    }

    /// fmi2ExitInitializationMode: validates every parameter and builds the simulation.
    pub fn exit_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check("fmi2ExitInitializationMode", allowed::INIT) {
            return s;
        }
        let before = self.model.clone();
        let result = self
            .model
            .initialize(&self.experiment, &self.logger)
            .and_then(|()| self.model.check_outputs());
        match result {
            Ok(()) => {
                self.state = match self.interface {
                    Interface::CoSimulation => MachineState::StepComplete,
                    Interface::ModelExchange => MachineState::EventMode,
                };
                self.last_successful_time = self.experiment.start_time;
                Status::Ok
            }
            Err(e) => {
                self.model = before;
                self.error(
                    "fmi2ExitInitializationMode",
                    &format!("{e}; the instance is unchanged"),
                )
            }
        }
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check("fmi2Terminate", allowed::TERMINATE) {
            return s;
        }
        self.state = MachineState::Terminated;
        Status::Ok
    }

    /// fmi2Reset: back to a fresh, instantiated model (logging settings kept).
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.check("fmi2Reset", allowed::NOT_FATAL) {
            return s;
        }
        self.model = M::new(self.interface);
        self.state = MachineState::Instantiated;
        self.experiment = Experiment::starting_at(0.0);
        self.terminated = false;
        self.last_successful_time = 0.0;
        Status::Ok
    }

    /// fmi2GetReal/Integer/Boolean for one type.
    pub fn get<T: Copy>(
        &self,
        function: &str,
        base: BaseType,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&M, u32) -> Result<T, String>,
    ) -> Status {
        if let Err(s) = self.check(function, allowed::GET) {
            return s;
        }
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let v = match self.variable(function, *vr, base) {
                Ok(v) => v,
                Err(s) => return s,
            };
            match read(&self.model, *vr) {
                Ok(x) => *slot = x,
                Err(e) => return self.error(function, &format!("{}: {e}", v.name)),
            }
        }
        Status::Ok
    }

    /// fmi2SetReal/Integer/Boolean for one type: all values are checked first, then applied
    /// to a copy that replaces the model only if every one was accepted.
    pub fn set<T: Copy>(
        &mut self,
        function: &str,
        base: BaseType,
        vrs: &[u32],
        values: &[T],
        write: impl Fn(&mut M, u32, T) -> Result<(), String>,
    ) -> Status {
        if let Err(s) = self.check(function, allowed::SET) {
            return s;
        }
        let mut model = self.model.clone();
        for (vr, value) in vrs.iter().zip(values) {
            let v = match self.variable(function, *vr, base) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let settable = match v.causality {
                Causality::Input => true,
                Causality::Parameter => matches!(
                    self.state,
                    MachineState::Instantiated | MachineState::InitializationMode
                ),
                _ => false,
            };
            if !settable {
                return self.error(
                    function,
                    &format!(
                        "{} ({:?}) cannot be set in state {}",
                        v.name,
                        v.causality,
                        name(self.state)
                    ),
                );
            }
            if let Err(e) = write(&mut model, *vr, *value) {
                return self.error(function, &format!("{}: {e}", v.name));
            }
        }
        if let Err(e) = self.outputs_after_set(&model) {
            return self.error(function, &e);
        }
        self.model = model;
        Status::Ok
    }

    /// Once initialized, a set must leave every Real output finite (inputs act at once).
    fn outputs_after_set(&self, model: &M) -> Result<(), String> {
        if !self.initialized() {
            return Ok(());
        }
        model
            .check_outputs()
            .map_err(|e| format!("refused: {e}; the instance is unchanged"))
    }

    /// fmi2SetRealInputDerivatives.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        const F: &str = "fmi2SetRealInputDerivatives";
        if let Err(s) = self
            .co_simulation(F)
            .and_then(|()| self.check(F, allowed::SET))
        {
            return s;
        }
        let mut model = self.model.clone();
        for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
            let v = match self.variable(F, *vr, BaseType::Float64) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if v.causality != Causality::Input {
                return self.error(F, &format!("{} is not an input", v.name));
            }
            if let Err(e) = model.set_input_derivative(*vr, *order, *value) {
                return self.error(F, &format!("{}: {e}", v.name));
            }
        }
        if let Err(e) = self.outputs_after_set(&model) {
            return self.error(F, &e);
        }
        self.model = model;
        Status::Ok
    }

    /// fmi2GetRealOutputDerivatives.
    pub fn get_real_output_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> Status {
        const F: &str = "fmi2GetRealOutputDerivatives";
        if let Err(s) = self
            .co_simulation(F)
            .and_then(|()| self.check(F, allowed::OUTPUT_DERIVATIVES))
        {
            return s;
        }
        let max = M::info().max_output_derivative_order as i32;
        for ((vr, order), slot) in vrs.iter().zip(orders).zip(out.iter_mut()) {
            let v = match self.variable(F, *vr, BaseType::Float64) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if v.causality != Causality::Output {
                return self.error(F, &format!("{} is not an output", v.name));
            }
            if *order < 1 || *order > max {
                return self.error(
                    F,
                    &format!("order {order} of {} is outside 1..={max}", v.name),
                );
            }
            match self.model.output_derivative(*vr, *order) {
                Ok(x) => *slot = x,
                Err(e) => return self.error(F, &format!("{}: {e}", v.name)),
            }
        }
        Status::Ok
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, tc: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if let Err(s) = self
            .co_simulation(F)
            .and_then(|()| self.check(F, allowed::STEP))
        {
            return s;
        }
        let t = self.model.time();
        let h_eff = match fmi_core::checks::step_length(tc, h, t, self.experiment.stop_time) {
            Ok(h_eff) => h_eff,
            Err(e) => return self.error(F, &e),
        };
        // A refused step leaves the model exactly as it was (the host may correct the inputs
        // and go on): `CoSimulation::do_step` is a transaction.
        match self.model.do_step(h_eff, StepStop::AtTarget, &self.logger) {
            Ok(StepReport {
                end: StepEnd::Reached,
                warning,
            }) => {
                self.last_successful_time = self.model.time();
                if warning {
                    Status::Warning
                } else {
                    Status::Ok
                }
            }
            Ok(StepReport {
                end: StepEnd::Terminate { time },
                ..
            }) => {
                // FMI 2.0 has no early return: the model cannot go on past `time`.
                self.last_successful_time = time;
                self.terminated = true;
                self.state = MachineState::StepFailed;
                Status::Discard
            }
            Ok(StepReport {
                end: StepEnd::Event { time, .. },
                ..
            }) => {
                self.state = MachineState::Error;
                self.error(
                    F,
                    &format!("the model stopped at an event at t = {time} s though asked to reach the end of the step"),
                )
            }
            Err(e) => self.error(F, &format!("{e}; the instance is unchanged")),
        }
    }

    /// fmi2GetRealStatus (fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> Call<f64> {
        self.co_simulation("fmi2GetRealStatus")?;
        self.check("fmi2GetRealStatus", allowed::STATUS)?;
        Ok(self.last_successful_time)
    }

    /// fmi2GetBooleanStatus (fmi2Terminated).
    pub fn terminated(&self) -> Call<bool> {
        self.co_simulation("fmi2GetBooleanStatus")?;
        self.check("fmi2GetBooleanStatus", allowed::STATUS)?;
        Ok(self.terminated)
    }

    /// fmi2GetStatus (fmi2DoStepStatus): steps are synchronous, so the last step's status.
    pub fn do_step_status(&self) -> Call<Status> {
        self.co_simulation("fmi2GetStatus")?;
        self.check("fmi2GetStatus", allowed::STATUS)?;
        Ok(match self.state {
            MachineState::StepFailed => Status::Discard,
            _ => Status::Ok,
        })
    }
}

/// The interface's name in messages.
fn interface_name(interface: Interface) -> &'static str {
    match interface {
        Interface::CoSimulation => "Co-Simulation",
        Interface::ModelExchange => "Model Exchange",
    }
}
