//! fmi3InstantiateCoSimulation, fmi3InstantiateModelExchange, the refused
//! fmi3InstantiateScheduledExecution, fmi3FreeInstance.

use super::*;
use crate::instance::Logger;
use fmi_core::Interface;

/// Logs `message` through the host's callback (if any) and returns NULL.
fn refuse_instance(logger: &Logger, function: &str, message: &str) -> fmi3Instance {
    logger.log(LogCategory::Error, &format!("{function}: {message}"));
    std::ptr::null_mut()
}

/// The checks every instantiation makes: a logger to tell the host why a later call fails,
/// a non-empty name, this FMU's token.
unsafe fn common_checks<M: Fmi3Model>(
    function: &str,
    logger: &Logger,
    logMessage: fmi3LogMessageCallback,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
) -> Result<(), ()> {
    // Like the FMI 2.0 front end: no instance without a logger.
    if logMessage.is_none() {
        return Err(());
    }
    let fail = |m: &str| {
        refuse_instance(logger, function, m);
    };
    if unsafe { string(instanceName) }.is_none_or(|n| n.is_empty()) {
        fail("instanceName must be a non-empty string");
        return Err(());
    }
    let token = token_of(M::info());
    let given = unsafe { string(instantiationToken) }.unwrap_or_default();
    if given != token {
        fail(&format!(
            "instantiationToken '{given}' does not match this FMU's '{token}' (modelDescription.xml and binary differ)"
        ));
        return Err(());
    }
    Ok(())
}

pub unsafe fn fmi3InstantiateCoSimulation<M: Fmi3Model>(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    const F: &str = "fmi3InstantiateCoSimulation";
    let r = catch_unwind(AssertUnwindSafe(|| {
        let logger = Logger::new(logMessage, instanceEnvironment, loggingOn);
        let checked =
            unsafe { common_checks::<M>(F, &logger, logMessage, instanceName, instantiationToken) };
        if checked.is_err() {
            return std::ptr::null_mut();
        }
        if eventModeUsed {
            return refuse_instance(
                &logger,
                F,
                "eventModeUsed = true is not supported: this FMU has no event mode yet (hasEventMode=\"false\")",
            );
        }
        if nRequiredIntermediateVariables > 0 {
            return refuse_instance(
                &logger,
                F,
                "no variable provides intermediate update (nRequiredIntermediateVariables must be 0)",
            );
        }
        // earlyReturnAllowed: FMI allows an FMU never to return early, which this one does
        // not yet (mightReturnEarlyFromDoStep="false").
        let _ = earlyReturnAllowed;
        register(Instance::<M>::new(logger, Interface::CoSimulation))
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// Puts `instance` among the live ones and hands out its address.
fn register<M: Fmi3Model>(instance: Instance<M>) -> fmi3Instance {
    let inst = Box::into_raw(Box::new(instance));
    match LIVE.lock() {
        Ok(mut s) => {
            s.insert(inst as usize);
            inst as fmi3Instance
        }
        Err(_) => {
            // SAFETY: just created above, never shared.
            drop(unsafe { Box::from_raw(inst) });
            std::ptr::null_mut()
        }
    }
}

pub unsafe fn fmi3InstantiateModelExchange<M: Fmi3Model>(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    const F: &str = "fmi3InstantiateModelExchange";
    let r = catch_unwind(AssertUnwindSafe(|| {
        let logger = Logger::new(logMessage, instanceEnvironment, loggingOn);
        let checked =
            unsafe { common_checks::<M>(F, &logger, logMessage, instanceName, instantiationToken) };
        if checked.is_err() {
            return std::ptr::null_mut();
        }
        if M::info().model_exchange.is_none() {
            return refuse_instance(&logger, F, "this FMU supports Co-Simulation only");
        }
        register(Instance::<M>::new(logger, Interface::ModelExchange))
    }));
    r.unwrap_or(std::ptr::null_mut())
}

pub unsafe fn fmi3InstantiateScheduledExecution<M: Fmi3Model>(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let logger = Logger::new(logMessage, instanceEnvironment, loggingOn);
        refuse_instance(
            &logger,
            "fmi3InstantiateScheduledExecution",
            "this FMU has no Scheduled Execution interface (Co-Simulation and Model Exchange only)",
        )
    }));
    r.unwrap_or(std::ptr::null_mut())
}

pub unsafe fn fmi3FreeInstance<M: Fmi3Model>(instance: fmi3Instance) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let removed = LIVE
            .lock()
            .map(|mut s| {
                let removed = s.remove(&(instance as usize));
                if s.is_empty() {
                    // Free the emptied tree's node: the library may be unloaded next.
                    *s = BTreeSet::new();
                }
                removed
            })
            .unwrap_or(false);
        if removed {
            // SAFETY: created by fmi3InstantiateCoSimulation, removed from the set once.
            // Its FMU states go with it (`SavedStates` frees them).
            drop(unsafe { Box::from_raw(instance as *mut Instance<M>) });
        }
    }));
}
