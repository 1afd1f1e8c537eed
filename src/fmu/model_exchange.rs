//! FrictionWedge as Model Exchange: the host sets time and the five continuous states and
//! integrates their derivatives; the event iteration switches the mode with the
//! Co-Simulation solver's rules (`Simulator::me_update`) and reports contact loss as the
//! Co-Simulation steps do, `contact_loss_action = 1` ending the simulation
//! (`terminateSimulation`: Model Exchange has no discarded step).

use fmi_core::{DiscreteUpdate, Interface, Log, LogCategory, ModelExchange};

use super::{describe, vr, ContactLossAction, FrictionWedge};
use crate::solver::{Simulator, Statistics, ME_STATES};

impl FrictionWedge {
    /// The initialized simulator, or the message refusing the call.
    fn initialized(&self) -> Result<&Simulator, String> {
        self.sim
            .as_ref()
            .ok_or_else(|| "the simulation is not initialized".to_string())
    }

    fn initialized_mut(&mut self) -> Result<&mut Simulator, String> {
        self.outputs = std::cell::OnceCell::new();
        self.sim
            .as_mut()
            .ok_or_else(|| "the simulation is not initialized".to_string())
    }

    /// Model Exchange: an input set acts at once on the derivatives and indicators, never on
    /// the mode (that changes only in event mode).
    pub(super) fn apply_inputs_now(&mut self) {
        let trajectory = |sim: &Simulator| self.settings.trajectory(sim.state().time);
        if let Some(inputs) = self.sim.as_ref().map(trajectory) {
            if let Some(sim) = self.sim.as_mut() {
                sim.me_set_inputs(inputs);
            }
            self.outputs = std::cell::OnceCell::new();
        }
    }

    /// A tracked integral now (at the settings' start before initialization).
    pub(super) fn statistic_value(
        &self,
        value: impl FnOnce(&Statistics) -> f64,
    ) -> Result<f64, String> {
        match self.settled() {
            Some(sim) => Ok(value(&sim.statistics())),
            None => Ok(value(&self.simulator()?.statistics())),
        }
    }

    /// The `k`-th state derivative at the current state.
    pub(super) fn derivative_value(&self, k: usize) -> Result<f64, String> {
        let dx = match self.settled() {
            Some(sim) => sim.me_derivatives(),
            None => self.simulator()?.me_derivatives(),
        };
        Ok(dx[k])
    }

    /// One event iteration: the mode switch that is due, then the start or end of a loss
    /// of contact (reported once per episode, as in Co-Simulation).
    pub(super) fn me_update(&mut self, log: Log) -> Result<DiscreteUpdate, String> {
        let action = self.settings.contact_loss_action();
        let episode = self.contact_loss_episode;
        let sim = self.initialized_mut()?;
        let u = sim.me_update();
        if let Some(e) = &u.event {
            if log.enabled(LogCategory::Events) {
                log.log(LogCategory::Events, &describe(e));
            }
        }
        let lost = sim.me_contact_lost();
        let t = sim.state().time;
        let next_event_time = sim.me_next_event_time();
        let mut update = DiscreteUpdate {
            states_changed: u.states_changed,
            next_event_time,
            ..DiscreteUpdate::default()
        };
        if lost && !episode {
            self.contact_loss_episode = true;
            match action {
                ContactLossAction::Discard => {
                    update.terminate = Some(format!(
                        "t = {t:.15} s: a normal force turned negative, the bilateral contact \
                         model is invalid (contact_loss_action = 1: the simulation ends here)"
                    ));
                }
                ContactLossAction::Warn | ContactLossAction::Notice => {
                    let quiet = action == ContactLossAction::Notice;
                    log.log(
                        if quiet {
                            LogCategory::Notice
                        } else {
                            LogCategory::Warning
                        },
                        &format!(
                            "t = {t:.15} s: contact lost (a normal force turned negative); the \
                             bilateral model is invalid while contact_lost = true (warned once \
                             per episode)"
                        ),
                    );
                    update.warning = !quiet;
                }
            }
        } else if !lost && episode {
            self.contact_loss_episode = false;
        }
        Ok(update)
    }
}

impl ModelExchange for FrictionWedge {
    fn set_time(&mut self, time: f64) -> Result<(), String> {
        let sim = self.initialized_mut()?;
        let x = sim.me_states();
        sim.me_set(time, &x).map_err(|e| e.message)
    }

    fn continuous_states(&self, x: &mut [f64]) -> Result<(), String> {
        x.copy_from_slice(&self.initialized()?.me_states());
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        let x: &[f64; ME_STATES] = x
            .try_into()
            .map_err(|_| format!("{} states expected", ME_STATES))?;
        let sim = self.initialized_mut()?;
        let t = sim.state().time;
        sim.me_set(t, x).map_err(|e| e.message)
    }

    fn nominals(&self, n: &mut [f64]) -> Result<(), String> {
        let nominals = match &self.sim {
            Some(sim) => sim.me_nominals(),
            None => self.simulator()?.me_nominals(),
        };
        n.copy_from_slice(&nominals);
        Ok(())
    }

    fn derivatives(&self, dx: &mut [f64]) -> Result<(), String> {
        dx.copy_from_slice(&self.initialized()?.me_derivatives());
        Ok(())
    }

    fn event_indicators(&self, z: &mut [f64]) -> Result<(), String> {
        z.copy_from_slice(&self.initialized()?.me_indicators(self.contact_loss_episode));
        Ok(())
    }
}

impl FrictionWedge {
    /// ∂`unknown`/∂`known` at the current point in the current mode: a central difference
    /// with a step of the known's nominal size, on a copy whose mode stays fixed (inputs act
    /// as in Model Exchange, without a decision). Exact up to rounding: in a mode every Real
    /// output and derivative is a polynomial of degree ≤ 2 in each state and input (affine
    /// forces and accelerations, the friction power bilinear in Y_b and Ẏ_b, Y_b²).
    pub(super) fn exact_partial(&self, unknown: u32, known: u32) -> Result<f64, String> {
        let sim = self.settled().ok_or("the simulation is not initialized")?;
        let sim = sim.into_owned();
        let state = STATE_VRS.iter().position(|&s| s == known);
        let step = match state {
            Some(k) => sim.me_nominals()[k],
            None => self.input_step(known, &sim)?,
        };
        let at = |delta: f64| -> Result<f64, String> {
            let mut m = self.probe(sim.clone());
            m.interface = Interface::ModelExchange;
            match state {
                Some(k) => {
                    let sim = m.initialized_mut()?;
                    let mut x = sim.me_states();
                    x[k] += delta;
                    let t = sim.state().time;
                    sim.me_set(t, &x).map_err(|e| e.message)?;
                }
                None => {
                    let value = m.read_float64(known)?;
                    m.write_float64(known, value + delta)?;
                }
            }
            m.read_float64(unknown)
        };
        Ok((at(step)? - at(-step)?) / (2.0 * step))
    }

    /// The step of a central difference in the input `known`: its nominal size.
    fn input_step(&self, known: u32, sim: &Simulator) -> Result<f64, String> {
        let [y, v, ..] = sim.me_nominals();
        let p = sim.parameters();
        match known {
            vr::side_frame_displacement => Ok(y),
            vr::side_frame_velocity => Ok(v),
            vr::side_frame_acceleration => Ok(p.gravity.max(1.0)),
            vr::bolster_external_force => Ok((p.bolster_mass * p.gravity).max(1.0)),
            _ => Err(format!(
                "value reference {known} is not a Real input or a state"
            )),
        }
    }
}

/// The continuous states' value references, in state order.
const STATE_VRS: [u32; ME_STATES] = [
    vr::bolster_displacement,
    vr::bolster_velocity,
    vr::friction_energy,
    vr::displacement_integral,
    vr::displacement_squared_integral,
];
