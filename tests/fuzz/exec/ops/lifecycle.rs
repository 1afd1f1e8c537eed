//! The lifecycle calls: fmi2SetDebugLogging, fmi2SetupExperiment,
//! fmi2Enter/ExitInitializationMode, fmi2Terminate, fmi2Reset, fmi2CancelStep.

use std::ffi::{c_char, c_int, CString};
use std::ptr::null;

use super::{Made, Op};
use crate::fuzz::calls::{Call, Cats, Stop};
use crate::fuzz::exec::{real_text, timed, Exec, Update};
use crate::fuzz::model::Machine;

impl<'a> Exec<'a> {
    /// fmi2SetDebugLogging, fmi2SetupExperiment, fmi2Enter/ExitInitializationMode, fmi2Terminate, fmi2Reset, fmi2CancelStep.
    pub(super) fn lifecycle(&self, c: &Call, op: &mut Op<'a>) -> Made {
        let (fmu, ptr, index) = (op.fmu, op.ptr, op.index);
        let f = &fmu.f;
        let mut refuse = |why: String| op.refuse(why);
        let mut update = Update::None;
        let args;
        let function: &'static str;
        let (status, dt);
        match c {
            Call::SetDebugLogging { on, cats, .. } => {
                function = "fmi2SetDebugLogging";
                let owned: Vec<CString> = match cats {
                    Cats::Names(v) => v
                        .iter()
                        .map(|s| CString::new(*s).unwrap_or_default())
                        .collect(),
                    _ => vec![],
                };
                let mut ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
                let (array, n) = match cats {
                    Cats::Names(v) => {
                        for name in v {
                            if !fmu.log_categories.iter().any(|c| c == name) {
                                refuse(format!("{name:?} is no log category of the FMU"));
                            }
                        }
                        update = Update::Logging {
                            on: *on,
                            cats: v.clone(),
                        };
                        (if v.is_empty() { null() } else { ptrs.as_ptr() }, v.len())
                    }
                    Cats::NullArray => {
                        refuse("categories is NULL with nCategories = 2".into());
                        (null(), 2)
                    }
                    Cats::NullElement => {
                        ptrs = vec![c"logAll".as_ptr(), null()];
                        refuse("a category is NULL".into());
                        (ptrs.as_ptr(), 2)
                    }
                };
                args = format!("loggingOn={on}, {cats:?}");
                // SAFETY: `array` is NULL or holds `n` pointers (NUL-terminated strings or NULL).
                (status, dt) = timed(index, || unsafe {
                    (f.SetDebugLogging)(ptr, c_int::from(*on), n, array)
                });
            }
            Call::SetupExperiment {
                tolerance,
                start,
                stop,
                ..
            } => {
                function = "fmi2SetupExperiment";
                let (defined, stop_time) = match *stop {
                    Stop::Undefined(x) => (false, x),
                    Stop::Rel(d) => (true, start + d),
                    Stop::Abs(x) => (true, x),
                };
                if !start.is_finite() {
                    refuse("startTime is not finite".into());
                }
                if defined && !(stop_time.is_finite() && stop_time >= *start) {
                    refuse("stopTime is not finite or < startTime".into());
                }
                update = Update::Setup {
                    start: *start,
                    stop: defined.then_some(stop_time),
                };
                args = format!(
                    "tolerance={}, startTime={}, stopTime={}{}",
                    tolerance.map_or("undefined".into(), real_text),
                    real_text(*start),
                    real_text(stop_time),
                    if defined { "" } else { " (undefined)" }
                );
                let (td, tv) = (c_int::from(tolerance.is_some()), tolerance.unwrap_or(0.0));
                // SAFETY: scalar arguments only.
                (status, dt) = timed(index, || unsafe {
                    (f.SetupExperiment)(ptr, td, tv, *start, c_int::from(defined), stop_time)
                });
            }
            Call::EnterInitializationMode { .. }
            | Call::ExitInitializationMode { .. }
            | Call::Terminate { .. }
            | Call::Reset { .. }
            | Call::CancelStep { .. } => {
                let fp;
                (function, fp, update) = match c {
                    Call::EnterInitializationMode { .. } => (
                        "fmi2EnterInitializationMode",
                        f.EnterInitializationMode,
                        Update::Machine(Machine::InitializationMode),
                    ),
                    Call::ExitInitializationMode { .. } => (
                        "fmi2ExitInitializationMode",
                        f.ExitInitializationMode,
                        Update::Exit,
                    ),
                    Call::Terminate { .. } => (
                        "fmi2Terminate",
                        f.Terminate,
                        Update::Machine(Machine::Terminated),
                    ),
                    Call::Reset { .. } => ("fmi2Reset", f.Reset, Update::Reset),
                    _ => ("fmi2CancelStep", f.CancelStep, Update::None),
                };
                args = String::new();
                // SAFETY: the component argument only.
                (status, dt) = timed(index, || unsafe { fp(ptr) });
            }
            _ => unreachable!("not a lifecycle call"),
        }
        Made {
            function,
            args,
            status,
            dt,
            update,
        }
    }
}
