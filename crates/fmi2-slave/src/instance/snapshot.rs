//! The FMU state of an instance: its snapshot (interface, machine state, experiment, status
//! and the model's own state) as a portable blob, and the checked restore.

use super::*;

/// What a saved FMU state holds besides the model.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Snapshot {
    interface: Interface,
    machine: MachineState,
    start_time: f64,
    stop_time: Option<f64>,
    terminated: bool,
    last_successful_time: f64,
    model: Vec<u8>,
}

/// What restoring a blob gives: model, interface, machine state, start and stop time,
/// terminated flag, last successful time.
pub(super) type Restored<M> = (M, Interface, MachineState, f64, Option<f64>, bool, f64);

impl<M: Fmi2Model> Instance<M> {
    /// Serializes the complete instance state.
    pub fn snapshot(&self) -> Vec<u8> {
        let snap = Snapshot {
            interface: self.interface,
            machine: self.state,
            start_time: self.experiment.start_time,
            stop_time: self.experiment.stop_time,
            terminated: self.terminated,
            last_successful_time: self.last_successful_time,
            model: self.model.save(),
        };
        state_blob::encode(M::info().model_identifier, STATE_FORMAT_VERSION, &snap)
    }

    /// Checks a blob and returns what restoring it would give, without touching `self`.
    pub fn check_blob(blob: &[u8]) -> Result<Restored<M>, String> {
        let snap: Snapshot =
            state_blob::decode(M::info().model_identifier, STATE_FORMAT_VERSION, blob)?;
        if matches!(snap.machine, MachineState::Fatal) {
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
        Ok((
            model,
            snap.interface,
            snap.machine,
            snap.start_time,
            snap.stop_time,
            snap.terminated,
            snap.last_successful_time,
        ))
    }

    /// Restores a blob (checked first: a bad blob leaves the instance as it was).
    pub fn restore(&mut self, function: &str, blob: &[u8]) -> Status {
        match Self::check_blob(blob) {
            Ok((_, interface, ..)) if interface != self.interface => self.error(
                function,
                &format!(
                    "the FMU state is one of a {} instance, this instance is {}",
                    interface_name(interface),
                    interface_name(self.interface)
                ),
            ),
            Ok((model, _, machine, start, stop, terminated, last)) => {
                self.model = model;
                self.state = machine;
                self.experiment.start_time = start;
                self.experiment.stop_time = stop;
                self.terminated = terminated;
                self.last_successful_time = last;
                Status::Ok
            }
            Err(e) => self.error(function, &e),
        }
    }
}
