//! Identity, instantiation and freeing, logging, setup, initialization, termination, reset.

use super::*;

pub unsafe fn fmi2GetTypesPlatform<M: Fmi2Model>() -> *const c_char {
    TYPES_PLATFORM.as_ptr() as *const c_char
}

pub unsafe fn fmi2GetVersion<M: Fmi2Model>() -> *const c_char {
    VERSION.as_ptr() as *const c_char
}

pub unsafe fn fmi2Instantiate<M: Fmi2Model>(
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
        let interface = if fmuType == fmi2Type_fmi2CoSimulation {
            Interface::CoSimulation
        } else if fmuType == fmi2Type_fmi2ModelExchange && M::info().model_exchange.is_some() {
            Interface::ModelExchange
        } else if fmuType == fmi2Type_fmi2ModelExchange {
            return fail("this FMU supports Co-Simulation only (fmuType must be fmi2CoSimulation)");
        } else {
            return fail(&format!(
                "fmuType = {fmuType} is neither fmi2ModelExchange nor fmi2CoSimulation"
            ));
        };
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
        let inst = Box::into_raw(Box::new(Instance::<M>::new(logger, interface)));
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

pub unsafe fn fmi2FreeInstance<M: Fmi2Model>(c: fmi2Component) {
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
            // Its FMU states go with it (`SavedStates` frees them).
            drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
        }
    }));
}

pub unsafe fn fmi2SetDebugLogging<M: Fmi2Model>(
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

pub unsafe fn fmi2SetupExperiment<M: Fmi2Model>(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetupExperiment", |i| {
            i.setup_experiment(
                startTime,
                (stopTimeDefined != 0).then_some(stopTime),
                (toleranceDefined != 0).then_some(tolerance),
            )
        })
    }
}

pub unsafe fn fmi2EnterInitializationMode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2EnterInitializationMode", |i| {
            i.enter_initialization_mode()
        })
    }
}

pub unsafe fn fmi2ExitInitializationMode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2ExitInitializationMode", |i| {
            i.exit_initialization_mode()
        })
    }
}

pub unsafe fn fmi2Terminate<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2Terminate", |i| i.terminate()) }
}

pub unsafe fn fmi2Reset<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2Reset", |i| i.reset()) }
}
