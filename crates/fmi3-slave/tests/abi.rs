//! src/abi.rs against the `fmi-sys` bindgen bindings of the FMI 3.0 headers: every type the
//! same Rust type (checked by the compiler: an identity function between the two), every
//! constant the same value, and every exported function of `export_fmi3!` the signature of
//! the header's `fmi3…TYPE` (on a tiny model).
#![allow(clippy::unwrap_used)]

use fmi3_slave::abi as ours;
use fmi_core::variables::{ModelInfo, Unit};
use fmi_core::{
    CoSimulation, Experiment, Interface, Log, Model, ModelExchange, StepReport, StepStop,
};
use fmi_sys::fmi3 as bindgen;

macro_rules! same_types {
    ($($t:ident),* $(,)?) => {
        $(
            #[allow(dead_code)]
            const _: fn(bindgen::$t) -> ours::$t = |x| x;
        )*
    };
}

same_types!(
    fmi3Instance,
    fmi3InstanceEnvironment,
    fmi3FMUState,
    fmi3ValueReference,
    fmi3Float32,
    fmi3Float64,
    fmi3Int8,
    fmi3UInt8,
    fmi3Int16,
    fmi3UInt16,
    fmi3Int32,
    fmi3UInt32,
    fmi3Int64,
    fmi3UInt64,
    fmi3Boolean,
    fmi3Char,
    fmi3String,
    fmi3Byte,
    fmi3Binary,
    fmi3Clock,
    fmi3Status,
    fmi3DependencyKind,
    fmi3IntervalQualifier,
    fmi3LogMessageCallback,
    fmi3ClockUpdateCallback,
    fmi3IntermediateUpdateCallback,
    fmi3LockPreemptionCallback,
    fmi3UnlockPreemptionCallback,
);

#[test]
fn constants_are_the_headers() {
    let pairs = [
        (ours::fmi3Status_fmi3OK, bindgen::fmi3Status_fmi3OK),
        (
            ours::fmi3Status_fmi3Warning,
            bindgen::fmi3Status_fmi3Warning,
        ),
        (
            ours::fmi3Status_fmi3Discard,
            bindgen::fmi3Status_fmi3Discard,
        ),
        (ours::fmi3Status_fmi3Error, bindgen::fmi3Status_fmi3Error),
        (ours::fmi3Status_fmi3Fatal, bindgen::fmi3Status_fmi3Fatal),
        (
            ours::fmi3DependencyKind_fmi3Independent,
            bindgen::fmi3DependencyKind_fmi3Independent,
        ),
        (
            ours::fmi3DependencyKind_fmi3Constant,
            bindgen::fmi3DependencyKind_fmi3Constant,
        ),
        (
            ours::fmi3DependencyKind_fmi3Fixed,
            bindgen::fmi3DependencyKind_fmi3Fixed,
        ),
        (
            ours::fmi3DependencyKind_fmi3Tunable,
            bindgen::fmi3DependencyKind_fmi3Tunable,
        ),
        (
            ours::fmi3DependencyKind_fmi3Discrete,
            bindgen::fmi3DependencyKind_fmi3Discrete,
        ),
        (
            ours::fmi3DependencyKind_fmi3Dependent,
            bindgen::fmi3DependencyKind_fmi3Dependent,
        ),
    ];
    for (a, b) in pairs {
        assert_eq!(a, b);
    }
}

fmi_core::variables! {
    impl Tiny;
    k: Float64(1.0) = 1, Parameter about("gain") => field(k);
    y: Float64 = 100, Output about("time times k") => get(|m| Ok(m.t * m.k));
}

static UNITS: [Unit; 0] = [];
static INFO: ModelInfo = ModelInfo {
    model_identifier: "Tiny",
    description: "test model",
    version: "0",
    variables: VARIABLES,
    units: &UNITS,
    default_experiment: (0.0, 1.0, 0.1),
    max_output_derivative_order: 0,
    events_description: "none",
    generation_tool: "fmi3-slave tests",
    provides_directional_derivative: false,
    model_exchange: None,
};

#[derive(Clone, Default)]
struct Tiny {
    k: f64,
    t: f64,
}

impl Model for Tiny {
    fn info() -> &'static ModelInfo {
        &INFO
    }
    fn new(_: Interface) -> Self {
        Self { k: 1.0, t: 0.0 }
    }
    fmi_core::variable_methods!();
    fn initialize(&mut self, experiment: &Experiment, _: Log) -> Result<(), String> {
        self.t = experiment.start_time;
        Ok(())
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn save(&self) -> Vec<u8> {
        fmi_core::checks::save_model_state(1, &(self.k, self.t))
    }
    fn restore(bytes: &[u8]) -> Result<Self, String> {
        let (k, t) = fmi_core::checks::restore_model_state(1, bytes)?;
        Ok(Self { k, t })
    }
}

impl CoSimulation for Tiny {
    fn do_step(&mut self, h: f64, _: StepStop, _: Log) -> Result<StepReport, String> {
        self.t += h;
        Ok(StepReport::REACHED)
    }
    fn set_input_derivative(&mut self, _: u32, _: i32, _: f64) -> Result<(), String> {
        Err("no inputs".into())
    }
    fn output_derivative(&self, _: u32, _: i32) -> Result<f64, String> {
        Err("none".into())
    }
}

impl ModelExchange for Tiny {}

fmi3_slave::export_fmi3!(Tiny);

/// Each export has the signature of the list, and the list the signature of the header's
/// function (the field of bindgen's dynamic-library struct): checked by the compiler.
macro_rules! same_signatures {
    ($(fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?;)*) => {
        #[allow(dead_code, unused_variables)]
        fn signatures(b: &bindgen::Fmi3Binding) {
            use std::ffi::c_char;
            use ours::*;
            $(
                let header: Option<unsafe extern "C" fn($($ty),*) $(-> $ret)?> =
                    b.$name.as_ref().ok().copied();
                let export: unsafe extern "C" fn($($ty),*) $(-> $ret)? = __fmi3_exports::$name;
            )*
        }

        #[test]
        fn every_function_of_the_header_is_exported() {
            let names = [$(stringify!($name)),*];
            assert_eq!(names.len(), fmi3_slave::FMI3_FUNCTIONS.len());
            assert_eq!(names.len(), 75);
        }
    };
}

fmi3_slave::fmi3_functions!(same_signatures);
