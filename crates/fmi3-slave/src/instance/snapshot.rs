//! The FMU state of an instance: machine state, experiment, flags and the model's own state
//! as a portable blob (the `fmi_core` state blob, under an identifier and format version of
//! this front end, so an FMI 2.0 state is refused), and the checked restore.

use serde::{Deserialize, Serialize};

use fmi_core::state_blob;

use super::*;

/// Format version of the serialized instance state of this front end.
pub const STATE_FORMAT_VERSION: u16 = 3;

/// What a saved FMU state holds besides the model.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Snapshot {
    interface: Interface,
    machine: MachineState,
    start_time: f64,
    stop_time: Option<f64>,
    tolerance: Option<f64>,
    model: Vec<u8>,
}

/// The blob's identifier: the model's, marked as an FMI 3.0 state.
fn identifier<M: Fmi3Model>() -> String {
    format!("{} (FMI 3.0)", M::info().model_identifier)
}

impl<M: Fmi3Model> Instance<M> {
    /// Serializes the complete instance state.
    pub fn snapshot(&self) -> Vec<u8> {
        let snap = Snapshot {
            interface: self.interface,
            machine: self.state,
            start_time: self.experiment.start_time,
            stop_time: self.experiment.stop_time,
            tolerance: self.experiment.tolerance,
            model: self.model.save(),
        };
        state_blob::encode(&identifier::<M>(), STATE_FORMAT_VERSION, &snap)
    }

    /// Checks a blob and returns what restoring it would give, without touching `self`.
    fn check_snapshot(blob: &[u8]) -> Result<(M, Snapshot), String> {
        let snap: Snapshot = state_blob::decode(&identifier::<M>(), STATE_FORMAT_VERSION, blob)?;
        if snap.machine == MachineState::Fatal {
            return Err("the saved state is Fatal".into());
        }
        let model = M::restore(&snap.model)?;
        let initialized = !matches!(
            snap.machine,
            MachineState::Instantiated | MachineState::InitializationMode
        );
        if initialized {
            model.check_outputs()?;
        }
        Ok((model, snap))
    }

    /// Checks a blob (fmi3DeserializeFMUState).
    pub fn check_blob(blob: &[u8]) -> Result<(), String> {
        Self::check_snapshot(blob).map(|_| ())
    }

    /// Restores a blob (checked first: a bad blob leaves the instance as it was).
    pub fn restore(&mut self, function: &str, blob: &[u8]) -> Status {
        match Self::check_snapshot(blob) {
            Ok((_, snap)) if snap.interface != self.interface => self.error(
                function,
                &format!(
                    "the FMU state is one of a {} instance, this instance is {}",
                    interface_name(snap.interface),
                    interface_name(self.interface)
                ),
            ),
            Ok((model, snap)) => {
                self.model = model;
                self.state = snap.machine;
                self.experiment = Experiment {
                    start_time: snap.start_time,
                    stop_time: snap.stop_time,
                    tolerance: snap.tolerance,
                };
                Status::Ok
            }
            Err(e) => self.error(function, &e),
        }
    }
}
