//! The Model Exchange calls of an instance: event mode and continuous-time mode, time and
//! continuous states set by the host, derivatives, event indicators, nominals (the model's
//! one Model Exchange implementation, as the FMI 2.0 front end drives it). Each checks the
//! interface, the state and the array lengths first; a refused call changes nothing.

use fmi_core::DiscreteUpdate;

use super::*;

impl<M: Fmi3Model> Instance<M> {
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

    /// Number of continuous states.
    pub fn states_count() -> usize {
        M::info().continuous_states()
    }

    /// Number of event indicators.
    pub fn indicators_count() -> usize {
        M::info().model_exchange.map_or(0, |me| me.event_indicators)
    }

    /// fmi3EnterEventMode.
    pub fn enter_event_mode(&mut self) -> Status {
        const F: &str = "fmi3EnterEventMode";
        if let Err(s) = self.me_check(F, allowed::EVENT_OR_CONTINUOUS) {
            return s;
        }
        self.state = MachineState::EventMode;
        Status::Ok
    }

    /// fmi3UpdateDiscreteStates: one event iteration of the model, as a transaction.
    pub fn update_discrete_states(&mut self) -> Call<DiscreteUpdate> {
        const F: &str = "fmi3UpdateDiscreteStates";
        self.me_check(F, allowed::EVENT_MODE)?;
        let mut model = self.model.clone();
        let update = model
            .update_discrete_states(&self.logger)
            .and_then(|u| model.check_outputs().map(|()| u))
            .map_err(|e| self.error(F, &format!("{e}; the instance is unchanged")))?;
        self.model = model;
        if let Some(reason) = &update.terminate {
            self.logger.log(
                LogCategory::Warning,
                &format!("{F}: terminateSimulation: {reason}"),
            );
        }
        Ok(update)
    }

    /// fmi3EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> Status {
        const F: &str = "fmi3EnterContinuousTimeMode";
        if let Err(s) = self.me_check(F, allowed::EVENT_MODE) {
            return s;
        }
        self.state = MachineState::ContinuousTimeMode;
        Status::Ok
    }

    /// fmi3CompletedIntegratorStep: whether the model asks for event mode now.
    pub fn completed_integrator_step(&mut self) -> Call<bool> {
        const F: &str = "fmi3CompletedIntegratorStep";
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

    /// fmi3SetTime.
    pub fn set_time(&mut self, time: f64) -> Status {
        const F: &str = "fmi3SetTime";
        if let Err(s) = self.me_check(F, allowed::EVENT_OR_CONTINUOUS) {
            return s;
        }
        match self.model.set_time(time) {
            Ok(()) => Status::Ok,
            Err(e) => self.error(F, &format!("time = {time}: {e}; the instance is unchanged")),
        }
    }

    /// fmi3SetContinuousStates.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        const F: &str = "fmi3SetContinuousStates";
        if let Err(s) = self
            .me_check(F, allowed::CONTINUOUS_TIME_MODE)
            .and_then(|()| self.me_length(F, "nContinuousStates", x.len(), Self::states_count()))
        {
            return s;
        }
        match self.model.set_continuous_states(x) {
            Ok(()) => Status::Ok,
            Err(e) => self.error(F, &format!("{e}; the instance is unchanged")),
        }
    }

    /// fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators, fmi3GetContinuousStates and
    /// fmi3GetNominalsOfContinuousStates: `read` fills `out`, whose values must be finite.
    pub fn me_get(
        &self,
        function: &str,
        what: &str,
        out: &mut [f64],
        read: impl FnOnce(&M, &mut [f64]) -> Result<(), String>,
    ) -> Status {
        let (mask, declared) = match function {
            "fmi3GetEventIndicators" => (allowed::ME_GET, Self::indicators_count()),
            "fmi3GetNominalsOfContinuousStates" => (allowed::NOMINALS, Self::states_count()),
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
