//! src/abi.rs against the `fmi-sys` bindgen bindings of the FMI 2.0 headers: every type the
//! same Rust type (checked by the compiler: an identity function between the two), every
//! constant the same value, `fmi2CallbackFunctions` the same layout.

use std::mem::{align_of, offset_of, size_of};

use fmi2_slave::abi as ours;
use fmi_sys::fmi2 as bindgen;

macro_rules! same_types {
    ($($t:ident),* $(,)?) => {
        $(
            #[allow(dead_code)]
            const _: fn(bindgen::$t) -> ours::$t = |x| x;
        )*
    };
}

same_types!(
    fmi2Component,
    fmi2ComponentEnvironment,
    fmi2FMUstate,
    fmi2ValueReference,
    fmi2Real,
    fmi2Integer,
    fmi2Boolean,
    fmi2Char,
    fmi2String,
    fmi2Byte,
    fmi2Status,
    fmi2Type,
    fmi2StatusKind,
    fmi2CallbackLogger,
    fmi2CallbackAllocateMemory,
    fmi2CallbackFreeMemory,
    fmi2StepFinished,
);

#[test]
fn constants_are_the_headers() {
    assert_eq!(ours::fmi2True as u32, bindgen::fmi2True);
    assert_eq!(ours::fmi2False as u32, bindgen::fmi2False);
    let pairs = [
        (ours::fmi2Status_fmi2OK, bindgen::fmi2Status_fmi2OK),
        (
            ours::fmi2Status_fmi2Warning,
            bindgen::fmi2Status_fmi2Warning,
        ),
        (
            ours::fmi2Status_fmi2Discard,
            bindgen::fmi2Status_fmi2Discard,
        ),
        (ours::fmi2Status_fmi2Error, bindgen::fmi2Status_fmi2Error),
        (ours::fmi2Status_fmi2Fatal, bindgen::fmi2Status_fmi2Fatal),
        (
            ours::fmi2Status_fmi2Pending,
            bindgen::fmi2Status_fmi2Pending,
        ),
        (
            ours::fmi2Type_fmi2ModelExchange,
            bindgen::fmi2Type_fmi2ModelExchange,
        ),
        (
            ours::fmi2Type_fmi2CoSimulation,
            bindgen::fmi2Type_fmi2CoSimulation,
        ),
        (
            ours::fmi2StatusKind_fmi2DoStepStatus,
            bindgen::fmi2StatusKind_fmi2DoStepStatus,
        ),
        (
            ours::fmi2StatusKind_fmi2PendingStatus,
            bindgen::fmi2StatusKind_fmi2PendingStatus,
        ),
        (
            ours::fmi2StatusKind_fmi2LastSuccessfulTime,
            bindgen::fmi2StatusKind_fmi2LastSuccessfulTime,
        ),
        (
            ours::fmi2StatusKind_fmi2Terminated,
            bindgen::fmi2StatusKind_fmi2Terminated,
        ),
    ];
    for (i, (a, b)) in pairs.into_iter().enumerate() {
        assert_eq!(a, b, "constant {i}");
    }
}

#[test]
fn callback_struct_has_the_headers_layout() {
    use bindgen::fmi2CallbackFunctions as B;
    use ours::fmi2CallbackFunctions as O;
    assert_eq!(size_of::<O>(), size_of::<B>());
    assert_eq!(align_of::<O>(), align_of::<B>());
    assert_eq!(offset_of!(O, logger), offset_of!(B, logger));
    assert_eq!(offset_of!(O, allocateMemory), offset_of!(B, allocateMemory));
    assert_eq!(offset_of!(O, freeMemory), offset_of!(B, freeMemory));
    assert_eq!(offset_of!(O, stepFinished), offset_of!(B, stepFinished));
    assert_eq!(
        offset_of!(O, componentEnvironment),
        offset_of!(B, componentEnvironment)
    );
}

#[test]
fn event_info_has_the_headers_layout() {
    use bindgen::fmi2EventInfo as B;
    use ours::fmi2EventInfo as O;
    assert_eq!(size_of::<O>(), size_of::<B>());
    assert_eq!(align_of::<O>(), align_of::<B>());
    assert_eq!(
        offset_of!(O, newDiscreteStatesNeeded),
        offset_of!(B, newDiscreteStatesNeeded)
    );
    assert_eq!(
        offset_of!(O, terminateSimulation),
        offset_of!(B, terminateSimulation)
    );
    assert_eq!(
        offset_of!(O, nominalsOfContinuousStatesChanged),
        offset_of!(B, nominalsOfContinuousStatesChanged)
    );
    assert_eq!(
        offset_of!(O, valuesOfContinuousStatesChanged),
        offset_of!(B, valuesOfContinuousStatesChanged)
    );
    assert_eq!(
        offset_of!(O, nextEventTimeDefined),
        offset_of!(B, nextEventTimeDefined)
    );
    assert_eq!(offset_of!(O, nextEventTime), offset_of!(B, nextEventTime));
}
