//! FMU states: get, set, free, serialize, deserialize; the states themselves are
//! `fmi_core::SavedStates` of the instance.

use super::*;

/// The blob of the live state `state` of `i`, or the refusal of `function`.
fn saved<'a, M: Fmi2Model>(
    i: &'a Instance<M>,
    function: &str,
    state: fmi2FMUstate,
) -> Result<&'a [u8], Status> {
    i.saved_states.blob(state as usize).ok_or_else(|| {
        i.error(
            function,
            "FMUstate is NULL or not a state of this instance (already freed?)",
        )
    })
}

pub unsafe fn fmi2GetFMUstate<M: Fmi2Model>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    unsafe {
        with::<M>(c, F, |i| {
            if let Err(s) = i.check(F, crate::instance::allowed::NOT_FATAL) {
                return s;
            }
            if FMUstate.is_null() {
                return i.error(F, "FMUstate is NULL");
            }
            let blob = i.snapshot();
            match i.saved_states.store(*FMUstate as usize, blob) {
                Some(p) => {
                    *FMUstate = p as fmi2FMUstate;
                    Status::Ok
                }
                None => i.error(F, "*FMUstate is not NULL and not a state of this instance"),
            }
        })
    }
}

pub unsafe fn fmi2SetFMUstate<M: Fmi2Model>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    unsafe {
        with::<M>(c, F, |i| {
            if let Err(s) = i.check(F, crate::instance::allowed::NOT_FATAL) {
                return s;
            }
            match saved(i, F, FMUstate) {
                Ok(blob) => {
                    let blob = blob.to_vec();
                    i.restore(F, &blob)
                }
                Err(s) => s,
            }
        })
    }
}

pub unsafe fn fmi2FreeFMUstate<M: Fmi2Model>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    unsafe {
        with::<M>(c, F, |i| {
            if FMUstate.is_null() || (*FMUstate).is_null() {
                return Status::Ok;
            }
            if !i.saved_states.free(*FMUstate as usize) {
                return i.error(F, "not a state of this instance (already freed?)");
            }
            *FMUstate = std::ptr::null_mut();
            Status::Ok
        })
    }
}

pub unsafe fn fmi2SerializedFMUstateSize<M: Fmi2Model>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    unsafe {
        with::<M>(c, F, |i| {
            if size.is_null() {
                return i.error(F, "size is NULL");
            }
            match saved(i, F, FMUstate) {
                Ok(blob) => {
                    *size = blob.len();
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

pub unsafe fn fmi2SerializeFMUstate<M: Fmi2Model>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    unsafe {
        with::<M>(c, F, |i| {
            let blob = match saved(i, F, FMUstate) {
                Ok(blob) => blob,
                Err(s) => return s,
            };
            if size < blob.len() || serializedState.is_null() {
                return i.error(
                    F,
                    &format!(
                        "buffer of {size} bytes is NULL or smaller than the state ({} bytes)",
                        blob.len()
                    ),
                );
            }
            std::ptr::copy_nonoverlapping(blob.as_ptr(), serializedState.cast::<u8>(), blob.len());
            Status::Ok
        })
    }
}

pub unsafe fn fmi2DeSerializeFMUstate<M: Fmi2Model>(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    unsafe {
        with::<M>(c, F, |i| {
            if FMUstate.is_null() {
                return i.error(F, "FMUstate is NULL");
            }
            let Some(bytes) = slice(serializedState.cast::<u8>(), size) else {
                return i.error(F, "serializedState is NULL");
            };
            if let Err(e) = Instance::<M>::check_blob(bytes) {
                return i.error(F, &e);
            }
            // Into the given state if it is one of this instance's, else a new one.
            let existing = *FMUstate as usize;
            let existing = if i.saved_states.contains(existing) {
                existing
            } else {
                0
            };
            match i.saved_states.store(existing, bytes.to_vec()) {
                Some(p) => {
                    *FMUstate = p as fmi2FMUstate;
                    Status::Ok
                }
                None => i.error(F, "the state could not be stored"),
            }
        })
    }
}
