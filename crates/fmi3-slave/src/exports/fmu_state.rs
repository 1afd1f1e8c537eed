//! FMU states: get, set, free, serialize, deserialize.

use super::*;

pub unsafe fn fmi3GetFMUState<M: Fmi3Model>(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe {
        with::<M>(instance, "fmi3GetFMUState", |i| {
            if let Err(s) = i.check("fmi3GetFMUState", crate::instance::allowed::NOT_FATAL) {
                return s;
            }
            if FMUState.is_null() {
                return i.error("fmi3GetFMUState", "FMUState is NULL");
            }
            let blob = i.snapshot();
            let existing = *FMUState as usize;
            if existing != 0 && i.saved_states.contains(&existing) {
                // SAFETY: a live state of this instance.
                (*(existing as *mut SavedState)).blob = blob;
                return Status::Ok;
            }
            if existing != 0 {
                return i.error(
                    "fmi3GetFMUState",
                    "*FMUState is not NULL and not a state of this instance",
                );
            }
            let p = Box::into_raw(Box::new(SavedState { blob }));
            i.saved_states.insert(p as usize);
            *FMUState = p as fmi3FMUState;
            Status::Ok
        })
    }
}

pub(super) unsafe fn saved<'a, M: Fmi3Model>(
    i: &Instance<M>,
    f: &str,
    state: fmi3FMUState,
) -> Result<&'a SavedState, Status> {
    if state.is_null() || !i.saved_states.contains(&(state as usize)) {
        return Err(i.error(
            f,
            "FMUState is NULL or not a state of this instance (already freed?)",
        ));
    }
    // SAFETY: a live state of this instance.
    Ok(unsafe { &*(state as *const SavedState) })
}

pub unsafe fn fmi3SetFMUState<M: Fmi3Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    unsafe {
        with::<M>(instance, "fmi3SetFMUState", |i| {
            if let Err(s) = i.check("fmi3SetFMUState", crate::instance::allowed::NOT_FATAL) {
                return s;
            }
            match saved::<M>(i, "fmi3SetFMUState", FMUState) {
                Ok(s) => {
                    let blob = s.blob.clone();
                    i.restore("fmi3SetFMUState", &blob)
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
    unsafe {
        with::<M>(instance, "fmi3FreeFMUState", |i| {
            if FMUState.is_null() || (*FMUState).is_null() {
                return Status::Ok;
            }
            let p = *FMUState as usize;
            if !i.saved_states.remove(&p) {
                return i.error(
                    "fmi3FreeFMUState",
                    "not a state of this instance (already freed?)",
                );
            }
            // SAFETY: removed from the live set exactly once.
            drop(Box::from_raw(p as *mut SavedState));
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
    unsafe {
        with::<M>(instance, "fmi3SerializedFMUStateSize", |i| {
            if size.is_null() {
                return i.error("fmi3SerializedFMUStateSize", "size is NULL");
            }
            match saved::<M>(i, "fmi3SerializedFMUStateSize", FMUState) {
                Ok(s) => {
                    *size = s.blob.len();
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
    unsafe {
        with::<M>(instance, "fmi3SerializeFMUState", |i| {
            let s = match saved::<M>(i, "fmi3SerializeFMUState", FMUState) {
                Ok(s) => s,
                Err(st) => return st,
            };
            if size < s.blob.len() || serializedState.is_null() {
                return i.error(
                    "fmi3SerializeFMUState",
                    &format!(
                        "buffer of {size} bytes is NULL or smaller than the state ({} bytes)",
                        s.blob.len()
                    ),
                );
            }
            std::ptr::copy_nonoverlapping(s.blob.as_ptr(), serializedState, s.blob.len());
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
    unsafe {
        with::<M>(instance, "fmi3DeserializeFMUState", |i| {
            if FMUState.is_null() {
                return i.error("fmi3DeserializeFMUState", "FMUState is NULL");
            }
            let Some(bytes) = slice(serializedState, size) else {
                return i.error("fmi3DeserializeFMUState", "serializedState is NULL");
            };
            if let Err(e) = Instance::<M>::check_blob(bytes) {
                return i.error("fmi3DeserializeFMUState", &e);
            }
            let blob = bytes.to_vec();
            let existing = *FMUState as usize;
            if existing != 0 && i.saved_states.contains(&existing) {
                (*(existing as *mut SavedState)).blob = blob;
                return Status::Ok;
            }
            let p = Box::into_raw(Box::new(SavedState { blob }));
            i.saved_states.insert(p as usize);
            *FMUState = p as fmi3FMUState;
            Status::Ok
        })
    }
}
