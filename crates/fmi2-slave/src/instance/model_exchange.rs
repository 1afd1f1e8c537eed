//! The Model Exchange calls of an instance: event mode and continuous-time mode, time and
//! continuous states set by the host, derivatives, event indicators, nominals. Each checks the
//! interface, the state and the array lengths first; a refused call changes nothing.

use super::*;

/// What `fmi2NewDiscreteStates` reports (`fmi2EventInfo`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    /// Another `fmi2NewDiscreteStates` is needed at this instant.
    pub new_discrete_states_needed: bool,
    /// The model cannot go on (the reason is logged).
    pub terminate_simulation: bool,
    /// The nominals of the continuous states changed.
    pub nominals_changed: bool,
    /// The continuous states were re-initialized.
    pub values_changed: bool,
    /// The next time event, if one is known.
    pub next_event_time: Option<f64>,
}

impl<M: Fmi2Model> Instance<M> {
    /// Checks that `function`, a Model Exchange function, may be called now.
    fn me_check(&self, function: &str, mask: u32) -> Call {
        self.interface_is(Interface::ModelExchange, function)?;
        self.check(function, mask)
    }

    /// Checks an array length against the declared one.
    fn me_length(&self, function: &str, what: &str, given: usize, declared: usize) -> Call {
        if given == declared {
            return Ok(());
        }
        Err(self.error(
            function,
            &format!("{what} = {given}, but the model has {declared}"),
        ))
    }

    fn states_count() -> usize {
        M::info().continuous_states()
    }

    fn indicators_count() -> usize {
        M::info().model_exchange.map_or(0, |me| me.event_indicators)
    }

    /// fmi2EnterEventMode.
    pub fn enter_event_mode(&mut self) -> Status {
        if let Err(s) = self.me_check("fmi2EnterEventMode", allowed::ENTER_EVENT_MODE) {
            return s;
        }
        self.state = MachineState::EventMode;
        Status::Ok
    }

    /// fmi2NewDiscreteStates: one event iteration of the model, as a transaction.
    pub fn new_discrete_states(&mut self, info: &mut EventInfo) -> Status {
        const F: &str = "fmi2NewDiscreteStates";
        if let Err(s) = self.me_check(F, allowed::EVENT_MODE) {
            return s;
        }
        let mut model = self.model.clone();
        let update = match model
            .update_discrete_states(&self.logger)
            .and_then(|u| model.check_outputs().map(|()| u))
        {
            Ok(u) => u,
            Err(e) => return self.error(F, &format!("{e}; the instance is unchanged")),
        };
        self.model = model;
        if let Some(reason) = &update.terminate {
            self.logger.log(
                LogCategory::Warning,
                &format!("{F}: terminateSimulation: {reason}"),
            );
        }
        *info = EventInfo {
            new_discrete_states_needed: update.again,
            terminate_simulation: update.terminate.is_some(),
            nominals_changed: update.nominals_changed,
            values_changed: update.states_changed,
            next_event_time: update.next_event_time,
        };
        if update.warning || update.terminate.is_some() {
            Status::Warning
        } else {
            Status::Ok
        }
    }

    /// fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> Status {
        if let Err(s) = self.me_check("fmi2EnterContinuousTimeMode", allowed::EVENT_MODE) {
            return s;
        }
        self.state = MachineState::ContinuousTimeMode;
        Status::Ok
    }

    /// fmi2CompletedIntegratorStep: whether the model asks for event mode now.
    pub fn completed_integrator_step(&mut self) -> Call<bool> {
        const F: &str = "fmi2CompletedIntegratorStep";
        self.me_check(F, allowed::CONTINUOUS_TIME_MODE)?;
        let mut model = self.model.clone();
        match model.completed_integrator_step(&self.logger) {
            Ok(enter) => {
                self.model = model;
                Ok(enter)
            }
            Err(e) => Err(self.error(F, &format!("{e}; the instance is unchanged"))),
        }
    }

    /// fmi2SetTime.
    pub fn set_time(&mut self, time: f64) -> Status {
        const F: &str = "fmi2SetTime";
        if let Err(s) = self.me_check(F, allowed::SET_TIME) {
            return s;
        }
        match self.model.set_time(time) {
            Ok(()) => Status::Ok,
            Err(e) => self.error(F, &format!("time = {time}: {e}; the instance is unchanged")),
        }
    }

    /// fmi2SetContinuousStates.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        const F: &str = "fmi2SetContinuousStates";
        if let Err(s) = self
            .me_check(F, allowed::CONTINUOUS_TIME_MODE)
            .and_then(|()| self.me_length(F, "nx", x.len(), Self::states_count()))
        {
            return s;
        }
        match self.model.set_continuous_states(x) {
            Ok(()) => Status::Ok,
            Err(e) => self.error(F, &format!("{e}; the instance is unchanged")),
        }
    }

    /// fmi2GetDerivatives, fmi2GetEventIndicators, fmi2GetContinuousStates and
    /// fmi2GetNominalsOfContinuousStates: `read` fills `out`, whose values must be finite.
    pub fn me_get(
        &self,
        function: &str,
        what: &str,
        out: &mut [f64],
        read: impl FnOnce(&M, &mut [f64]) -> Result<(), String>,
    ) -> Status {
        let (mask, declared) = match function {
            "fmi2GetEventIndicators" => (allowed::ME_GET, Self::indicators_count()),
            "fmi2GetNominalsOfContinuousStates" => (allowed::NOMINALS, Self::states_count()),
            _ => (allowed::ME_GET, Self::states_count()),
        };
        if let Err(s) = self
            .me_check(function, mask)
            .and_then(|()| self.me_length(function, what, out.len(), declared))
        {
            return s;
        }
        if let Err(e) = read(&self.model, out) {
            return self.error(function, &e);
        }
        if let Some(k) = out.iter().position(|v| !v.is_finite()) {
            return self.error(
                function,
                &format!("element {k} would be {} (internal error)", out[k]),
            );
        }
        Status::Ok
    }
}
