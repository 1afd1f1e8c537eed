//! The bodies of the 34 `extern "C"` functions of FMI 2.0 Co-Simulation, generic over the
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

use fmi_sys::fmi2::*;

use super::instance::{Instance, SavedState, Status};
use super::logging::{LogCategory, Logger};
use super::variables::{BaseType, ModelInfo};
use super::SlaveModel;

/// Addresses of the live instances of this process.
static LIVE: Mutex<BTreeSet<usize>> = Mutex::new(BTreeSet::new());

/// The address last found live (0: none), written only under the `LIVE` lock and cleared
/// there when that instance is freed: while it holds an address, that instance is live. Most
/// calls come one instance at a time and skip the lock.
static LAST_LIVE: AtomicUsize = AtomicUsize::new(0);

#[inline]
fn is_live(c: fmi2Component) -> bool {
    let address = c as usize;
    address != 0 && (LAST_LIVE.load(Ordering::Acquire) == address || is_live_locked(address))
}

#[inline(never)]
fn is_live_locked(address: usize) -> bool {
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
fn guid_of(m: &'static ModelInfo) -> String {
    /// The model's address and its GUID (38 ASCII characters).
    static KNOWN: Mutex<Option<(usize, [u8; 38])>> = Mutex::new(None);
    let key = m as *const ModelInfo as usize;
    let mut known = KNOWN.lock().ok();
    if let Some(Some((k, g))) = known.as_deref() {
        if *k == key {
            return String::from_utf8_lossy(g).into_owned();
        }
    }
    let g = super::model_description::guid(m);
    if let (Some(slot), Ok(bytes)) = (known.as_deref_mut(), <[u8; 38]>::try_from(g.as_bytes())) {
        *slot = Some((key, bytes));
    }
    g
}

fn code(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status_fmi2OK,
        Status::Warning => fmi2Status_fmi2Warning,
        Status::Discard => fmi2Status_fmi2Discard,
        Status::Error => fmi2Status_fmi2Error,
        Status::Fatal => fmi2Status_fmi2Fatal,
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

/// Runs `body` on the live instance `c`, turning a panic into fmi2Fatal.
unsafe fn with<M: SlaveModel>(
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
            inst.state = super::instance::MachineState::Fatal;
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

const TYPES_PLATFORM: &[u8] = b"default\0";
const VERSION: &[u8] = b"2.0\0";

pub unsafe fn fmi2GetTypesPlatform<M: SlaveModel>() -> *const c_char {
    TYPES_PLATFORM.as_ptr() as *const c_char
}

pub unsafe fn fmi2GetVersion<M: SlaveModel>() -> *const c_char {
    VERSION.as_ptr() as *const c_char
}

pub unsafe fn fmi2Instantiate<M: SlaveModel>(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    _fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        // Like the Reference FMUs: no instance without the callbacks and their logger (there
        // would be no way to tell the host why a later call fails).
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: the host passes a valid callback struct (checked non-null above).
        let f = unsafe { &*functions };
        let (logger_fn, env) = (f.logger, f.componentEnvironment);
        if logger_fn.is_none() {
            return std::ptr::null_mut();
        }
        let name = if instanceName.is_null() {
            None
        } else {
            // SAFETY: NUL-terminated string from the host.
            Some(unsafe { CStr::from_ptr(instanceName) }.to_owned())
        };
        let logger = Logger::new(
            logger_fn,
            env,
            name.clone().unwrap_or_else(|| CString::from(c"?")),
            loggingOn != 0,
        );
        let fail = |msg: &str| {
            logger.log(LogCategory::Error, &format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        if name.as_ref().is_none_or(|n| n.is_empty()) {
            return fail("instanceName must be a non-empty string");
        }
        if fmuType != fmi2Type_fmi2CoSimulation {
            return fail("this FMU supports Co-Simulation only (fmuType must be fmi2CoSimulation)");
        }
        let guid = guid_of(M::info());
        let given = if fmuGUID.is_null() {
            String::new()
        } else {
            // SAFETY: NUL-terminated string from the host.
            unsafe { CStr::from_ptr(fmuGUID) }
                .to_string_lossy()
                .into_owned()
        };
        if given != guid {
            return fail(&format!(
                "GUID '{given}' does not match this FMU's '{guid}' (modelDescription.xml and binary differ)"
            ));
        }
        let inst = Box::into_raw(Box::new(Instance::<M>::new(logger)));
        match LIVE.lock() {
            Ok(mut s) => {
                s.insert(inst as usize);
                inst as fmi2Component
            }
            Err(_) => {
                // SAFETY: just created above, never shared.
                drop(unsafe { Box::from_raw(inst) });
                std::ptr::null_mut()
            }
        }
    }));
    r.unwrap_or(std::ptr::null_mut())
}

pub unsafe fn fmi2FreeInstance<M: SlaveModel>(c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let removed = LIVE
            .lock()
            .map(|mut s| {
                let removed = s.remove(&(c as usize));
                // Still under the lock: no other call can see the address as live any more.
                let _ =
                    LAST_LIVE.compare_exchange(c as usize, 0, Ordering::AcqRel, Ordering::Relaxed);
                if s.is_empty() {
                    // Free the emptied tree's node: the library may be unloaded next, and a
                    // static is never dropped.
                    *s = BTreeSet::new();
                }
                removed
            })
            .unwrap_or(false);
        if removed {
            // SAFETY: created by fmi2Instantiate, removed from the live set exactly once.
            let inst = unsafe { Box::from_raw(c as *mut Instance<M>) };
            for p in &inst.saved_states {
                // SAFETY: states handed out by this instance and not yet freed.
                drop(unsafe { Box::from_raw(*p as *mut SavedState) });
            }
        }
    }));
}

pub unsafe fn fmi2SetDebugLogging<M: SlaveModel>(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetDebugLogging", |i| {
            let Some(cats) = slice(categories, nCategories) else {
                return i.error("fmi2SetDebugLogging", "categories is NULL");
            };
            let mut names = Vec::with_capacity(cats.len());
            for p in cats {
                if p.is_null() {
                    return i.error("fmi2SetDebugLogging", "a category is NULL");
                }
                // SAFETY: NUL-terminated strings from the host.
                names.push(CStr::from_ptr(*p).to_string_lossy().into_owned());
            }
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            i.set_debug_logging(loggingOn != 0, &refs)
        })
    }
}

pub unsafe fn fmi2SetupExperiment<M: SlaveModel>(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetupExperiment", |i| {
            i.setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime))
        })
    }
}

pub unsafe fn fmi2EnterInitializationMode<M: SlaveModel>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2EnterInitializationMode", |i| {
            i.enter_initialization_mode()
        })
    }
}

pub unsafe fn fmi2ExitInitializationMode<M: SlaveModel>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2ExitInitializationMode", |i| {
            i.exit_initialization_mode()
        })
    }
}

pub unsafe fn fmi2Terminate<M: SlaveModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2Terminate", |i| i.terminate()) }
}

pub unsafe fn fmi2Reset<M: SlaveModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2Reset", |i| i.reset()) }
}

macro_rules! getter {
    ($fname:ident, $cty:ty, $base:expr, $read:expr) => {
        pub unsafe fn $fname<M: SlaveModel>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $cty,
        ) -> fmi2Status {
            unsafe {
                with::<M>(c, stringify!($fname), |i| {
                    let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                        return i.error(stringify!($fname), "vr or value is NULL");
                    };
                    i.get(stringify!($fname), $base, vrs, out, $read)
                })
            }
        }
    };
}

macro_rules! setter {
    ($fname:ident, $cty:ty, $base:expr, $write:expr) => {
        pub unsafe fn $fname<M: SlaveModel>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $cty,
        ) -> fmi2Status {
            unsafe {
                with::<M>(c, stringify!($fname), |i| {
                    let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                        return i.error(stringify!($fname), "vr or value is NULL");
                    };
                    i.set(stringify!($fname), $base, vrs, vals, $write)
                })
            }
        }
    };
}

getter!(fmi2GetReal, fmi2Real, BaseType::Real, |m: &M, vr| m
    .get_real(vr));
getter!(
    fmi2GetInteger,
    fmi2Integer,
    BaseType::Integer,
    |m: &M, vr| m.get_integer(vr)
);
getter!(
    fmi2GetBoolean,
    fmi2Boolean,
    BaseType::Boolean,
    |m: &M, vr| m.get_boolean(vr).map(fmi2Boolean::from)
);
setter!(fmi2SetReal, fmi2Real, BaseType::Real, |m: &mut M, vr, v| m
    .set_real(vr, v));
setter!(
    fmi2SetInteger,
    fmi2Integer,
    BaseType::Integer,
    |m: &mut M, vr, v| m.set_integer(vr, v)
);
setter!(
    fmi2SetBoolean,
    fmi2Boolean,
    BaseType::Boolean,
    |m: &mut M, vr, v| m.set_boolean(vr, v != 0)
);

pub unsafe fn fmi2GetString<M: SlaveModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetString", |i| {
            if let Err(s) = i.check("fmi2GetString", super::instance::allowed::GET) {
                return s;
            }
            match (slice(vr, nvr), value.is_null() && nvr > 0) {
                (Some([]), _) => Status::Ok,
                (Some(v), false) => i.error(
                    "fmi2GetString",
                    &format!("unknown String value reference {}", v[0]),
                ),
                _ => i.error("fmi2GetString", "vr or value is NULL"),
            }
        })
    }
}

pub unsafe fn fmi2SetString<M: SlaveModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetString", |i| {
            if let Err(s) = i.check("fmi2SetString", super::instance::allowed::SET) {
                return s;
            }
            match (slice(vr, nvr), value.is_null() && nvr > 0) {
                (Some([]), _) => Status::Ok,
                (Some(v), false) => i.error(
                    "fmi2SetString",
                    &format!("unknown String value reference {}", v[0]),
                ),
                _ => i.error("fmi2SetString", "vr or value is NULL"),
            }
        })
    }
}

pub unsafe fn fmi2GetFMUstate<M: SlaveModel>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetFMUstate", |i| {
            if let Err(s) = i.check("fmi2GetFMUstate", super::instance::allowed::NOT_FATAL) {
                return s;
            }
            if FMUstate.is_null() {
                return i.error("fmi2GetFMUstate", "FMUstate is NULL");
            }
            let blob = i.snapshot();
            let existing = *FMUstate as usize;
            if existing != 0 && i.saved_states.contains(&existing) {
                // SAFETY: a live state of this instance.
                (*(existing as *mut SavedState)).blob = blob;
                return Status::Ok;
            }
            if existing != 0 {
                return i.error(
                    "fmi2GetFMUstate",
                    "*FMUstate is not NULL and not a state of this instance",
                );
            }
            let p = Box::into_raw(Box::new(SavedState { blob }));
            i.saved_states.insert(p as usize);
            *FMUstate = p as fmi2FMUstate;
            Status::Ok
        })
    }
}

unsafe fn saved<'a, M: SlaveModel>(
    i: &Instance<M>,
    f: &str,
    state: fmi2FMUstate,
) -> Result<&'a SavedState, Status> {
    if state.is_null() || !i.saved_states.contains(&(state as usize)) {
        return Err(i.error(
            f,
            "FMUstate is NULL or not a state of this instance (already freed?)",
        ));
    }
    // SAFETY: a live state of this instance.
    Ok(unsafe { &*(state as *const SavedState) })
}

pub unsafe fn fmi2SetFMUstate<M: SlaveModel>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetFMUstate", |i| {
            if let Err(s) = i.check("fmi2SetFMUstate", super::instance::allowed::NOT_FATAL) {
                return s;
            }
            match saved::<M>(i, "fmi2SetFMUstate", FMUstate) {
                Ok(s) => {
                    let blob = s.blob.clone();
                    i.restore("fmi2SetFMUstate", &blob)
                }
                Err(s) => s,
            }
        })
    }
}

pub unsafe fn fmi2FreeFMUstate<M: SlaveModel>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2FreeFMUstate", |i| {
            if FMUstate.is_null() || (*FMUstate).is_null() {
                return Status::Ok;
            }
            let p = *FMUstate as usize;
            if !i.saved_states.remove(&p) {
                return i.error(
                    "fmi2FreeFMUstate",
                    "not a state of this instance (already freed?)",
                );
            }
            // SAFETY: removed from the live set exactly once.
            drop(Box::from_raw(p as *mut SavedState));
            *FMUstate = std::ptr::null_mut();
            Status::Ok
        })
    }
}

pub unsafe fn fmi2SerializedFMUstateSize<M: SlaveModel>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SerializedFMUstateSize", |i| {
            if size.is_null() {
                return i.error("fmi2SerializedFMUstateSize", "size is NULL");
            }
            match saved::<M>(i, "fmi2SerializedFMUstateSize", FMUstate) {
                Ok(s) => {
                    *size = s.blob.len();
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

pub unsafe fn fmi2SerializeFMUstate<M: SlaveModel>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SerializeFMUstate", |i| {
            let s = match saved::<M>(i, "fmi2SerializeFMUstate", FMUstate) {
                Ok(s) => s,
                Err(st) => return st,
            };
            if size < s.blob.len() || serializedState.is_null() {
                return i.error(
                    "fmi2SerializeFMUstate",
                    &format!(
                        "buffer of {size} bytes is NULL or smaller than the state ({} bytes)",
                        s.blob.len()
                    ),
                );
            }
            std::ptr::copy_nonoverlapping(
                s.blob.as_ptr(),
                serializedState as *mut u8,
                s.blob.len(),
            );
            Status::Ok
        })
    }
}

pub unsafe fn fmi2DeSerializeFMUstate<M: SlaveModel>(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2DeSerializeFMUstate", |i| {
            if FMUstate.is_null() {
                return i.error("fmi2DeSerializeFMUstate", "FMUstate is NULL");
            }
            let Some(bytes) = slice(serializedState as *const u8, size) else {
                return i.error("fmi2DeSerializeFMUstate", "serializedState is NULL");
            };
            if let Err(e) = Instance::<M>::check_blob(bytes) {
                return i.error("fmi2DeSerializeFMUstate", &e);
            }
            let blob = bytes.to_vec();
            let existing = *FMUstate as usize;
            if existing != 0 && i.saved_states.contains(&existing) {
                (*(existing as *mut SavedState)).blob = blob;
                return Status::Ok;
            }
            let p = Box::into_raw(Box::new(SavedState { blob }));
            i.saved_states.insert(p as usize);
            *FMUstate = p as fmi2FMUstate;
            Status::Ok
        })
    }
}

pub unsafe fn fmi2GetDirectionalDerivative<M: SlaveModel>(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetDirectionalDerivative", |i| {
            i.error(
                "fmi2GetDirectionalDerivative",
                "not provided (providesDirectionalDerivative=\"false\")",
            )
        })
    }
}

pub unsafe fn fmi2SetRealInputDerivatives<M: SlaveModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetRealInputDerivatives", |i| {
            match (slice(vr, nvr), slice(order, nvr), slice(value, nvr)) {
                (Some(v), Some(o), Some(x)) => i.set_real_input_derivatives(v, o, x),
                _ => i.error("fmi2SetRealInputDerivatives", "vr, order or value is NULL"),
            }
        })
    }
}

pub unsafe fn fmi2GetRealOutputDerivatives<M: SlaveModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetRealOutputDerivatives", |i| {
            match (slice(vr, nvr), slice(order, nvr), slice_mut(value, nvr)) {
                (Some(v), Some(o), Some(x)) => i.get_real_output_derivatives(v, o, x),
                _ => i.error("fmi2GetRealOutputDerivatives", "vr, order or value is NULL"),
            }
        })
    }
}

pub unsafe fn fmi2DoStep<M: SlaveModel>(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2DoStep", |i| {
            i.do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

pub unsafe fn fmi2CancelStep<M: SlaveModel>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2CancelStep", |i| {
            i.error(
                "fmi2CancelStep",
                "no step is in progress (fmi2DoStep is synchronous)",
            )
        })
    }
}

pub unsafe fn fmi2GetStatus<M: SlaveModel>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetStatus", |i| {
            if value.is_null() || s != fmi2StatusKind_fmi2DoStepStatus {
                return i.error(
                    "fmi2GetStatus",
                    "only fmi2DoStepStatus is provided (value must not be NULL)",
                );
            }
            match i.do_step_status() {
                Ok(st) => {
                    *value = code(st);
                    Status::Ok
                }
                Err(st) => st,
            }
        })
    }
}

pub unsafe fn fmi2GetRealStatus<M: SlaveModel>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetRealStatus", |i| {
            if value.is_null() || s != fmi2StatusKind_fmi2LastSuccessfulTime {
                return i.error(
                    "fmi2GetRealStatus",
                    "only fmi2LastSuccessfulTime is provided (value must not be NULL)",
                );
            }
            match i.last_successful_time() {
                Ok(t) => {
                    *value = t;
                    Status::Ok
                }
                Err(st) => st,
            }
        })
    }
}

pub unsafe fn fmi2GetIntegerStatus<M: SlaveModel>(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetIntegerStatus", |i| {
            i.error("fmi2GetIntegerStatus", "no Integer status is provided")
        })
    }
}

pub unsafe fn fmi2GetBooleanStatus<M: SlaveModel>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetBooleanStatus", |i| {
            if value.is_null() || s != fmi2StatusKind_fmi2Terminated {
                return i.error(
                    "fmi2GetBooleanStatus",
                    "only fmi2Terminated is provided (value must not be NULL)",
                );
            }
            match i.terminated() {
                Ok(t) => {
                    *value = fmi2Boolean::from(t);
                    Status::Ok
                }
                Err(st) => st,
            }
        })
    }
}

pub unsafe fn fmi2GetStringStatus<M: SlaveModel>(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetStringStatus", |i| {
            i.error("fmi2GetStringStatus", "no String status is provided")
        })
    }
}
