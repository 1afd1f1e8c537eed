//! The FrictionWedge FMU: the model and solver behind the `fmi_core` contract, Co-Simulation
//! here and Model Exchange in `model_exchange.rs`. Its variables are declared once in
//! `variables.rs` ([`VARIABLES`], [`vr`]), what the host sets is kept in `settings.rs`.

mod model_exchange;
mod settings;
mod variables;

use std::borrow::Cow;
use std::cell::OnceCell;

use serde::{Deserialize, Serialize};

use crate::model::limits;
use crate::model::{Coefficients, HarmonicBalance, Parameters};
use crate::solver::{Advance, Event, Mode, Outputs, Simulator, SolverState};
use fmi_core::checks::{restore_model_state, save_model_state};
use fmi_core::variables::{BaseType, Causality, InputRules, ModelInfo};
use fmi_core::{
    CoSimulation, DiscreteUpdate, Experiment, Interface, Log, LogCategory, Model, StepEnd,
    StepReport, StepStop,
};
use settings::Settings;
pub use variables::{var, vr, ContactLossAction, INFO, VARIABLES};

/// Format version of the model part of the FMU state.
const MODEL_STATE_VERSION: u16 = 5;

/// The FrictionWedge model as an FMI slave.
#[derive(Debug, Clone)]
pub struct FrictionWedge {
    /// Co-Simulation (the model integrates itself) or Model Exchange (the host does).
    interface: Interface,
    settings: Settings,
    sim: Option<Simulator>,
    harmonic_balance: Option<HarmonicBalance>,
    contact_loss_episode: bool,
    /// Inputs (or their derivatives) set since the last step or initialization: the simulator
    /// has not seen them yet. The mode at an instant is decided once, from all inputs of that
    /// instant, when they are used (the next `fmi2DoStep`, or a read of the outputs), so it
    /// never depends on the order or grouping of the set calls.
    inputs_pending: bool,
    /// The outputs now (with the pending inputs applied), computed when first read after a
    /// step or a set of an input: a step costs nothing for outputs nobody reads.
    outputs: OnceCell<Outputs>,
    /// No input set since the last step, whose inputs were constants: the next step's are
    /// the same constants (`!inputs_pending` and constant simulator inputs, kept at hand).
    steady_inputs: bool,
}

#[derive(Serialize, Deserialize)]
struct SavedModel {
    interface: Interface,
    settings: Settings,
    state: Option<SolverState>,
    contact_loss_episode: bool,
    inputs_pending: bool,
}

impl InputRules for FrictionWedge {
    const DERIVATIVE_RATE: f64 = limits::ANGULAR_FREQUENCY.1;

    fn input_changed(&mut self) {
        if self.interface == Interface::ModelExchange {
            self.apply_inputs_now();
        } else {
            self.mark_inputs_pending();
        }
    }
}

impl FrictionWedge {
    /// The simulator at time 0 for the settings, or the message refusing them.
    fn simulator(&self) -> Result<Simulator, String> {
        let s = &self.settings;
        let load = &var::bolster_static_load;
        limits::magnitude(
            load.name,
            s.static_load,
            limits::MAX_FORCE,
            load.unit.unwrap_or(""),
        )
        .map_err(|e| e.message)?;
        // Inputs are checked when set; a restored state is checked here too.
        self.each_input(|name, unit, input, max| {
            limits::magnitude(name, input.value, max, unit).map_err(|e| e.message)?;
            for (j, d) in input.derivatives.iter().enumerate() {
                let bound = max * Self::DERIVATIVE_RATE.powi(j as i32 + 1);
                limits::magnitude(name, *d, bound, "")
                    .map_err(|e| format!("the derivative of order {} of {}", j + 1, e.message))?;
            }
            Ok(())
        })?;
        let mut sim = Simulator::new(
            s.params,
            s.excitation()?,
            s.options()?,
            s.initial_displacement,
            s.initial_velocity,
        )
        .map_err(|e| e.message)?;
        sim.set_inputs(s.trajectory(0.0));
        sim.start_at(0.0).map_err(|e| e.message)?;
        Ok(sim)
    }

    /// Records that an input changed; the simulator sees it when it is used.
    fn mark_inputs_pending(&mut self) {
        if self.sim.is_some() {
            self.inputs_pending = true;
            self.steady_inputs = false;
            self.outputs = OnceCell::new();
        }
    }

    /// Recomputes [`FrictionWedge::steady_inputs`] after the simulator's inputs changed.
    fn update_steady_inputs(&mut self) {
        self.steady_inputs = !self.inputs_pending
            && self
                .sim
                .as_ref()
                .is_some_and(|sim| sim.state().inputs.is_constant());
    }

    /// The simulator with every input set so far applied (the stick rule decides at rest).
    fn settled(&self) -> Option<Cow<'_, Simulator>> {
        let sim = self.sim.as_ref()?;
        if !self.inputs_pending {
            return Some(Cow::Borrowed(sim));
        }
        let mut s = sim.clone();
        s.set_inputs(self.settings.trajectory(s.state().time));
        Some(Cow::Owned(s))
    }

    /// `read` of the outputs now (computed once after each change).
    fn with_outputs<T>(&self, read: impl FnOnce(&Outputs) -> T) -> Result<T, String> {
        if let Some(o) = self.outputs.get() {
            return Ok(read(o));
        }
        match (&self.sim, self.inputs_pending) {
            // Without pending inputs, straight from the simulator (no `Cow` to move).
            (Some(sim), false) => Ok(read(self.outputs.get_or_init(|| sim.outputs()))),
            (Some(_), true) => {
                let outputs = self.settled().map(|sim| sim.outputs());
                Ok(read(
                    self.outputs.get_or_init(|| outputs.unwrap_or_default()),
                ))
            }
            (None, _) => Ok(read(&self.simulator()?.outputs())),
        }
    }

    /// A variable of the solver state: straight from the state once initialized (pending
    /// inputs change the mode and forces at once, never the state), else as an output.
    #[inline]
    fn state_or_output(
        &self,
        state: impl FnOnce(&SolverState) -> f64,
        output: impl FnOnce(&Outputs) -> f64,
    ) -> Result<f64, String> {
        match &self.sim {
            Some(sim) => Ok(state(sim.state())),
            None => self.with_outputs(output),
        }
    }

    /// A calculated parameter: `value` of the parameters, the coefficients and the harmonic
    /// balance of the simulation (of the settings before initialization).
    fn calculated(
        &self,
        value: impl FnOnce(&Parameters, &Coefficients, Option<HarmonicBalance>) -> f64,
    ) -> Result<f64, String> {
        let provisional;
        let (sim, hb) = match &self.sim {
            Some(sim) => (sim, self.harmonic_balance),
            None => {
                provisional = self.simulator()?;
                (&provisional, harmonic_balance(&provisional))
            }
        };
        Ok(value(sim.parameters(), sim.coefficients(), hb))
    }

    /// A model whose simulator, settled, is `sim` (its outputs are `sim`'s).
    fn probe(&self, sim: Simulator) -> Self {
        Self {
            interface: self.interface,
            settings: self.settings,
            sim: Some(sim),
            harmonic_balance: self.harmonic_balance,
            contact_loss_episode: self.contact_loss_episode,
            inputs_pending: false,
            outputs: OnceCell::new(),
            steady_inputs: false,
        }
    }

    /// A step on the certified grid path, when it applies: the inputs the same functions of
    /// time as in the last step, no loss of contact going on, `tc + h` within the horizon of
    /// the cached closed form. Nothing can go wrong there but a state beyond its bound, and
    /// then everything is put back. `None`, with nothing done, otherwise.
    #[inline(always)]
    fn grid_step(&mut self, h: f64) -> Option<Result<(), String>> {
        if self.contact_loss_episode {
            return None;
        }
        let sim = self.sim.as_mut()?;
        if !sim.options().stop_at_contact_loss {
            return None;
        }
        let t0 = sim.state().time;
        // Nothing set since a step with constant inputs: the same constants (no new
        // trajectory to build and compare).
        debug_assert_eq!(
            self.steady_inputs,
            !self.inputs_pending && sim.state().inputs.is_constant()
        );
        let inputs = if self.steady_inputs {
            None
        } else {
            let inputs = self.settings.trajectory(t0);
            if !sim.state().inputs.same_function(&inputs) {
                return None;
            }
            Some(inputs)
        };
        let done = sim
            .try_grid_advance(t0 + h)?
            .map_err(|e| format!("the step is refused: {}", e.message));
        if done.is_ok() {
            if let Some(inputs) = inputs {
                // The same functions: this only moves their reference time.
                sim.set_inputs(inputs);
                self.inputs_pending = false;
                self.settings.inputs.clear_derivatives();
                self.update_steady_inputs();
            }
            // (Only when read: resetting an empty cell would still copy a whole one.)
            if self.outputs.get().is_some() {
                self.outputs = OnceCell::new();
            }
        }
        Some(done)
    }

    /// A step through events, searches and contact losses (`self` is a copy the caller
    /// drops when this fails).
    fn step_through(&mut self, h: f64, log: Log) -> Result<StepReport, String> {
        let action = self.settings.contact_loss_action();
        let discard = action == ContactLossAction::Discard;
        let quiet = action == ContactLossAction::Notice;
        let Some(sim) = self.sim.as_mut() else {
            return Err("the simulation is not initialized".into());
        };
        let t0 = sim.state().time;
        let t_end = t0 + h;
        sim.set_inputs(self.settings.trajectory(t0));
        self.inputs_pending = false;
        self.outputs = OnceCell::new();
        // Stop at a loss of contact unless one is already going on (and being tolerated).
        let mut opts = *sim.options();
        opts.stop_at_contact_loss = discard || !self.contact_loss_episode;
        sim.set_options(opts);
        let mut warned = false;
        let events_on = log.enabled(LogCategory::Events);
        let mut on_event = |e: &Event| {
            if events_on {
                log.log(LogCategory::Events, &describe(e));
            }
        };
        loop {
            match sim.advance_to(t_end, &mut on_event) {
                // `do_step` drops this copy of the model.
                Err(e) => return Err(e.message),
                Ok(Advance::Completed) => break,
                Ok(Advance::ContactLost { time }) if discard => {
                    self.settings.inputs.clear_derivatives();
                    self.update_steady_inputs();
                    log.log(
                        LogCategory::Warning,
                        &format!(
                            "t = {time:.15} s: a normal force turned negative, the bilateral contact \
                             model is invalid (contact_loss_action = 1: the step ends at this time)"
                        ),
                    );
                    return Ok(StepReport {
                        end: StepEnd::Terminate { time },
                        warning: true,
                    });
                }
                Ok(Advance::ContactLost { time }) => {
                    log.log(
                        if quiet {
                            LogCategory::Notice
                        } else {
                            LogCategory::Warning
                        },
                        &format!(
                            "t = {time:.15} s: contact lost (a normal force turned negative); the \
                             bilateral model is invalid while contact_lost = true (warned once per \
                             episode)"
                        ),
                    );
                    self.contact_loss_episode = true;
                    warned = !quiet;
                    let mut opts = *sim.options();
                    opts.stop_at_contact_loss = false;
                    sim.set_options(opts);
                }
            }
        }
        // The inputs keep this step's polynomials until the host sets new values, so the
        // outputs at tc + h are those of the trajectory just integrated.
        self.settings.inputs.clear_derivatives();
        // An episode ends when every normal force presses again (without one, the step
        // stopped at any loss of contact).
        if self.contact_loss_episode && !self.with_outputs(|o| o.contact_lost)? {
            self.contact_loss_episode = false;
        }
        self.update_steady_inputs();
        Ok(StepReport {
            end: StepEnd::Reached,
            warning: warned,
        })
    }
}

fn harmonic_balance(sim: &Simulator) -> Option<HarmonicBalance> {
    let p = sim.parameters();
    let e = sim.excitation();
    let w0 = p.natural_angular_frequency();
    let a = w0 * w0 / p.gravity * e.amplitude;
    HarmonicBalance::solve(p, sim.coefficients(), a, e.angular_frequency() / w0)
}

fn describe(e: &Event) -> String {
    let mode = |m: Mode| match m {
        Mode::Stick => "stick",
        Mode::Slide(crate::model::SlidingDirection::Up) => "slide up",
        Mode::Slide(crate::model::SlidingDirection::Down) => "slide down",
    };
    format!(
        "t = {:.15} s: {} -> {} ({:?}) at bolster_displacement = {:.9e} m",
        e.time,
        mode(e.from),
        mode(e.to),
        e.kind,
        e.bolster_displacement
    )
}

impl Model for FrictionWedge {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new(interface: Interface) -> Self {
        Self {
            interface,
            settings: Settings::default(),
            sim: None,
            harmonic_balance: None,
            contact_loss_episode: false,
            inputs_pending: false,
            outputs: OnceCell::new(),
            steady_inputs: false,
        }
    }

    fmi_core::variable_methods!();

    fn initialize(&mut self, experiment: &Experiment, log: Log) -> Result<(), String> {
        let mut sim = self.simulator()?;
        sim.start_at(experiment.start_time).map_err(|e| e.message)?;
        self.harmonic_balance = harmonic_balance(&sim);
        self.outputs = OnceCell::new();
        if sim.outputs().contact_lost {
            log.log(
                if self.settings.contact_loss_action() == ContactLossAction::Notice {
                    LogCategory::Notice
                } else {
                    LogCategory::Warning
                },
                "contact lost at the start: a normal force is negative, the bilateral model is invalid",
            );
            self.contact_loss_episode = true;
        }
        self.sim = Some(sim);
        self.update_steady_inputs();
        Ok(())
    }

    fn time(&self) -> f64 {
        self.sim.as_ref().map_or(0.0, |s| s.state().time)
    }

    fn check_outputs(&self) -> Result<(), String> {
        // Every output is finite while the state is bounded (`SolverState::check_bounded`).
        match &self.sim {
            Some(sim) => sim.state().check_bounded().map_err(|e| e.message),
            None => Ok(()),
        }
    }

    fn update_discrete_states(&mut self, log: Log) -> Result<DiscreteUpdate, String> {
        self.me_update(log)
    }

    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String> {
        self.exact_partial(unknown, known)
    }

    fn save(&self) -> Vec<u8> {
        let saved = SavedModel {
            interface: self.interface,
            settings: self.settings,
            state: self.sim.as_ref().map(|s| *s.state()),
            contact_loss_episode: self.contact_loss_episode,
            inputs_pending: self.inputs_pending,
        };
        save_model_state(MODEL_STATE_VERSION, &saved)
    }

    fn restore(bytes: &[u8]) -> Result<Self, String> {
        let saved: SavedModel = restore_model_state(MODEL_STATE_VERSION, bytes)?;
        let mut m = Self::new(saved.interface);
        m.settings = saved.settings;
        m.contact_loss_episode = saved.contact_loss_episode;
        if let Some(state) = saved.state {
            m.inputs_pending = saved.inputs_pending;
            let mut sim = m.simulator()?;
            sim.set_state(state).map_err(|e| e.message)?;
            m.harmonic_balance = harmonic_balance(&sim);
            m.sim = Some(sim);
            m.update_steady_inputs();
        }
        Ok(m)
    }
}

impl CoSimulation for FrictionWedge {
    fn do_step(&mut self, h: f64, stop: StepStop, log: Log) -> Result<StepReport, String> {
        if stop != StepStop::AtTarget {
            return Err("returning early at events is not provided".into());
        }
        if let Some(done) = self.grid_step(h) {
            return done.map(|()| StepReport::REACHED);
        }
        // Off the grid path a step may fail anywhere: it runs on a copy that replaces the
        // model only when it succeeds.
        fmi_core::transactional_step(self, |next| next.step_through(h, log))
    }

    fmi_core::input_derivative_method!();

    fn output_derivative(&self, r: u32, order: i32) -> Result<f64, String> {
        let sim = self.settled().ok_or("the simulation is not initialized")?;
        let sim = sim.as_ref();
        let o = &sim.outputs();
        let k = order as usize;
        let p = sim.parameters();
        let gam = p.wedge_displacement_ratio();
        let bolster = sim.bolster_jet();
        let exc = sim.excitation_jets();
        let exact = match r {
            vr::bolster_displacement => Some(bolster[k]),
            vr::bolster_velocity => Some(bolster[k + 1]),
            vr::wedge_vertical_displacement => Some(gam * bolster[k]),
            vr::wedge_horizontal_displacement => Some(p.side_frame_angle.tan() * gam * bolster[k]),
            vr::excitation_displacement => Some(exc[0][k]),
            vr::excitation_velocity => Some(exc[1][k]),
            vr::excitation_acceleration => Some(exc[2][k]),
            vr::friction_energy if order == 1 => {
                Some(o.forces.friction_power(p, o.bolster_velocity))
            }
            vr::bolster_acceleration if order == 1 => Some(bolster[3]),
            vr::bolster_absolute_displacement => Some(bolster[k] + exc[0][k]),
            vr::bolster_absolute_velocity => Some(bolster[k + 1] + exc[1][k]),
            vr::bolster_absolute_acceleration if order == 1 => Some(bolster[3] + exc[2][1]),
            _ => None,
        };
        if let Some(x) = exact {
            return Ok(x);
        }
        // One-sided differences along the exact future trajectory (inputs extrapolated with
        // the polynomials of the last step): second-order accurate.
        let is_real_output = INFO.variable(r).is_some_and(|v| {
            v.causality == Causality::Output && v.kind.base() == BaseType::Float64
        });
        if !is_real_output {
            return Err(format!("value reference {r} is not a Float64 output"));
        }
        let base = self.read_float64(r)?;
        let t = sim.state().time;
        // Step balancing truncation ((ω dt)² ~ 1e-10 / 1e-6) against rounding.
        let fastest = limits::fastest_angular_frequency(
            sim.coefficients(),
            sim.excitation().angular_frequency(),
        );
        let dt = if order == 1 { 1e-5 } else { 1e-3 } / fastest;
        let at = |k: f64| -> Result<f64, String> {
            let mut c = sim.clone();
            let mut opts = *c.options();
            opts.stop_at_contact_loss = false;
            c.set_options(opts);
            c.advance_to(t + k * dt, &mut |_| {})
                .map_err(|e| e.message)?;
            self.probe(c).read_float64(r)
        };
        let (f1, f2) = (at(1.0)?, at(2.0)?);
        Ok(match order {
            1 => (-3.0 * base + 4.0 * f1 - f2) / (2.0 * dt),
            _ => {
                let f3 = at(3.0)?;
                (2.0 * base - 5.0 * f1 + 4.0 * f2 - f3) / (dt * dt)
            }
        })
    }
}
