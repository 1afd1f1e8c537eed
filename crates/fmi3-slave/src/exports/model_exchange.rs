//! The Model Exchange functions (and fmi3EnterEventMode / fmi3UpdateDiscreteStates, which a
//! Co-Simulation instance refuses: it has no event mode yet).

use super::refused::NO_EVENT_MODE;
use super::*;
use fmi_core::Interface;

/// Refuses an event-mode function on a Co-Simulation instance, else runs `body`.
fn event_mode<M: Fmi3Model>(
    i: &mut Instance<M>,
    function: &str,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    if i.interface() == Interface::CoSimulation {
        return i.refuse(function, NO_EVENT_MODE);
    }
    body(i)
}

pub unsafe fn fmi3EnterEventMode<M: Fmi3Model>(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EnterEventMode";
    unsafe { with::<M>(instance, F, |i| event_mode(i, F, |i| i.enter_event_mode())) }
}

pub unsafe fn fmi3UpdateDiscreteStates<M: Fmi3Model>(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3UpdateDiscreteStates";
    unsafe {
        with::<M>(instance, F, |i| {
            event_mode(i, F, |i| {
                let flags = [
                    discreteStatesNeedUpdate,
                    terminateSimulation,
                    nominalsOfContinuousStatesChanged,
                    valuesOfContinuousStatesChanged,
                    nextEventTimeDefined,
                ];
                if flags.iter().any(|p| p.is_null()) || nextEventTime.is_null() {
                    return i.error(F, "an output argument is NULL");
                }
                let u = match i.update_discrete_states() {
                    Ok(u) => u,
                    Err(s) => return s,
                };
                *discreteStatesNeedUpdate = u.again;
                *terminateSimulation = u.terminate.is_some();
                *nominalsOfContinuousStatesChanged = u.nominals_changed;
                *valuesOfContinuousStatesChanged = u.states_changed;
                *nextEventTimeDefined = u.next_event_time.is_some();
                *nextEventTime = u.next_event_time.unwrap_or(0.0);
                if u.warning || u.terminate.is_some() {
                    Status::Warning
                } else {
                    Status::Ok
                }
            })
        })
    }
}

pub unsafe fn fmi3EnterContinuousTimeMode<M: Fmi3Model>(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        with::<M>(instance, "fmi3EnterContinuousTimeMode", |i| {
            i.enter_continuous_time_mode()
        })
    }
}

pub unsafe fn fmi3CompletedIntegratorStep<M: Fmi3Model>(
    instance: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    const F: &str = "fmi3CompletedIntegratorStep";
    unsafe {
        with::<M>(instance, F, |i| {
            if enterEventMode.is_null() || terminateSimulation.is_null() {
                return i.error(F, "enterEventMode or terminateSimulation is NULL");
            }
            match i.completed_integrator_step() {
                Ok(enter) => {
                    *enterEventMode = enter;
                    *terminateSimulation = false;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

pub unsafe fn fmi3SetTime<M: Fmi3Model>(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    unsafe { with::<M>(instance, "fmi3SetTime", |i| i.set_time(time)) }
}

pub unsafe fn fmi3SetContinuousStates<M: Fmi3Model>(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetContinuousStates";
    unsafe {
        with::<M>(instance, F, |i| {
            match slice(continuousStates, nContinuousStates) {
                Some(x) => i.set_continuous_states(x),
                None => i.error(F, "continuousStates is NULL"),
            }
        })
    }
}

macro_rules! me_getter {
    ($fname:ident, $what:literal, $read:expr) => {
        pub unsafe fn $fname<M: Fmi3Model>(
            instance: fmi3Instance,
            values: *mut fmi3Float64,
            n: usize,
        ) -> fmi3Status {
            const F: &str = stringify!($fname);
            unsafe {
                with::<M>(instance, F, |i| match slice_mut(values, n) {
                    Some(out) => i.me_get(F, $what, out, $read),
                    None => i.error(F, "the array is NULL"),
                })
            }
        }
    };
}

me_getter!(
    fmi3GetContinuousStateDerivatives,
    "nContinuousStates",
    |m: &M, out: &mut [f64]| m.derivatives(out)
);
me_getter!(
    fmi3GetEventIndicators,
    "nEventIndicators",
    |m: &M, out: &mut [f64]| m.event_indicators(out)
);
me_getter!(
    fmi3GetContinuousStates,
    "nContinuousStates",
    |m: &M, out: &mut [f64]| m.continuous_states(out)
);
me_getter!(
    fmi3GetNominalsOfContinuousStates,
    "nContinuousStates",
    |m: &M, out: &mut [f64]| m.nominals(out)
);

/// fmi3GetNumberOf{EventIndicators,ContinuousStates} of a Model Exchange instance.
unsafe fn number<M: Fmi3Model>(
    instance: fmi3Instance,
    function: &str,
    out: *mut usize,
    n: usize,
) -> fmi3Status {
    unsafe {
        with::<M>(instance, function, |i| {
            let checked = i
                .interface_is(Interface::ModelExchange, function)
                .and_then(|()| i.check(function, crate::instance::allowed::NOT_FATAL));
            if let Err(s) = checked {
                return s;
            }
            if out.is_null() {
                return i.error(function, "the output argument is NULL");
            }
            *out = n;
            Status::Ok
        })
    }
}

pub unsafe fn fmi3GetNumberOfEventIndicators<M: Fmi3Model>(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    let n = Instance::<M>::indicators_count();
    unsafe {
        number::<M>(
            instance,
            "fmi3GetNumberOfEventIndicators",
            nEventIndicators,
            n,
        )
    }
}

pub unsafe fn fmi3GetNumberOfContinuousStates<M: Fmi3Model>(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    let n = Instance::<M>::states_count();
    unsafe {
        number::<M>(
            instance,
            "fmi3GetNumberOfContinuousStates",
            nContinuousStates,
            n,
        )
    }
}
