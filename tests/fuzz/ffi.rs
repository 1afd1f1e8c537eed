//! Loading a built FMU and calling its 44 fmi2 functions (34 Co-Simulation and common ones,
//! 10 of Model Exchange) through raw `extern "C"` function pointers (dlopen with
//! `libloading`), plus the host's logger callback.
//!
//! Nothing here uses the FMU's own Rust types: the C API is declared again from the FMI 2.0
//! headers (`fmi2FunctionTypes.h`, `fmi2TypesPlatform.h`), as any C host would.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::schema::{Causality, ScalarVariableElement, Variability};
use fmi::traits::FmiImport;

/// fmi2Component.
pub type Component = *mut c_void;
/// fmi2FMUstate.
pub type FmuState = *mut c_void;
/// fmi2Status (an `int`-sized C enum).
pub type Status = c_int;

/// fmi2OK .. fmi2Fatal.
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

/// fmi2Type: fmi2ModelExchange = 0, fmi2CoSimulation = 1.
pub const CO_SIMULATION: c_int = 1;

/// fmi2StatusKind.
pub const DO_STEP_STATUS: c_int = 0;
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
pub const TERMINATED: c_int = 3;

/// The name of a status code.
pub fn status_name(s: Status) -> String {
    match s {
        OK => "fmi2OK".into(),
        WARNING => "fmi2Warning".into(),
        DISCARD => "fmi2Discard".into(),
        ERROR => "fmi2Error".into(),
        FATAL => "fmi2Fatal".into(),
        other => format!("<invalid status {other}>"),
    }
}

/// The logger callback as this host declares it.
///
/// FMI 2.0 declares `fmi2CallbackLogger` C-variadic:
/// `void logger(env, instanceName, status, category, const char* message, ...)`, and stable
/// Rust cannot define a C-variadic function. The FMUs of this project always call it as
/// `logger(env, name, status, category, "%s", text)`: exactly one variadic argument, a pointer.
/// On x86-64 System V (the only platform this test runs on, see the `cfg` in fuzz_fmi.rs) a
/// variadic call passes its arguments in the same registers as a non-variadic call with the
/// same parameter list (rdi, rsi, rdx, rcx, r8, r9 for the six integer/pointer arguments; the
/// extra AL register, the number of vector registers used, is ignored by a non-variadic
/// callee), so this six-parameter, non-variadic function reads `text` from r9 correctly.
/// When the format is not exactly `"%s"`, the sixth argument is not read (it may not exist)
/// and the format itself is recorded.
pub type LoggerFn = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    Status,
    *const c_char,
    *const c_char,
    *const c_char,
);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub component_environment: *mut c_void,
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

unsafe extern "C" fn host_calloc(n: usize, size: usize) -> *mut c_void {
    // SAFETY: libc calloc accepts any sizes (returns NULL on overflow).
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn host_free(p: *mut c_void) {
    // SAFETY: p was returned by host_calloc (or is NULL).
    unsafe { free(p) }
}

impl CallbackFunctions {
    /// Callbacks with this host's logger and `env` as the component environment.
    pub fn new(logger: bool, env: *mut c_void) -> Self {
        Self {
            logger: if logger { Some(host_logger) } else { None },
            allocate_memory: Some(host_calloc),
            free_memory: Some(host_free),
            step_finished: None,
            component_environment: env,
        }
    }
}

/// Messages of one instance, kept as counts per status plus the first few texts (a long step
/// with logEvents on may log thousands of events).
#[derive(Debug, Default)]
pub struct LogData {
    /// Messages per status 0..=4; index 5 counts invalid status codes.
    pub counts: [u64; 6],
    /// The first messages since the last drain: (status, category, text).
    pub texts: Vec<(Status, String, String)>,
}

/// What the logger records for one instance: `componentEnvironment` points at one of these.
#[derive(Debug, Default)]
pub struct LogRecord {
    pub data: Mutex<LogData>,
}

impl LogRecord {
    /// Takes everything recorded since the last call.
    pub fn drain(&self) -> LogData {
        match self.data.lock() {
            Ok(mut g) => std::mem::take(&mut *g),
            Err(p) => std::mem::take(&mut *p.into_inner()),
        }
    }
}

/// Messages that arrived with a NULL componentEnvironment.
pub static ORPHAN_MESSAGES: Mutex<u64> = Mutex::new(0);

const KEPT_TEXTS: usize = 6;

unsafe fn c_text(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The host logger (see [`LoggerFn`] for the calling-convention assumption). It never panics
/// into the FMU: everything runs inside `catch_unwind` and lock poisoning is ignored.
unsafe extern "C" fn host_logger(
    env: *mut c_void,
    _instance_name: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
    arg: *const c_char,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if env.is_null() {
            if let Ok(mut n) = ORPHAN_MESSAGES.lock() {
                *n += 1;
            }
            return;
        }
        // SAFETY: env is the LogRecord this host passed as componentEnvironment; it outlives
        // the instance (freed only after fmi2FreeInstance).
        let rec = unsafe { &*(env as *const LogRecord) };
        let Ok(mut g) = rec.data.lock() else {
            return;
        };
        let idx = if (0..=4).contains(&status) {
            status as usize
        } else {
            5
        };
        g.counts[idx] += 1;
        if g.texts.len() < KEPT_TEXTS {
            // SAFETY: NUL-terminated strings from the FMU; `arg` is read only for "%s".
            let (cat, fmt) = unsafe { (c_text(category), c_text(message)) };
            let text = if fmt == "%s" {
                // SAFETY: see LoggerFn: the sixth argument is the "%s" string.
                unsafe { c_text(arg) }
            } else {
                format!("<format {fmt:?}>")
            };
            g.texts.push((status, cat, text));
        }
    }));
}

pub type FnInstantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    c_int,
    c_int,
) -> Component;
pub type FnFreeInstance = unsafe extern "C" fn(Component);
pub type FnSetDebugLogging =
    unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> Status;
pub type FnSetupExperiment = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status;
pub type FnComponent = unsafe extern "C" fn(Component) -> Status;
pub type FnGetReal = unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status;
pub type FnGetInt = unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> Status;
pub type FnGetString =
    unsafe extern "C" fn(Component, *const u32, usize, *mut *const c_char) -> Status;
pub type FnSetReal = unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status;
pub type FnSetInt = unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> Status;
pub type FnSetString =
    unsafe extern "C" fn(Component, *const u32, usize, *const *const c_char) -> Status;
pub type FnStatePtr = unsafe extern "C" fn(Component, *mut FmuState) -> Status;
pub type FnSetState = unsafe extern "C" fn(Component, FmuState) -> Status;
pub type FnStateSize = unsafe extern "C" fn(Component, FmuState, *mut usize) -> Status;
pub type FnSerialize = unsafe extern "C" fn(Component, FmuState, *mut c_char, usize) -> Status;
pub type FnDeserialize =
    unsafe extern "C" fn(Component, *const c_char, usize, *mut FmuState) -> Status;
pub type FnDirectionalDerivative = unsafe extern "C" fn(
    Component,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    *mut f64,
) -> Status;
pub type FnInputDerivatives =
    unsafe extern "C" fn(Component, *const u32, usize, *const c_int, *const f64) -> Status;
pub type FnOutputDerivatives =
    unsafe extern "C" fn(Component, *const u32, usize, *const c_int, *mut f64) -> Status;
pub type FnDoStep = unsafe extern "C" fn(Component, f64, f64, c_int) -> Status;
pub type FnGetIntStatus = unsafe extern "C" fn(Component, c_int, *mut c_int) -> Status;
pub type FnGetRealStatus = unsafe extern "C" fn(Component, c_int, *mut f64) -> Status;
pub type FnGetStringStatus = unsafe extern "C" fn(Component, c_int, *mut *const c_char) -> Status;
pub type FnString = unsafe extern "C" fn() -> *const c_char;
pub type FnNewDiscreteStates = unsafe extern "C" fn(Component, *mut EventInfo) -> Status;
pub type FnCompletedIntegratorStep =
    unsafe extern "C" fn(Component, c_int, *mut c_int, *mut c_int) -> Status;
pub type FnSetTime = unsafe extern "C" fn(Component, f64) -> Status;
pub type FnSetStates = unsafe extern "C" fn(Component, *const f64, usize) -> Status;
pub type FnGetArray = unsafe extern "C" fn(Component, *mut f64, usize) -> Status;

/// fmi2EventInfo.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

impl EventInfo {
    /// Values no FMU writes (a field left unwritten shows).
    pub fn poisoned() -> Self {
        Self {
            new_discrete_states_needed: -7,
            terminate_simulation: -7,
            nominals_of_continuous_states_changed: -7,
            values_of_continuous_states_changed: -7,
            next_event_time_defined: -7,
            next_event_time: f64::NAN,
        }
    }
}

/// The 44 functions of FMI 2.0 (Co-Simulation, the common ones, Model Exchange).
#[allow(non_snake_case)]
pub struct Fns {
    pub GetTypesPlatform: FnString,
    pub GetVersion: FnString,
    pub SetDebugLogging: FnSetDebugLogging,
    pub Instantiate: FnInstantiate,
    pub FreeInstance: FnFreeInstance,
    pub SetupExperiment: FnSetupExperiment,
    pub EnterInitializationMode: FnComponent,
    pub ExitInitializationMode: FnComponent,
    pub Terminate: FnComponent,
    pub Reset: FnComponent,
    pub GetReal: FnGetReal,
    pub GetInteger: FnGetInt,
    pub GetBoolean: FnGetInt,
    pub GetString: FnGetString,
    pub SetReal: FnSetReal,
    pub SetInteger: FnSetInt,
    pub SetBoolean: FnSetInt,
    pub SetString: FnSetString,
    pub GetFMUstate: FnStatePtr,
    pub SetFMUstate: FnSetState,
    pub FreeFMUstate: FnStatePtr,
    pub SerializedFMUstateSize: FnStateSize,
    pub SerializeFMUstate: FnSerialize,
    pub DeSerializeFMUstate: FnDeserialize,
    pub GetDirectionalDerivative: FnDirectionalDerivative,
    pub SetRealInputDerivatives: FnInputDerivatives,
    pub GetRealOutputDerivatives: FnOutputDerivatives,
    pub DoStep: FnDoStep,
    pub CancelStep: FnComponent,
    pub GetStatus: FnGetIntStatus,
    pub GetRealStatus: FnGetRealStatus,
    pub GetIntegerStatus: FnGetIntStatus,
    pub GetBooleanStatus: FnGetIntStatus,
    pub GetStringStatus: FnGetStringStatus,
    pub EnterEventMode: FnComponent,
    pub NewDiscreteStates: FnNewDiscreteStates,
    pub EnterContinuousTimeMode: FnComponent,
    pub CompletedIntegratorStep: FnCompletedIntegratorStep,
    pub SetTime: FnSetTime,
    pub SetContinuousStates: FnSetStates,
    pub GetDerivatives: FnGetArray,
    pub GetEventIndicators: FnGetArray,
    pub GetContinuousStates: FnGetArray,
    pub GetNominalsOfContinuousStates: FnGetArray,
}

/// Base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    Other,
}

/// Causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Caus {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Other,
}

/// One ScalarVariable of modelDescription.xml.
#[derive(Debug, Clone)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub ty: Ty,
    pub causality: Caus,
    pub variability: String,
    /// Start value (Real, Integer or Boolean as f64).
    pub start: Option<f64>,
}

/// One loaded FMU: its archive unpacked, modelDescription.xml read, the library dlopen'ed.
pub struct Fmu {
    pub name: String,
    pub guid: String,
    pub vars: Vec<Var>,
    pub max_output_derivative_order: u32,
    /// The LogCategories of modelDescription.xml.
    pub log_categories: Vec<String>,
    /// modelDescription.xml declares `<ModelExchange>` too.
    pub model_exchange: bool,
    /// Continuous states (`<Derivatives>` of the ModelStructure) and event indicators.
    pub nx: usize,
    pub ni: usize,
    /// providesDirectionalDerivative of the Co-Simulation and the Model Exchange element.
    pub directional: (bool, bool),
    /// Value references of the continuous states and of their derivatives (`derivative=`).
    pub states: Vec<u32>,
    pub derivatives: Vec<u32>,
    pub f: Fns,
    // Field order: the library is unloaded before the unpacked files are removed.
    _lib: libloading::Library,
    _import: Fmi2Import,
}

impl Fmu {
    /// The variables with `causality` and type `ty`.
    pub fn select(&self, causality: Caus, ty: Ty) -> Vec<&Var> {
        self.vars
            .iter()
            .filter(|v| v.causality == causality && v.ty == ty)
            .collect()
    }

    /// The variable named `name`.
    pub fn var(&self, name: &str) -> Option<&Var> {
        self.vars.iter().find(|v| v.name == name)
    }

    /// The variable with value reference `vr` and type `ty`.
    pub fn by_vr(&self, vr: u32, ty: Ty) -> Option<&Var> {
        self.vars.iter().find(|v| v.vr == vr && v.ty == ty)
    }
}

/// The target directory: `CARGO_TARGET_DIR` (run time, then build time) or `<repo>/target`.
pub fn target_dir() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .or_else(|| option_env!("CARGO_TARGET_DIR").map(PathBuf::from))
        .unwrap_or_else(|| manifest.join("target"));
    if dir.is_absolute() {
        dir
    } else {
        manifest.join(dir)
    }
}

/// `<target>/fmu/<name>.fmu`, or a panic saying how to build it.
pub fn fmu_path(name: &str) -> PathBuf {
    let p = target_dir().join("fmu").join(format!("{name}.fmu"));
    if !p.is_file() {
        panic!(
            "the built FMU is missing: {} does not exist.\n\
             Build it first with `scripts/build-fmu --host-only` (from {}; with the same \
             CARGO_TARGET_DIR), then run `cargo test --release --test fuzz_fmi` again.",
            p.display(),
            env!("CARGO_MANIFEST_DIR")
        );
    }
    p
}

/// Unpacks, parses and dlopens `<target>/fmu/<name>.fmu`.
pub fn load(name: &str) -> Fmu {
    let path = fmu_path(name);
    let import: Fmi2Import = fmi::import::from_path(&path)
        .unwrap_or_else(|e| panic!("cannot unpack {}: {e}", path.display()));
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0", "{name}: fmiVersion");
    let cs = md
        .co_simulation
        .as_ref()
        .unwrap_or_else(|| panic!("{name}: modelDescription.xml declares no <CoSimulation>"));
    let identifier = cs.model_identifier.clone();
    let max_output_derivative_order = cs.max_output_derivative_order.unwrap_or(0);
    let guid = md.guid.clone();
    let log_categories = md
        .log_categories
        .as_ref()
        .map(|c| c.categories.iter().map(|c| c.name.clone()).collect())
        .unwrap_or_default();
    let all: Vec<_> = md.get_model_variables().collect();
    let (mut states, mut derivatives) = (Vec::new(), Vec::new());
    for v in &all {
        if let ScalarVariableElement::Real(r) = &v.elem {
            if let Some(index) = r.derivative {
                let state = all
                    .get(index as usize - 1)
                    .unwrap_or_else(|| panic!("{name}: derivative={index} is no variable"));
                states.push(state.value_reference);
                derivatives.push(v.value_reference);
            }
        }
    }
    let directional = (
        md.co_simulation
            .as_ref()
            .and_then(|c| c.provides_directional_derivative)
            .unwrap_or(false),
        md.model_exchange
            .as_ref()
            .and_then(|c| c.provides_directional_derivative)
            .unwrap_or(false),
    );
    let vars = all
        .iter()
        .map(|v| {
            let (ty, start) = match &v.elem {
                ScalarVariableElement::Real(r) => (Ty::Real, r.start),
                ScalarVariableElement::Integer(i) => (Ty::Integer, i.start.map(f64::from)),
                ScalarVariableElement::Boolean(b) => {
                    (Ty::Boolean, b.start.map(|b| f64::from(u8::from(b))))
                }
                _ => (Ty::Other, None),
            };
            let causality = match v.causality {
                Causality::Parameter => Caus::Parameter,
                Causality::CalculatedParameter => Caus::CalculatedParameter,
                Causality::Input => Caus::Input,
                Causality::Output => Caus::Output,
                _ => Caus::Other,
            };
            let variability = match v.variability.unwrap_or_default() {
                Variability::Constant => "constant",
                Variability::Fixed => "fixed",
                Variability::Tunable => "tunable",
                Variability::Discrete => "discrete",
                Variability::Continuous => "continuous",
            }
            .to_string();
            Var {
                name: v.name.clone(),
                vr: v.value_reference,
                ty,
                causality,
                variability,
                start,
            }
        })
        .collect::<Vec<_>>();
    assert!(!vars.is_empty(), "{name}: no variables");
    let so = import.archive_path().join(
        import
            .shared_lib_path(&identifier)
            .unwrap_or_else(|e| panic!("{name}: no binary for this platform: {e}")),
    );
    // SAFETY: loading the FMU's shared library runs its initializers; it is the code under test.
    let lib = unsafe { libloading::Library::new(&so) }
        .unwrap_or_else(|e| panic!("cannot dlopen {}: {e}", so.display()));
    macro_rules! sym {
        ($n:literal) => {{
            // SAFETY: the symbol has the FMI 2.0 prototype declared by the field's type.
            let s = unsafe { lib.get(concat!($n, "\0").as_bytes()) }
                .unwrap_or_else(|e| panic!("{}: symbol {} is missing: {e}", name, $n));
            *s
        }};
    }
    let f = Fns {
        GetTypesPlatform: sym!("fmi2GetTypesPlatform"),
        GetVersion: sym!("fmi2GetVersion"),
        SetDebugLogging: sym!("fmi2SetDebugLogging"),
        Instantiate: sym!("fmi2Instantiate"),
        FreeInstance: sym!("fmi2FreeInstance"),
        SetupExperiment: sym!("fmi2SetupExperiment"),
        EnterInitializationMode: sym!("fmi2EnterInitializationMode"),
        ExitInitializationMode: sym!("fmi2ExitInitializationMode"),
        Terminate: sym!("fmi2Terminate"),
        Reset: sym!("fmi2Reset"),
        GetReal: sym!("fmi2GetReal"),
        GetInteger: sym!("fmi2GetInteger"),
        GetBoolean: sym!("fmi2GetBoolean"),
        GetString: sym!("fmi2GetString"),
        SetReal: sym!("fmi2SetReal"),
        SetInteger: sym!("fmi2SetInteger"),
        SetBoolean: sym!("fmi2SetBoolean"),
        SetString: sym!("fmi2SetString"),
        GetFMUstate: sym!("fmi2GetFMUstate"),
        SetFMUstate: sym!("fmi2SetFMUstate"),
        FreeFMUstate: sym!("fmi2FreeFMUstate"),
        SerializedFMUstateSize: sym!("fmi2SerializedFMUstateSize"),
        SerializeFMUstate: sym!("fmi2SerializeFMUstate"),
        DeSerializeFMUstate: sym!("fmi2DeSerializeFMUstate"),
        GetDirectionalDerivative: sym!("fmi2GetDirectionalDerivative"),
        SetRealInputDerivatives: sym!("fmi2SetRealInputDerivatives"),
        GetRealOutputDerivatives: sym!("fmi2GetRealOutputDerivatives"),
        DoStep: sym!("fmi2DoStep"),
        CancelStep: sym!("fmi2CancelStep"),
        GetStatus: sym!("fmi2GetStatus"),
        GetRealStatus: sym!("fmi2GetRealStatus"),
        GetIntegerStatus: sym!("fmi2GetIntegerStatus"),
        GetBooleanStatus: sym!("fmi2GetBooleanStatus"),
        GetStringStatus: sym!("fmi2GetStringStatus"),
        EnterEventMode: sym!("fmi2EnterEventMode"),
        NewDiscreteStates: sym!("fmi2NewDiscreteStates"),
        EnterContinuousTimeMode: sym!("fmi2EnterContinuousTimeMode"),
        CompletedIntegratorStep: sym!("fmi2CompletedIntegratorStep"),
        SetTime: sym!("fmi2SetTime"),
        SetContinuousStates: sym!("fmi2SetContinuousStates"),
        GetDerivatives: sym!("fmi2GetDerivatives"),
        GetEventIndicators: sym!("fmi2GetEventIndicators"),
        GetContinuousStates: sym!("fmi2GetContinuousStates"),
        GetNominalsOfContinuousStates: sym!("fmi2GetNominalsOfContinuousStates"),
    };
    Fmu {
        name: identifier,
        guid,
        vars,
        max_output_derivative_order,
        log_categories,
        model_exchange: md.model_exchange.is_some(),
        nx: md.num_states(),
        ni: md.num_event_indicators(),
        directional,
        states,
        derivatives,
        f,
        _lib: lib,
        _import: import,
    }
}
