//! fmi3Get/Set of Float64, Int32, Int64 (the enumerations) and Boolean, the model's types;
//! the other types' functions refuse every value reference (this FMU has no such variables).

use super::*;
use crate::instance::Call;
use crate::model_description::Fmi3Type;

/// The value references and the values of a scalar get or set (`nValues` must equal
/// `nValueReferences`: no variable is an array).
fn scalars<'a, U>(
    i: &Instance<impl Fmi3Model>,
    function: &str,
    vrs: Option<&'a [u32]>,
    values: Option<U>,
    n_vr: usize,
    n_values: usize,
) -> Call<(&'a [u32], U)> {
    if n_values != n_vr {
        return Err(i.error(
            function,
            &format!(
                "nValues = {n_values} is not nValueReferences = {n_vr} (no variable is an array)"
            ),
        ));
    }
    match (vrs, values) {
        (Some(v), Some(x)) => Ok((v, x)),
        _ => Err(i.error(function, "valueReferences or values is NULL")),
    }
}

macro_rules! getter {
    ($fname:ident, $cty:ty, $ty:expr, $read:expr) => {
        pub unsafe fn $fname<M: Fmi3Model>(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $cty,
            nValues: usize,
        ) -> fmi3Status {
            const F: &str = stringify!($fname);
            unsafe {
                with::<M>(instance, F, |i| {
                    let vrs = slice(valueReferences, nValueReferences);
                    let out = slice_mut(values, nValues);
                    match scalars(i, F, vrs, out, nValueReferences, nValues) {
                        Ok((vrs, out)) => i.get(F, $ty, vrs, out, $read),
                        Err(s) => s,
                    }
                })
            }
        }
    };
}

macro_rules! setter {
    ($fname:ident, $cty:ty, $ty:expr, $write:expr) => {
        pub unsafe fn $fname<M: Fmi3Model>(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $cty,
            nValues: usize,
        ) -> fmi3Status {
            const F: &str = stringify!($fname);
            unsafe {
                with::<M>(instance, F, |i| {
                    let vrs = slice(valueReferences, nValueReferences);
                    let vals = slice(values, nValues);
                    match scalars(i, F, vrs, vals, nValueReferences, nValues) {
                        Ok((vrs, vals)) => i.set(F, $ty, vrs, vals, $write),
                        Err(s) => s,
                    }
                })
            }
        }
    };
}

getter!(
    fmi3GetFloat64,
    fmi3Float64,
    Fmi3Type::Float64,
    |m: &M, vr| { Instance::<M>::float64(m, vr) }
);
getter!(fmi3GetInt32, fmi3Int32, Fmi3Type::Int32, |m: &M, vr| m
    .get_int32(vr));
getter!(
    fmi3GetInt64,
    fmi3Int64,
    Fmi3Type::Enumeration,
    |m: &M, vr| m.get_int32(vr).map(i64::from)
);
getter!(
    fmi3GetBoolean,
    fmi3Boolean,
    Fmi3Type::Boolean,
    |m: &M, vr| m.get_boolean(vr)
);
setter!(
    fmi3SetFloat64,
    fmi3Float64,
    Fmi3Type::Float64,
    |m: &mut M, vr, v| m.set_float64(vr, v)
);
setter!(
    fmi3SetInt32,
    fmi3Int32,
    Fmi3Type::Int32,
    |m: &mut M, vr, v| m.set_int32(vr, v)
);
setter!(
    fmi3SetInt64,
    fmi3Int64,
    Fmi3Type::Enumeration,
    |m: &mut M, vr, v: i64| {
        let code = i32::try_from(v).map_err(|_| format!("{v} is not a code of the enumeration"))?;
        m.set_int32(vr, code)
    }
);
setter!(
    fmi3SetBoolean,
    fmi3Boolean,
    Fmi3Type::Boolean,
    |m: &mut M, vr, v| m.set_boolean(vr, v)
);

/// A get or set of a type this FMU has no variables of: OK for no value references, else
/// the first one is refused (in the states the function is allowed in).
fn no_variables_of(
    i: &Instance<impl Fmi3Model>,
    function: &str,
    type_name: &str,
    set: bool,
    vrs: Option<&[u32]>,
) -> Status {
    let mask = if set {
        crate::instance::allowed::SET
    } else {
        crate::instance::allowed::GET
    };
    if let Err(s) = i.check(function, mask) {
        return s;
    }
    match vrs {
        Some([]) => Status::Ok,
        Some([vr, ..]) => i.error(
            function,
            &format!(
                "value reference {vr} is not a variable of type {type_name} (this FMU has none)"
            ),
        ),
        None => i.error(function, "valueReferences is NULL"),
    }
}

macro_rules! absent {
    ($(($get:ident, $set:ident, $cty:ty, $name:literal)),* $(,)?) => {$(
        pub unsafe fn $get<M: Fmi3Model>(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *mut $cty,
            _nValues: usize,
        ) -> fmi3Status {
            unsafe {
                with::<M>(instance, stringify!($get), |i| {
                    let vrs = slice(valueReferences, nValueReferences);
                    no_variables_of(i, stringify!($get), $name, false, vrs)
                })
            }
        }

        pub unsafe fn $set<M: Fmi3Model>(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *const $cty,
            _nValues: usize,
        ) -> fmi3Status {
            unsafe {
                with::<M>(instance, stringify!($set), |i| {
                    let vrs = slice(valueReferences, nValueReferences);
                    no_variables_of(i, stringify!($set), $name, true, vrs)
                })
            }
        }
    )*};
}

absent!(
    (fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, "Float32"),
    (fmi3GetInt8, fmi3SetInt8, fmi3Int8, "Int8"),
    (fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, "UInt8"),
    (fmi3GetInt16, fmi3SetInt16, fmi3Int16, "Int16"),
    (fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, "UInt16"),
    (fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, "UInt32"),
    (fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, "UInt64"),
    (fmi3GetString, fmi3SetString, fmi3String, "String"),
);

pub unsafe fn fmi3GetBinary<M: Fmi3Model>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    _values: *mut fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    unsafe {
        with::<M>(instance, "fmi3GetBinary", |i| {
            let vrs = slice(valueReferences, nValueReferences);
            no_variables_of(i, "fmi3GetBinary", "Binary", false, vrs)
        })
    }
}

pub unsafe fn fmi3SetBinary<M: Fmi3Model>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    _values: *const fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    unsafe {
        with::<M>(instance, "fmi3SetBinary", |i| {
            let vrs = slice(valueReferences, nValueReferences);
            no_variables_of(i, "fmi3SetBinary", "Binary", true, vrs)
        })
    }
}
