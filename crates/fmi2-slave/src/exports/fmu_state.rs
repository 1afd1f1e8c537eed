//! FMU states: get, set, free, serialize, deserialize.

use super::*;

pub unsafe fn fmi2GetFMUstate<M: CoSimulation>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetFMUstate", |i| {
            if let Err(s) = i.check("fmi2GetFMUstate", crate::instance::allowed::NOT_FATAL) {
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

pub(super) unsafe fn saved<'a, M: CoSimulation>(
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

pub unsafe fn fmi2SetFMUstate<M: CoSimulation>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetFMUstate", |i| {
            if let Err(s) = i.check("fmi2SetFMUstate", crate::instance::allowed::NOT_FATAL) {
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

pub unsafe fn fmi2FreeFMUstate<M: CoSimulation>(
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

pub unsafe fn fmi2SerializedFMUstateSize<M: CoSimulation>(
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

pub unsafe fn fmi2SerializeFMUstate<M: CoSimulation>(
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

pub unsafe fn fmi2DeSerializeFMUstate<M: CoSimulation>(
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
