//! Get and set of variables, input and output derivatives, directional derivatives.

use super::*;

macro_rules! getter {
    ($fname:ident, $cty:ty, $base:expr, $read:expr) => {
        pub unsafe fn $fname<M: CoSimulation>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $cty,
        ) -> fmi2Status {
            unsafe {
                with::<M>(c, stringify!($fname), |i| {
                    let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                        return i.error(stringify!($fname), "vr or value is NULL");
                    };
                    i.get(stringify!($fname), $base, vrs, out, $read)
                })
            }
        }
    };
}

macro_rules! setter {
    ($fname:ident, $cty:ty, $base:expr, $write:expr) => {
        pub unsafe fn $fname<M: CoSimulation>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $cty,
        ) -> fmi2Status {
            unsafe {
                with::<M>(c, stringify!($fname), |i| {
                    let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                        return i.error(stringify!($fname), "vr or value is NULL");
                    };
                    i.set(stringify!($fname), $base, vrs, vals, $write)
                })
            }
        }
    };
}

getter!(fmi2GetReal, fmi2Real, BaseType::Float64, |m: &M, vr| m
    .get_float64(vr));
getter!(fmi2GetInteger, fmi2Integer, BaseType::Int32, |m: &M, vr| m
    .get_int32(vr));
getter!(
    fmi2GetBoolean,
    fmi2Boolean,
    BaseType::Boolean,
    |m: &M, vr| m.get_boolean(vr).map(fmi2Boolean::from)
);
setter!(
    fmi2SetReal,
    fmi2Real,
    BaseType::Float64,
    |m: &mut M, vr, v| m.set_float64(vr, v)
);
setter!(
    fmi2SetInteger,
    fmi2Integer,
    BaseType::Int32,
    |m: &mut M, vr, v| m.set_int32(vr, v)
);
setter!(
    fmi2SetBoolean,
    fmi2Boolean,
    BaseType::Boolean,
    |m: &mut M, vr, v| m.set_boolean(vr, v != 0)
);

pub unsafe fn fmi2GetString<M: CoSimulation>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetString", |i| {
            if let Err(s) = i.check("fmi2GetString", crate::instance::allowed::GET) {
                return s;
            }
            match (slice(vr, nvr), value.is_null() && nvr > 0) {
                (Some([]), _) => Status::Ok,
                (Some(v), false) => i.error(
                    "fmi2GetString",
                    &format!("unknown String value reference {}", v[0]),
                ),
                _ => i.error("fmi2GetString", "vr or value is NULL"),
            }
        })
    }
}

pub unsafe fn fmi2SetString<M: CoSimulation>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetString", |i| {
            if let Err(s) = i.check("fmi2SetString", crate::instance::allowed::SET) {
                return s;
            }
            match (slice(vr, nvr), value.is_null() && nvr > 0) {
                (Some([]), _) => Status::Ok,
                (Some(v), false) => i.error(
                    "fmi2SetString",
                    &format!("unknown String value reference {}", v[0]),
                ),
                _ => i.error("fmi2SetString", "vr or value is NULL"),
            }
        })
    }
}

pub unsafe fn fmi2GetDirectionalDerivative<M: CoSimulation>(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetDirectionalDerivative", |i| {
            i.error(
                "fmi2GetDirectionalDerivative",
                "not provided (providesDirectionalDerivative=\"false\")",
            )
        })
    }
}

pub unsafe fn fmi2SetRealInputDerivatives<M: CoSimulation>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetRealInputDerivatives", |i| {
            match (slice(vr, nvr), slice(order, nvr), slice(value, nvr)) {
                (Some(v), Some(o), Some(x)) => i.set_real_input_derivatives(v, o, x),
                _ => i.error("fmi2SetRealInputDerivatives", "vr, order or value is NULL"),
            }
        })
    }
}

pub unsafe fn fmi2GetRealOutputDerivatives<M: CoSimulation>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetRealOutputDerivatives", |i| {
            match (slice(vr, nvr), slice(order, nvr), slice_mut(value, nvr)) {
                (Some(v), Some(o), Some(x)) => i.get_real_output_derivatives(v, o, x),
                _ => i.error("fmi2GetRealOutputDerivatives", "vr, order or value is NULL"),
            }
        })
    }
}
