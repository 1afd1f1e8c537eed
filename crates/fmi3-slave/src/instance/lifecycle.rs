//! fmi3SetDebugLogging, fmi3EnterInitializationMode, fmi3ExitInitializationMode,
//! fmi3Terminate, fmi3Reset.

use super::*;

impl<M: Fmi3Model> Instance<M> {
    /// fmi3SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        if let Err(s) = self.check("fmi3SetDebugLogging", allowed::NOT_FATAL) {
            return s;
        }
        match self.logger.configure(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => self.error("fmi3SetDebugLogging", &e),
        }
    }

    /// fmi3EnterInitializationMode: the experiment, then InitializationMode.
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        const F: &str = "fmi3EnterInitializationMode";
        if let Err(s) = self.check(F, allowed::INSTANTIATED) {
            return s;
        }
        if !start.is_finite() {
            return self.error(F, &format!("startTime = {start} is not finite"));
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return self.error(
                    F,
                    &format!("stopTime = {stop} must be finite and ≥ startTime = {start}"),
                );
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.error(F, &format!("tolerance = {tol} must be finite and > 0"));
            }
        }
        self.experiment = Experiment {
            start_time: start,
            stop_time: stop,
            tolerance,
        };
        self.state = MachineState::InitializationMode;
        Status::Ok
    }

    /// fmi3ExitInitializationMode: validates every parameter and builds the simulation.
    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi3ExitInitializationMode";
        if let Err(s) = self.check(F, allowed::INIT) {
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
                    Interface::CoSimulation => MachineState::StepMode,
                    Interface::ModelExchange => MachineState::EventMode,
                };
                Status::Ok
            }
            Err(e) => {
                self.model = before;
                self.error(F, &format!("{e}; the instance is unchanged"))
            }
        }
    }

    /// fmi3Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check("fmi3Terminate", allowed::TERMINATE) {
            return s;
        }
        self.state = MachineState::Terminated;
        Status::Ok
    }

    /// fmi3Reset: back to a fresh, instantiated model (logging settings and the flags of
    /// instantiation kept).
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.check("fmi3Reset", allowed::NOT_FATAL) {
            return s;
        }
        self.model = M::new(self.interface);
        self.state = MachineState::Instantiated;
        self.experiment = Experiment::starting_at(0.0);
        Status::Ok
    }
}
