//! The host's own queries (not counted as fuzz calls): log drains, snapshots (serialized FMU
//! states), the finiteness of the outputs, the contact-loss action, lastSuccessfulTime.

use std::ffi::{c_char, c_int};
use std::ptr::null_mut;

use super::super::ffi::{self, status_name, Caus, FmuState, LogData, Ty, OK, WARNING};
use super::super::model::Machine;
use super::{guarded, log_summary, Exec};

impl<'a> Exec<'a> {
    pub(super) fn drain(&self, k: usize) -> LogData {
        self.insts[k].rec.drain()
    }

    /// fmi2GetFMUstate + fmi2SerializeFMUstate + fmi2FreeFMUstate.
    pub(super) fn snapshot(&self, k: usize) -> Option<Vec<u8>> {
        let i = &self.insts[k];
        let f = &self.fmus[i.lib].f;
        let mut s: FmuState = null_mut();
        // SAFETY: a live instance; every pointer below points to a host variable or buffer of
        // the size passed.
        let bytes = guarded(self.index, || unsafe {
            if (f.GetFMUstate)(i.ptr, &mut s) != OK {
                None
            } else {
                let mut n = 0usize;
                let mut out = None;
                if (f.SerializedFMUstateSize)(i.ptr, s, &mut n) == OK {
                    let mut buf = vec![0u8; n];
                    if (f.SerializeFMUstate)(i.ptr, s, buf.as_mut_ptr() as *mut c_char, n) == OK {
                        out = Some(buf);
                    }
                }
                (f.FreeFMUstate)(i.ptr, &mut s);
                out
            }
        });
        let _ = self.drain(k);
        bytes
    }

    /// Snapshots of the live, non-Fatal instances of library `l`.
    pub(super) fn snapshots(&self, l: usize) -> Vec<(usize, Vec<u8>)> {
        self.live(l)
            .into_iter()
            .filter(|&k| self.insts[k].info.machine != Machine::Fatal)
            .filter_map(|k| self.snapshot(k).map(|s| (k, s)))
            .collect()
    }

    pub(super) fn serialized_size(&self, k: usize, s: FmuState) -> Option<usize> {
        let i = &self.insts[k];
        let mut n = 0usize;
        // SAFETY: live instance, host variable.
        let st = guarded(self.index, || unsafe {
            (self.fmus[i.lib].f.SerializedFMUstateSize)(i.ptr, s, &mut n)
        });
        let _ = self.drain(k);
        (st == OK).then_some(n)
    }

    /// Every Real output finite (after a successful step or initialization).
    pub(super) fn outputs_finite(&self, k: usize) -> Result<(), String> {
        let i = &self.insts[k];
        let fmu = self.fmus[i.lib];
        let outs = fmu.select(Caus::Output, Ty::Real);
        if outs.is_empty() {
            return Ok(());
        }
        let vrs: Vec<u32> = outs.iter().map(|v| v.vr).collect();
        let mut vals = vec![f64::NAN; vrs.len()];
        // SAFETY: live instance, arrays of vrs.len() elements.
        let st = guarded(self.index, || unsafe {
            (fmu.f.GetReal)(i.ptr, vrs.as_ptr(), vrs.len(), vals.as_mut_ptr())
        });
        let logs = self.drain(k);
        if st != OK && st != WARNING {
            return Err(format!(
                "fmi2GetReal of the Real outputs returned {}{}",
                status_name(st),
                log_summary(&logs)
            ));
        }
        let bad: Vec<String> = outs
            .iter()
            .zip(&vals)
            .filter(|(_, x)| !x.is_finite())
            .map(|(v, x)| format!("{} = {x}", v.name))
            .collect();
        if bad.is_empty() {
            Ok(())
        } else {
            Err(format!("non-finite outputs: {}", bad.join(", ")))
        }
    }

    /// The instance's Integer `contact_loss_action` is 1 (fmi2Discard at a contact loss).
    pub(super) fn discards_at_contact_loss(&self, k: usize) -> bool {
        let i = &self.insts[k];
        let fmu = self.fmus[i.lib];
        let Some(v) = fmu
            .var("contact_loss_action")
            .filter(|v| v.ty == Ty::Integer)
        else {
            return false;
        };
        let mut x: c_int = 0;
        // SAFETY: live instance, one-element arrays.
        let st = guarded(self.index, || unsafe {
            (fmu.f.GetInteger)(i.ptr, &v.vr, 1, &mut x)
        });
        let _ = self.drain(k);
        st == OK && x == 1
    }

    pub(super) fn last_successful_time(&self, k: usize) -> Option<f64> {
        let i = &self.insts[k];
        let mut t = f64::NAN;
        // SAFETY: live instance, host variable.
        let st = guarded(self.index, || unsafe {
            (self.fmus[i.lib].f.GetRealStatus)(i.ptr, ffi::LAST_SUCCESSFUL_TIME, &mut t)
        });
        let _ = self.drain(k);
        (st == OK).then_some(t)
    }
}
