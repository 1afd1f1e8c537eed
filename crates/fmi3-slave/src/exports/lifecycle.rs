//! fmi3GetVersion, fmi3SetDebugLogging, initialization, termination, reset.

use super::*;

pub unsafe fn fmi3GetVersion<M: Fmi3Model>() -> *const c_char {
    VERSION.as_ptr() as *const c_char
}

pub unsafe fn fmi3SetDebugLogging<M: Fmi3Model>(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    unsafe {
        with::<M>(instance, F, |i| {
            let Some(cats) = slice(categories, nCategories) else {
                return i.error(F, "categories is NULL");
            };
            let mut names = Vec::with_capacity(cats.len());
            for p in cats {
                match string(*p) {
                    Some(n) => names.push(n),
                    None => return i.error(F, "a category is NULL"),
                }
            }
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            i.set_debug_logging(loggingOn, &refs)
        })
    }
}

pub unsafe fn fmi3EnterInitializationMode<M: Fmi3Model>(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    unsafe {
        with::<M>(instance, "fmi3EnterInitializationMode", |i| {
            i.enter_initialization_mode(
                toleranceDefined.then_some(tolerance),
                startTime,
                stopTimeDefined.then_some(stopTime),
            )
        })
    }
}

pub unsafe fn fmi3ExitInitializationMode<M: Fmi3Model>(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        with::<M>(instance, "fmi3ExitInitializationMode", |i| {
            i.exit_initialization_mode()
        })
    }
}

pub unsafe fn fmi3Terminate<M: Fmi3Model>(instance: fmi3Instance) -> fmi3Status {
    unsafe { with::<M>(instance, "fmi3Terminate", |i| i.terminate()) }
}

pub unsafe fn fmi3Reset<M: Fmi3Model>(instance: fmi3Instance) -> fmi3Status {
    unsafe { with::<M>(instance, "fmi3Reset", |i| i.reset()) }
}
