//! The one list of the 44 functions of the FMI 2.0 API, Co-Simulation and Model Exchange
//! ([`fmi2_functions!`], which `fmi2_slave::export_fmi2!` exports, the only symbols an FMU
//! binary exports), and the build-script helper of the cdylibs: on Linux the library is marked
//! `-z nodelete` (`dlclose` never unmaps it, so instances outlive a host's unload and reload of
//! the library).
//!
//! Call [`export_only_fmi2`] from the `build.rs` of the crate that builds the cdylib:
//! `cargo:rustc-cdylib-link-arg` applies only to the package whose build script prints it.

/// The 44 functions of the FMI 2.0 API (34 of Co-Simulation, 10 more of Model Exchange), the
/// one list of them: invokes
/// `callback! { fn name(arg: Type, …) -> Return; … }` with each signature, the types named as
/// in `fmi2Functions.h` (`fmi2Component`, `fmi2Real`, …, and `c_char`) and resolved where the
/// callback expands. It gives [`FMI2_FUNCTIONS`] here and the `#[no_mangle]` exports of
/// `fmi2_slave::export_fmi2!`.
#[macro_export]
macro_rules! fmi2_functions {
    ($($callback:tt)+) => {
        $($callback)+! {
        fn fmi2GetTypesPlatform() -> *const c_char;
        fn fmi2GetVersion() -> *const c_char;
        fn fmi2Instantiate(
            instanceName: fmi2String,
            fmuType: fmi2Type,
            fmuGUID: fmi2String,
            fmuResourceLocation: fmi2String,
            functions: *const fmi2CallbackFunctions,
            visible: fmi2Boolean,
            loggingOn: fmi2Boolean,
        ) -> fmi2Component;
        fn fmi2FreeInstance(c: fmi2Component);
        fn fmi2SetDebugLogging(
            c: fmi2Component,
            loggingOn: fmi2Boolean,
            nCategories: usize,
            categories: *const fmi2String,
        ) -> fmi2Status;
        fn fmi2SetupExperiment(
            c: fmi2Component,
            toleranceDefined: fmi2Boolean,
            tolerance: fmi2Real,
            startTime: fmi2Real,
            stopTimeDefined: fmi2Boolean,
            stopTime: fmi2Real,
        ) -> fmi2Status;
        fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status;
        fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status;
        fn fmi2Terminate(c: fmi2Component) -> fmi2Status;
        fn fmi2Reset(c: fmi2Component) -> fmi2Status;
        fn fmi2GetString(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2String,
        ) -> fmi2Status;
        fn fmi2SetString(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2String,
        ) -> fmi2Status;
        fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
        fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status;
        fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
        fn fmi2SerializedFMUstateSize(
            c: fmi2Component,
            FMUstate: fmi2FMUstate,
            size: *mut usize,
        ) -> fmi2Status;
        fn fmi2SerializeFMUstate(
            c: fmi2Component,
            FMUstate: fmi2FMUstate,
            serializedState: *mut fmi2Byte,
            size: usize,
        ) -> fmi2Status;
        fn fmi2DeSerializeFMUstate(
            c: fmi2Component,
            serializedState: *const fmi2Byte,
            size: usize,
            FMUstate: *mut fmi2FMUstate,
        ) -> fmi2Status;
        fn fmi2GetDirectionalDerivative(
            c: fmi2Component,
            vUnknown_ref: *const fmi2ValueReference,
            nUnknown: usize,
            vKnown_ref: *const fmi2ValueReference,
            nKnown: usize,
            dvKnown: *const fmi2Real,
            dvUnknown: *mut fmi2Real,
        ) -> fmi2Status;
        fn fmi2SetRealInputDerivatives(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            order: *const fmi2Integer,
            value: *const fmi2Real,
        ) -> fmi2Status;
        fn fmi2GetRealOutputDerivatives(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            order: *const fmi2Integer,
            value: *mut fmi2Real,
        ) -> fmi2Status;
        fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status;
        fn fmi2NewDiscreteStates(c: fmi2Component, eventInfo: *mut fmi2EventInfo) -> fmi2Status;
        fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status;
        fn fmi2CompletedIntegratorStep(
            c: fmi2Component,
            noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
            enterEventMode: *mut fmi2Boolean,
            terminateSimulation: *mut fmi2Boolean,
        ) -> fmi2Status;
        fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status;
        fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status;
        fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status;
        fn fmi2GetEventIndicators(
            c: fmi2Component,
            eventIndicators: *mut fmi2Real,
            ni: usize,
        ) -> fmi2Status;
        fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status;
        fn fmi2GetNominalsOfContinuousStates(
            c: fmi2Component,
            x_nominal: *mut fmi2Real,
            nx: usize,
        ) -> fmi2Status;
        fn fmi2DoStep(
            c: fmi2Component,
            currentCommunicationPoint: fmi2Real,
            communicationStepSize: fmi2Real,
            noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
        ) -> fmi2Status;
        fn fmi2CancelStep(c: fmi2Component) -> fmi2Status;
        fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status;
        fn fmi2GetRealStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2Real,
        ) -> fmi2Status;
        fn fmi2GetIntegerStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2Integer,
        ) -> fmi2Status;
        fn fmi2GetBooleanStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2Boolean,
        ) -> fmi2Status;
        fn fmi2GetStringStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2String,
        ) -> fmi2Status;
        fn fmi2GetReal(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2Real,
        ) -> fmi2Status;
        fn fmi2GetInteger(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2Integer,
        ) -> fmi2Status;
        fn fmi2GetBoolean(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2Boolean,
        ) -> fmi2Status;
        fn fmi2SetReal(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2Real,
        ) -> fmi2Status;
        fn fmi2SetInteger(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2Integer,
        ) -> fmi2Status;
        fn fmi2SetBoolean(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2Boolean,
        ) -> fmi2Status;
        }
    };
}

macro_rules! names {
    ($(fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?;)*) => {
        /// The FMI 2.0 Co-Simulation functions a slave exports ([`fmi2_functions!`]).
        pub const FMI2_FUNCTIONS: &[&str] = &[$(stringify!($name)),*];
    };
}

fmi2_functions!(names);

/// Prints the cargo directives of an FMU cdylib's link. The exports need none: rustc exports
/// exactly the `#[no_mangle]` functions of the dependency graph (on Linux through its own
/// version script, on Windows through its own `.def` file), which are the 44
/// [`FMI2_FUNCTIONS`] of `fmi2_slave::export_fmi2!` as long as no dependency brings one of its
/// own (fmi2-slave declares the C types itself, `fmi2_slave::abi`, for that reason); the
/// tests check the export table of every packed binary. On Linux the library is marked
/// `-z nodelete`.
pub fn export_only_fmi2() {
    let target_os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if target_os == "linux" {
        // Never unmapped: a host that dlcloses and reloads the library while instances
        // are alive (ecos) finds the same statics (the live-instance registry).
        println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
    }
    println!("cargo:rerun-if-changed=build.rs");
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_44_functions_are_listed_once() {
        assert_eq!(super::FMI2_FUNCTIONS.len(), 44);
        let mut names = super::FMI2_FUNCTIONS.to_vec();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 44);
    }
}
