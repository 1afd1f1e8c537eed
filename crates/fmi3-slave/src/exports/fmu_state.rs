//! FMU states: get, set, free, serialize, deserialize; the states themselves are
//! `fmi_core::SavedStates` of the instance.

use super::*;

/// The blob of the live state `state` of `i`, or the refusal of `function`.
fn saved<'a, M: Fmi3Model>(
    i: &'a Instance<M>,
    function: &str,
    state: fmi3FMUState,
) -> Result<&'a [u8], Status> {
    i.saved_states.blob(state as usize).ok_or_else(|| {
        i.error(
            function,
            "FMUState is NULL or not a state of this instance (already freed?)",
        )
    })
}

pub unsafe fn fmi3GetFMUState<M: Fmi3Model>(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3GetFMUState";
    unsafe {
        with::<M>(instance, F, |i| {
            if let Err(s) = i.check(F, crate::instance::allowed::NOT_FATAL) {
                return s;
            }
            if FMUState.is_null() {
                return i.error(F, "FMUState is NULL");
            }
            let blob = i.snapshot();
            match i.saved_states.store(*FMUState as usize, blob) {
                Some(p) => {
                    *FMUState = p as fmi3FMUState;
                    Status::Ok
                }
                None => i.error(F, "*FMUState is not NULL and not a state of this instance"),
            }
        })
    }
}

pub unsafe fn fmi3SetFMUState<M: Fmi3Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3SetFMUState";
    unsafe {
        with::<M>(instance, F, |i| {
            if let Err(s) = i.check(F, crate::instance::allowed::NOT_FATAL) {
                return s;
            }
            match saved(i, F, FMUState) {
                Ok(blob) => {
                    let blob = blob.to_vec();
                    i.restore(F, &blob)
                }
                Err(s) => s,
            }
        })
    }
}

pub unsafe fn fmi3FreeFMUState<M: Fmi3Model>(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3FreeFMUState";
    unsafe {
        with::<M>(instance, F, |i| {
            if FMUState.is_null() || (*FMUState).is_null() {
                return Status::Ok;
            }
            if !i.saved_states.free(*FMUState as usize) {
                return i.error(F, "not a state of this instance (already freed?)");
            }
            *FMUState = std::ptr::null_mut();
            Status::Ok
        })
    }
}

pub unsafe fn fmi3SerializedFMUStateSize<M: Fmi3Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializedFMUStateSize";
    unsafe {
        with::<M>(instance, F, |i| {
            if size.is_null() {
                return i.error(F, "size is NULL");
            }
            match saved(i, F, FMUState) {
                Ok(blob) => {
                    *size = blob.len();
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

pub unsafe fn fmi3SerializeFMUState<M: Fmi3Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializeFMUState";
    unsafe {
        with::<M>(instance, F, |i| {
            let blob = match saved(i, F, FMUState) {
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

pub unsafe fn fmi3DeserializeFMUState<M: Fmi3Model>(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3DeserializeFMUState";
    unsafe {
        with::<M>(instance, F, |i| {
            if FMUState.is_null() {
                return i.error(F, "FMUState is NULL");
            }
            let Some(bytes) = slice(serializedState.cast::<u8>(), size) else {
                return i.error(F, "serializedState is NULL");
            };
            if let Err(e) = Instance::<M>::check_blob(bytes) {
                return i.error(F, &e);
            }
            // Into the given state if it is one of this instance's, else a new one.
            let existing = *FMUState as usize;
            let existing = if i.saved_states.contains(existing) {
                existing
            } else {
                0
            };
            match i.saved_states.store(existing, bytes.to_vec()) {
                Some(p) => {
                    *FMUState = p as fmi3FMUState;
                    Status::Ok
                }
                None => i.error(F, "the state could not be stored"),
            }
        })
    }
}
