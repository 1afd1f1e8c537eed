//! What the host sets on a FrictionWedge (parameters, choices, inputs) and what the
//! simulator makes of it.

use serde::{Deserialize, Serialize};

use super::variables::{var, ContactLossAction};
use crate::model::Parameters;
use crate::solver::{
    Excitation, ExcitationSource, InputTrajectory, Method, Signal, SolverOptions, StickRule,
};
use fmi_core::variables::{Code, RealInput};

/// Parameters, choices and inputs: everything the host sets.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) struct Settings {
    pub(super) params: Parameters,
    pub(super) excitation: Excitation,
    pub(super) initial_displacement: f64,
    pub(super) initial_velocity: f64,
    pub(super) excitation_source: Code<ExcitationSource>,
    pub(super) solver_method: Code<Method>,
    pub(super) stick_rule: Code<StickRule>,
    pub(super) contact_loss_action: Code<ContactLossAction>,
    /// bolster_static_load [N], + down.
    pub(super) static_load: f64,
    pub(super) inputs: Inputs,
}

/// The inputs, each with the derivatives set for the coming step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub(super) struct Inputs {
    pub(super) side_frame_displacement: RealInput,
    pub(super) side_frame_velocity: RealInput,
    pub(super) side_frame_acceleration: RealInput,
    pub(super) bolster_external_force: RealInput,
}

impl Inputs {
    /// Forgets the derivatives after a step: the inputs keep their values until set again.
    pub(super) fn clear_derivatives(&mut self) {
        for input in [
            &mut self.side_frame_displacement,
            &mut self.side_frame_velocity,
            &mut self.side_frame_acceleration,
            &mut self.bolster_external_force,
        ] {
            input.derivatives = [0.0; 3];
        }
    }
}

impl Default for Settings {
    /// The start values.
    fn default() -> Self {
        Self {
            params: Parameters::default(),
            excitation: Excitation::default(),
            initial_displacement: 0.0,
            initial_velocity: 0.0,
            excitation_source: Code::of(ExcitationSource::InternalHarmonic),
            solver_method: Code::of(Method::Exact),
            stick_rule: Code::of(StickRule::Band),
            contact_loss_action: Code::of(ContactLossAction::Warn),
            static_load: 0.0,
            inputs: Inputs::default(),
        }
    }
}

impl Settings {
    /// The solver options, or the message refusing a code.
    pub(super) fn options(&self) -> Result<SolverOptions, String> {
        let method = self.solver_method.decode(var::solver_method.name)?;
        let stick_rule = self.stick_rule.decode(var::stick_rule.name)?;
        self.contact_loss_action
            .decode(var::contact_loss_action.name)?;
        Ok(SolverOptions {
            method,
            stick_rule,
            track_statistics: true,
            stop_at_contact_loss: true,
        })
    }

    /// The excitation with its source, or the message refusing the source's code.
    pub(super) fn excitation(&self) -> Result<Excitation, String> {
        Ok(Excitation {
            source: self.excitation_source.decode(var::excitation_source.name)?,
            ..self.excitation
        })
    }

    /// The reaction to a loss of contact (checked at initialization: a code that is not one
    /// acts as the default until then).
    pub(super) fn contact_loss_action(&self) -> ContactLossAction {
        self.contact_loss_action
            .get()
            .unwrap_or(ContactLossAction::Warn)
    }

    /// The inputs as polynomials about `t` (value + derivatives set for the coming step).
    pub(super) fn trajectory(&self, t: f64) -> InputTrajectory {
        let sig = |input: &RealInput, offset: f64| {
            let [d1, d2, d3] = input.derivatives;
            Signal {
                poly: [input.value - offset, d1, 0.5 * d2, d3 / 6.0],
                ..Signal::default()
            }
        };
        let i = &self.inputs;
        InputTrajectory {
            reference_time: t,
            side_frame_displacement: sig(&i.side_frame_displacement, 0.0),
            side_frame_velocity: sig(&i.side_frame_velocity, 0.0),
            side_frame_acceleration: sig(&i.side_frame_acceleration, 0.0),
            // The force input is taken relative to the static load (+ down).
            bolster_external_force: sig(&i.bolster_external_force, self.static_load),
        }
    }
}
