//! The bodies of the 44 `extern "C"` functions of FMI 2.0, generic over the
//! model (`fmi2_link::fmi2_functions!` lists them, `export_fmi2!` exports each under its
//! name for one model). Each one checks its pointers, looks the instance up among the live
//! ones (a freed or foreign pointer is refused, not dereferenced) and runs inside
//! `catch_unwind`: a panic becomes fmi2Fatal plus a log message.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::collections::BTreeSet;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use crate::abi::*;

use crate::instance::{EventInfo, Instance, Status};
use crate::logging::Logger;
use crate::Fmi2Model;
use fmi_core::variables::{BaseType, ModelInfo};
use fmi_core::Interface;
use fmi_core::LogCategory;

/// Addresses of the live instances of this process.
pub(super) static LIVE: Mutex<BTreeSet<usize>> = Mutex::new(BTreeSet::new());

/// The address last found live (0: none), written only under the `LIVE` lock and cleared
/// there when that instance is freed: while it holds an address, that instance is live. Most
/// calls come one instance at a time and skip the lock.
pub(super) static LAST_LIVE: AtomicUsize = AtomicUsize::new(0);

#[inline]
pub(super) fn is_live(c: fmi2Component) -> bool {
    let address = c as usize;
    address != 0 && (LAST_LIVE.load(Ordering::Acquire) == address || is_live_locked(address))
}

#[inline(never)]
pub(super) fn is_live_locked(address: usize) -> bool {
    let Ok(set) = LIVE.lock() else {
        return false;
    };
    let live = set.contains(&address);
    if live {
        LAST_LIVE.store(address, Ordering::Release);
    }
    live
}

/// The GUID of a model, computed once per library (it hashes the whole XML). Kept off the
/// heap: the library may be unloaded, and a static is never dropped.
pub(super) fn guid_of(m: &'static ModelInfo) -> String {
    /// The model's address and its GUID (38 ASCII characters).
    static KNOWN: Mutex<Option<(usize, [u8; 38])>> = Mutex::new(None);
    let key = m as *const ModelInfo as usize;
    let mut known = KNOWN.lock().ok();
    if let Some(Some((k, g))) = known.as_deref() {
        if *k == key {
            return String::from_utf8_lossy(g).into_owned();
        }
    }
    let g = crate::model_description::guid(m);
    if let (Some(slot), Ok(bytes)) = (known.as_deref_mut(), <[u8; 38]>::try_from(g.as_bytes())) {
        *slot = Some((key, bytes));
    }
    g
}

pub(super) fn code(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status_fmi2OK,
        Status::Warning => fmi2Status_fmi2Warning,
        Status::Discard => fmi2Status_fmi2Discard,
        Status::Error => fmi2Status_fmi2Error,
        Status::Fatal => fmi2Status_fmi2Fatal,
    }
}

pub(super) fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Runs `body` on the live instance `c`, turning a panic into fmi2Fatal.
pub(super) unsafe fn with<M: Fmi2Model>(
    c: fmi2Component,
    function: &str,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi2Status {
    if !is_live(c) {
        return fmi2Status_fmi2Error;
    }
    // SAFETY: `c` was created by fmi2Instantiate and not freed (checked above).
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(s) => code(s),
        Err(p) => {
            inst.state = crate::instance::MachineState::Fatal;
            let msg = panic_message(&*p);
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.logger.log(
                    LogCategory::Error,
                    &format!(
                        "{function}: internal error (panic): {msg}; the instance is now Fatal"
                    ),
                )
            }));
            fmi2Status_fmi2Fatal
        }
    }
}

/// A slice from a C array; `None` when the pointer is null but n > 0.
pub(super) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the host guarantees `n` valid elements at `p`.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

pub(super) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the host guarantees `n` writable elements at `p`.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

pub(super) const TYPES_PLATFORM: &[u8] = b"default\0";
pub(super) const VERSION: &[u8] = b"2.0\0";

mod fmu_state;
mod lifecycle;
mod model_exchange;
mod step;
mod values;

pub use fmu_state::*;
pub use lifecycle::*;
pub use model_exchange::*;
pub use step::*;
pub use values::*;
