//! The bodies of the 75 `extern "C"` functions of FMI 3.0, generic over the model
//! ([`fmi3_functions!`](crate::fmi3_functions!) lists them, `export_fmi3!` exports each under
//! its name for one model). Each one checks its pointers, looks the instance up among the
//! live ones (a freed or foreign pointer is refused, not dereferenced) and runs inside
//! `catch_unwind`: a panic becomes fmi3Fatal plus a log message.
// The signatures are the standard's: several take more than seven arguments.
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::collections::BTreeSet;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

use crate::abi::*;
use crate::instance::{Instance, MachineState, Status};
use crate::Fmi3Model;
use fmi_core::variables::ModelInfo;
use fmi_core::LogCategory;

/// Addresses of the live instances of this process.
static LIVE: Mutex<BTreeSet<usize>> = Mutex::new(BTreeSet::new());

fn is_live(c: fmi3Instance) -> bool {
    let address = c as usize;
    address != 0 && LIVE.lock().is_ok_and(|set| set.contains(&address))
}

/// The instantiation token of a model, computed once per library (it hashes the whole FMI
/// 2.0 XML). Kept off the heap: the library may be unloaded, and a static is never dropped.
fn token_of(m: &'static ModelInfo) -> String {
    /// The model's address and its token (38 ASCII characters).
    static KNOWN: Mutex<Option<(usize, [u8; 38])>> = Mutex::new(None);
    let key = m as *const ModelInfo as usize;
    let mut known = KNOWN.lock().ok();
    if let Some(Some((k, g))) = known.as_deref() {
        if *k == key {
            return String::from_utf8_lossy(g).into_owned();
        }
    }
    let g = crate::model_description::instantiation_token(m);
    if let (Some(slot), Ok(bytes)) = (known.as_deref_mut(), <[u8; 38]>::try_from(g.as_bytes())) {
        *slot = Some((key, bytes));
    }
    g
}

fn code(s: Status) -> fmi3Status {
    match s {
        Status::Ok => fmi3Status_fmi3OK,
        Status::Warning => fmi3Status_fmi3Warning,
        Status::Discard => fmi3Status_fmi3Discard,
        Status::Error => fmi3Status_fmi3Error,
        Status::Fatal => fmi3Status_fmi3Fatal,
    }
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Runs `body` on the live instance `c`, turning a panic into fmi3Fatal.
unsafe fn with<M: Fmi3Model>(
    c: fmi3Instance,
    function: &str,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi3Status {
    if !is_live(c) {
        return fmi3Status_fmi3Error;
    }
    // SAFETY: `c` was created by fmi3InstantiateCoSimulation and not freed (checked above).
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(s) => code(s),
        Err(p) => {
            inst.state = MachineState::Fatal;
            let msg = panic_message(&*p);
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.logger.log(
                    LogCategory::Error,
                    &format!(
                        "{function}: internal error (panic): {msg}; the instance is now Fatal"
                    ),
                )
            }));
            fmi3Status_fmi3Fatal
        }
    }
}

/// A slice from a C array; `None` when the pointer is null but n > 0.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the host guarantees `n` valid elements at `p`.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the host guarantees `n` writable elements at `p`.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A host string, `None` for NULL.
unsafe fn string(p: fmi3String) -> Option<String> {
    if p.is_null() {
        return None;
    }
    // SAFETY: a NUL-terminated string from the host.
    Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

const VERSION: &[u8] = b"3.0\0";

mod fmu_state;
mod instantiate;
mod lifecycle;
mod model_exchange;
mod refused;
mod step;
mod values;

pub use fmu_state::*;
pub use instantiate::*;
pub use lifecycle::*;
pub use model_exchange::*;
pub use refused::*;
pub use step::*;
pub use values::*;
