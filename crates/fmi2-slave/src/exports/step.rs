//! fmi2DoStep, fmi2CancelStep and the status queries.

use super::*;

pub unsafe fn fmi2DoStep<M: CoSimulation>(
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

pub unsafe fn fmi2CancelStep<M: CoSimulation>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2CancelStep", |i| {
            i.error(
                "fmi2CancelStep",
                "no step is in progress (fmi2DoStep is synchronous)",
            )
        })
    }
}

pub unsafe fn fmi2GetStatus<M: CoSimulation>(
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

pub unsafe fn fmi2GetRealStatus<M: CoSimulation>(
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

pub unsafe fn fmi2GetIntegerStatus<M: CoSimulation>(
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

pub unsafe fn fmi2GetBooleanStatus<M: CoSimulation>(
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

pub unsafe fn fmi2GetStringStatus<M: CoSimulation>(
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
