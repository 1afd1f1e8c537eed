//! The ten Model Exchange functions.

use super::*;

pub unsafe fn fmi2EnterEventMode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2EnterEventMode", |i| i.enter_event_mode()) }
}

pub unsafe fn fmi2NewDiscreteStates<M: Fmi2Model>(
    c: fmi2Component,
    eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2NewDiscreteStates", |i| {
            if eventInfo.is_null() {
                return i.error("fmi2NewDiscreteStates", "eventInfo is NULL");
            }
            let mut info = EventInfo::default();
            let status = i.new_discrete_states(&mut info);
            if matches!(status, Status::Ok | Status::Warning) {
                let flag = |b: bool| fmi2Boolean::from(b);
                *eventInfo = fmi2EventInfo {
                    newDiscreteStatesNeeded: flag(info.new_discrete_states_needed),
                    terminateSimulation: flag(info.terminate_simulation),
                    nominalsOfContinuousStatesChanged: flag(info.nominals_changed),
                    valuesOfContinuousStatesChanged: flag(info.values_changed),
                    nextEventTimeDefined: flag(info.next_event_time.is_some()),
                    nextEventTime: info.next_event_time.unwrap_or(0.0),
                };
            }
            status
        })
    }
}

pub unsafe fn fmi2EnterContinuousTimeMode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2EnterContinuousTimeMode", |i| {
            i.enter_continuous_time_mode()
        })
    }
}

pub unsafe fn fmi2CompletedIntegratorStep<M: Fmi2Model>(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2CompletedIntegratorStep", |i| {
            if enterEventMode.is_null() || terminateSimulation.is_null() {
                return i.error(
                    "fmi2CompletedIntegratorStep",
                    "enterEventMode or terminateSimulation is NULL",
                );
            }
            match i.completed_integrator_step() {
                Ok(enter) => {
                    *enterEventMode = fmi2Boolean::from(enter);
                    *terminateSimulation = 0;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

pub unsafe fn fmi2SetTime<M: Fmi2Model>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2SetTime", |i| i.set_time(time)) }
}

pub unsafe fn fmi2SetContinuousStates<M: Fmi2Model>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetContinuousStates", |i| match slice(x, nx) {
            Some(x) => i.set_continuous_states(x),
            None => i.error("fmi2SetContinuousStates", "x is NULL"),
        })
    }
}

/// The four getters of arrays: `read` fills the host's array of `n` values.
macro_rules! me_getter {
    ($fname:ident, $what:literal, $read:expr) => {
        pub unsafe fn $fname<M: Fmi2Model>(
            c: fmi2Component,
            values: *mut fmi2Real,
            n: usize,
        ) -> fmi2Status {
            unsafe {
                with::<M>(c, stringify!($fname), |i| match slice_mut(values, n) {
                    Some(out) => i.me_get(stringify!($fname), $what, out, $read),
                    None => i.error(stringify!($fname), "the array is NULL"),
                })
            }
        }
    };
}

me_getter!(fmi2GetDerivatives, "nx", |m: &M, out: &mut [f64]| m
    .derivatives(out));
me_getter!(fmi2GetEventIndicators, "ni", |m: &M, out: &mut [f64]| m
    .event_indicators(out));
me_getter!(fmi2GetContinuousStates, "nx", |m: &M, out: &mut [f64]| m
    .continuous_states(out));
me_getter!(
    fmi2GetNominalsOfContinuousStates,
    "nx",
    |m: &M, out: &mut [f64]| m.nominals(out)
);
