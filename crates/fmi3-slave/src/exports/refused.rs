//! The functions of what this FMU does not provide (yet): Co-Simulation's event mode, clocks,
//! configuration mode, Scheduled Execution, per-element dependencies. Each refuses with
//! fmi3Error and a message naming what is missing, and changes nothing.

use super::*;

/// Why a Co-Simulation instance refuses the event-mode functions.
pub(super) const NO_EVENT_MODE: &str =
    "this FMU has no event mode yet (hasEventMode=\"false\"): events are handled inside fmi3DoStep";
const NO_CLOCKS: &str = "this FMU has no clocks";
const NO_CONFIGURATION: &str = "this FMU has no structural parameters (no configuration mode)";
const NO_DEPENDENCIES: &str = "not provided (providesPerElementDependencies=\"false\"): \
     <ModelStructure> lists the unknowns without their dependencies";

macro_rules! refused {
    ($(fn $name:ident($($arg:ident: $ty:ty),* $(,)?) => $why:expr;)*) => {$(
        pub unsafe fn $name<M: Fmi3Model>(instance: fmi3Instance, $(_: $ty),*) -> fmi3Status {
            unsafe { with::<M>(instance, stringify!($name), |i| i.refuse(stringify!($name), $why)) }
        }
    )*};
}

refused! {
    fn fmi3EnterStepMode() => NO_EVENT_MODE;
    fn fmi3EvaluateDiscreteStates() => NO_CLOCKS;
    fn fmi3GetClock(a: *const fmi3ValueReference, n: usize, v: *mut fmi3Clock) => NO_CLOCKS;
    fn fmi3SetClock(a: *const fmi3ValueReference, n: usize, v: *const fmi3Clock) => NO_CLOCKS;
    fn fmi3GetIntervalDecimal(
        a: *const fmi3ValueReference,
        n: usize,
        v: *mut fmi3Float64,
        q: *mut fmi3IntervalQualifier,
    ) => NO_CLOCKS;
    fn fmi3GetIntervalFraction(
        a: *const fmi3ValueReference,
        n: usize,
        c: *mut fmi3UInt64,
        r: *mut fmi3UInt64,
        q: *mut fmi3IntervalQualifier,
    ) => NO_CLOCKS;
    fn fmi3GetShiftDecimal(a: *const fmi3ValueReference, n: usize, v: *mut fmi3Float64)
        => NO_CLOCKS;
    fn fmi3GetShiftFraction(
        a: *const fmi3ValueReference,
        n: usize,
        c: *mut fmi3UInt64,
        r: *mut fmi3UInt64,
    ) => NO_CLOCKS;
    fn fmi3SetIntervalDecimal(a: *const fmi3ValueReference, n: usize, v: *const fmi3Float64)
        => NO_CLOCKS;
    fn fmi3SetIntervalFraction(
        a: *const fmi3ValueReference,
        n: usize,
        c: *const fmi3UInt64,
        r: *const fmi3UInt64,
    ) => NO_CLOCKS;
    fn fmi3SetShiftDecimal(a: *const fmi3ValueReference, n: usize, v: *const fmi3Float64)
        => NO_CLOCKS;
    fn fmi3SetShiftFraction(
        a: *const fmi3ValueReference,
        n: usize,
        c: *const fmi3UInt64,
        r: *const fmi3UInt64,
    ) => NO_CLOCKS;
    fn fmi3ActivateModelPartition(c: fmi3ValueReference, t: fmi3Float64) => NO_CLOCKS;
    fn fmi3EnterConfigurationMode() => NO_CONFIGURATION;
    fn fmi3ExitConfigurationMode() => NO_CONFIGURATION;
    fn fmi3GetNumberOfVariableDependencies(vr: fmi3ValueReference, n: *mut usize)
        => NO_DEPENDENCIES;
    fn fmi3GetVariableDependencies(
        d: fmi3ValueReference,
        e: *mut usize,
        i: *mut fmi3ValueReference,
        x: *mut usize,
        k: *mut fmi3DependencyKind,
        n: usize,
    ) => NO_DEPENDENCIES;
}
