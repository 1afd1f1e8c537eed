//! fmi3DoStep (no early return: the step of the FMI 2.0 front end, to the bit) and
//! fmi3GetOutputDerivatives.

use fmi_core::variables::Causality;
use fmi_core::{StepEnd, StepReport, StepStop};

use super::*;

/// What fmi3DoStep reports besides its status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// `terminateSimulation`.
    pub terminate: bool,
    /// `lastSuccessfulTime`.
    pub last_successful_time: f64,
}

impl<M: Fmi3Model> Instance<M> {
    /// fmi3DoStep: events are handled inside the step (`StepStop::AtTarget`), as fmi2DoStep
    /// does; a refused step leaves the model as it was.
    pub fn do_step(&mut self, tc: f64, h: f64, outcome: &mut StepOutcome) -> Status {
        const F: &str = "fmi3DoStep";
        let checked = self
            .interface_is(Interface::CoSimulation, F)
            .and_then(|()| self.check(F, allowed::STEP));
        if let Err(s) = checked {
            return s;
        }
        let t = self.model.time();
        let h_eff = match fmi_core::checks::step_length(tc, h, t, self.experiment.stop_time) {
            Ok(h) => h,
            Err(e) => return self.error(F, &e),
        };
        let report = self.model.do_step(h_eff, StepStop::AtTarget, &self.logger);
        *outcome = StepOutcome {
            terminate: false,
            last_successful_time: self.model.time(),
        };
        match report {
            Ok(StepReport {
                end: StepEnd::Reached,
                warning,
            }) => {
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
                outcome.terminate = true;
                outcome.last_successful_time = time;
                self.state = MachineState::StepDiscarded;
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

    /// fmi3GetOutputDerivatives.
    pub fn output_derivatives(&self, vrs: &[u32], orders: &[i32], out: &mut [f64]) -> Status {
        const F: &str = "fmi3GetOutputDerivatives";
        let checked = self
            .interface_is(Interface::CoSimulation, F)
            .and_then(|()| self.check(F, allowed::OUTPUT_DERIVATIVES));
        if let Err(s) = checked {
            return s;
        }
        let max = M::info().max_output_derivative_order as i32;
        let mut values = vec![0.0; out.len()];
        for ((vr, order), slot) in vrs.iter().zip(orders).zip(values.iter_mut()) {
            let v = match self.variable(F, *vr, Fmi3Type::Float64) {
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
        out.copy_from_slice(&values);
        Status::Ok
    }
}
