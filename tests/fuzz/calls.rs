//! The calls of a fuzzed sequence and the proptest strategies generating them.
//!
//! A call names its arguments by *selectors* (the last instance created, the k-th value
//! reference among the inputs, the current communication point, ...) that the executor
//! resolves against the sequence's state at run time. So proptest can delete or simplify any
//! call of a failing sequence and the rest still means something: that is what makes the
//! shrunk sequences minimal and readable.
//!
//! This file holds the vocabulary (the calls and their argument selectors); the value pools
//! and the proptest strategies are in `strategies`.

mod model_exchange;
mod strategies;

pub use model_exchange::{Len, MeCall, StatesSel, TimeSel};
pub use strategies::sequence;

/// Which of the two FMUs of a sequence a call goes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lib {
    /// The FMU under test.
    Primary,
    /// A second FMU (another model) loaded in the same process.
    Other,
}

/// The fmi2Component argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The last instance created in this library (still live).
    Last,
    /// The k-th live instance of this library (modulo the count).
    Live(u8),
    /// NULL.
    Null,
    /// A pointer freed by fmi2FreeInstance earlier in the sequence (any library).
    Freed(u8),
    /// A live instance of the other library.
    Foreign(u8),
    /// A pointer to host memory that is no instance.
    Garbage,
}

/// A value reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarSel {
    /// The k-th input of the call's type (another type if none).
    Input(u8),
    /// The k-th parameter of the call's type.
    Param(u8),
    /// The k-th output of the call's type.
    Output(u8),
    /// The k-th calculated parameter of the call's type.
    CalcParam(u8),
    /// The k-th variable of any type and causality.
    Any(u8),
    /// A literal value reference (mostly unknown ones).
    Raw(u32),
    /// The variable of this name (an unknown value reference if the FMU has none).
    Named(&'static str),
}

/// A Real value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RealV {
    /// This value.
    Lit(f64),
    /// The variable's start value (1 if it has none) times this factor.
    Start(f64),
}

/// Which pointer arguments are NULL (with n > 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nulls {
    None,
    Vr,
    Value,
    Order,
}

/// Log categories for fmi2SetDebugLogging.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Cats {
    /// These names (n = their count).
    Names(Vec<&'static str>),
    /// categories = NULL with n = 2.
    NullArray,
    /// A NULL element among the names.
    NullElement,
}

/// End of the experiment for fmi2SetupExperiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// stopTimeDefined = false (stopTime still passed: this value).
    Undefined(f64),
    /// startTime + this.
    Rel(f64),
    /// This value.
    Abs(f64),
}

/// The currentCommunicationPoint of fmi2DoStep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tc {
    /// The FMU's current time (as modelled by the host).
    Current,
    /// Current time + this.
    Plus(f64),
    /// Current time × (1 + this).
    Scaled(f64),
    /// This value.
    Abs(f64),
}

/// An FMU-state handle value (`fmi2FMUstate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateSel {
    /// NULL.
    Null,
    /// The most recent state created in the sequence (any instance; may be freed).
    Latest,
    /// The k-th state ever created in the sequence (any instance, any library, maybe freed).
    Any(u8),
    /// A pointer to host memory that is no state.
    Garbage,
}

/// The `fmi2FMUstate*` argument of fmi2GetFMUstate/FreeFMUstate/DeSerializeFMUstate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// The pointer itself is NULL.
    NullPtr,
    /// Points to a variable holding this handle (Null: a fresh state is wanted).
    Holding(StateSel),
}

/// The buffer handed to fmi2SerializeFMUstate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Buf {
    /// Exactly the serialized size.
    Exact,
    /// 16 bytes more.
    Larger,
    /// One byte less.
    Smaller,
    /// size = 0 (non-NULL pointer).
    Zero,
    /// NULL with the exact size.
    Null,
}

/// Where the bytes for fmi2DeSerializeFMUstate come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BlobSel {
    /// The most recently serialized state.
    Latest,
    /// The k-th serialized state of the sequence (any library).
    Any(u8),
    /// These bytes (never a valid state).
    Bytes(Vec<u8>),
}

/// How a blob is damaged before deserialization.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mutation {
    None,
    /// Flip bit `bit % 8` of byte `pos % len`.
    BitFlip(u16, u8),
    /// Drop the last `1 + n % len` bytes.
    Truncate(u16),
    /// Append one byte.
    Extend(u8),
    /// size = 0 (non-NULL pointer).
    Empty,
    /// NULL with the blob's size.
    NullPtr,
}

/// How fmi2Instantiate is called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InstKind {
    /// Correct arguments.
    Valid,
    /// Correct, but fmuResourceLocation = NULL.
    NullResource,
    /// Correct, but componentEnvironment = NULL.
    NullEnvironment,
    /// functions = NULL.
    NullFunctions,
    /// functions->logger = NULL.
    NullLogger,
    /// fmuType = fmi2ModelExchange.
    ModelExchange,
    /// fmuType = this (neither 0 nor 1).
    BadType(i32),
    /// A GUID of no FMU.
    WrongGuid,
    /// The other library's GUID.
    OtherGuid,
    /// fmuGUID = NULL.
    NullGuid,
    /// instanceName = "".
    EmptyName,
    /// instanceName = NULL.
    NullName,
}

impl InstKind {
    /// The function name with the variant, to tell P8 findings apart.
    pub fn label(self) -> &'static str {
        match self {
            InstKind::Valid => "fmi2Instantiate",
            InstKind::NullResource => "fmi2Instantiate[fmuResourceLocation=NULL]",
            InstKind::NullEnvironment => "fmi2Instantiate[componentEnvironment=NULL]",
            InstKind::NullFunctions => "fmi2Instantiate[functions=NULL]",
            InstKind::NullLogger => "fmi2Instantiate[logger=NULL]",
            InstKind::ModelExchange => "fmi2Instantiate[fmuType=fmi2ModelExchange]",
            InstKind::BadType(_) => "fmi2Instantiate[fmuType invalid]",
            InstKind::WrongGuid => "fmi2Instantiate[wrong GUID]",
            InstKind::OtherGuid => "fmi2Instantiate[GUID of the other FMU]",
            InstKind::NullGuid => "fmi2Instantiate[fmuGUID=NULL]",
            InstKind::EmptyName => "fmi2Instantiate[instanceName empty]",
            InstKind::NullName => "fmi2Instantiate[instanceName=NULL]",
        }
    }

    /// True when fmi2Instantiate must return NULL.
    /// Whether fmi2Instantiate must return NULL, for an FMU that has (`model_exchange`) or
    /// has not a Model Exchange interface.
    pub fn must_fail(self, model_exchange: bool) -> bool {
        match self {
            InstKind::Valid | InstKind::NullResource | InstKind::NullEnvironment => false,
            InstKind::ModelExchange => !model_exchange,
            _ => true,
        }
    }
}

/// One call of the C API.
#[derive(Debug, Clone, PartialEq)]
pub enum Call {
    GetTypesPlatform {
        lib: Lib,
    },
    GetVersion {
        lib: Lib,
    },
    Instantiate {
        lib: Lib,
        kind: InstKind,
        logging_on: bool,
        visible: bool,
    },
    FreeInstance {
        lib: Lib,
        t: Target,
    },
    SetDebugLogging {
        lib: Lib,
        t: Target,
        on: bool,
        cats: Cats,
    },
    SetupExperiment {
        lib: Lib,
        t: Target,
        tolerance: Option<f64>,
        start: f64,
        stop: Stop,
    },
    EnterInitializationMode {
        lib: Lib,
        t: Target,
    },
    ExitInitializationMode {
        lib: Lib,
        t: Target,
    },
    Terminate {
        lib: Lib,
        t: Target,
    },
    Reset {
        lib: Lib,
        t: Target,
    },
    GetReal {
        lib: Lib,
        t: Target,
        vrs: Vec<VarSel>,
        nulls: Nulls,
    },
    GetInteger {
        lib: Lib,
        t: Target,
        vrs: Vec<VarSel>,
        nulls: Nulls,
    },
    GetBoolean {
        lib: Lib,
        t: Target,
        vrs: Vec<VarSel>,
        nulls: Nulls,
    },
    GetString {
        lib: Lib,
        t: Target,
        vrs: Vec<VarSel>,
        nulls: Nulls,
    },
    SetReal {
        lib: Lib,
        t: Target,
        items: Vec<(VarSel, RealV)>,
        nulls: Nulls,
    },
    SetInteger {
        lib: Lib,
        t: Target,
        items: Vec<(VarSel, i32)>,
        nulls: Nulls,
    },
    SetBoolean {
        lib: Lib,
        t: Target,
        items: Vec<(VarSel, i32)>,
        nulls: Nulls,
    },
    SetString {
        lib: Lib,
        t: Target,
        vrs: Vec<VarSel>,
        nulls: Nulls,
    },
    GetFMUstate {
        lib: Lib,
        t: Target,
        slot: Slot,
    },
    SetFMUstate {
        lib: Lib,
        t: Target,
        state: StateSel,
    },
    FreeFMUstate {
        lib: Lib,
        t: Target,
        slot: Slot,
    },
    SerializedFMUstateSize {
        lib: Lib,
        t: Target,
        state: StateSel,
        null_size: bool,
    },
    SerializeFMUstate {
        lib: Lib,
        t: Target,
        state: StateSel,
        buf: Buf,
    },
    DeSerializeFMUstate {
        lib: Lib,
        t: Target,
        blob: BlobSel,
        mutation: Mutation,
        slot: Slot,
    },
    GetDirectionalDerivative {
        lib: Lib,
        t: Target,
        unknowns: Vec<VarSel>,
        knowns: Vec<VarSel>,
        nulls: bool,
    },
    SetRealInputDerivatives {
        lib: Lib,
        t: Target,
        items: Vec<(VarSel, i32, RealV)>,
        nulls: Nulls,
    },
    GetRealOutputDerivatives {
        lib: Lib,
        t: Target,
        items: Vec<(VarSel, i32)>,
        nulls: Nulls,
    },
    DoStep {
        lib: Lib,
        t: Target,
        tc: Tc,
        h: f64,
        no_set_prior: bool,
    },
    CancelStep {
        lib: Lib,
        t: Target,
    },
    GetStatus {
        lib: Lib,
        t: Target,
        kind: i32,
        null_value: bool,
    },
    GetRealStatus {
        lib: Lib,
        t: Target,
        kind: i32,
        null_value: bool,
    },
    GetIntegerStatus {
        lib: Lib,
        t: Target,
        kind: i32,
        null_value: bool,
    },
    GetBooleanStatus {
        lib: Lib,
        t: Target,
        kind: i32,
        null_value: bool,
    },
    GetStringStatus {
        lib: Lib,
        t: Target,
        kind: i32,
        null_value: bool,
    },
    /// One of the ten Model Exchange functions.
    Me {
        lib: Lib,
        t: Target,
        call: MeCall,
    },
}

impl Call {
    /// The C function this call invokes.
    pub fn function(&self) -> &'static str {
        match self {
            Call::GetTypesPlatform { .. } => "fmi2GetTypesPlatform",
            Call::GetVersion { .. } => "fmi2GetVersion",
            Call::Instantiate { kind, .. } => kind.label(),
            Call::FreeInstance { .. } => "fmi2FreeInstance",
            Call::SetDebugLogging { .. } => "fmi2SetDebugLogging",
            Call::SetupExperiment { .. } => "fmi2SetupExperiment",
            Call::EnterInitializationMode { .. } => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode { .. } => "fmi2ExitInitializationMode",
            Call::Terminate { .. } => "fmi2Terminate",
            Call::Reset { .. } => "fmi2Reset",
            Call::GetReal { .. } => "fmi2GetReal",
            Call::GetInteger { .. } => "fmi2GetInteger",
            Call::GetBoolean { .. } => "fmi2GetBoolean",
            Call::GetString { .. } => "fmi2GetString",
            Call::SetReal { .. } => "fmi2SetReal",
            Call::SetInteger { .. } => "fmi2SetInteger",
            Call::SetBoolean { .. } => "fmi2SetBoolean",
            Call::SetString { .. } => "fmi2SetString",
            Call::GetFMUstate { .. } => "fmi2GetFMUstate",
            Call::SetFMUstate { .. } => "fmi2SetFMUstate",
            Call::FreeFMUstate { .. } => "fmi2FreeFMUstate",
            Call::SerializedFMUstateSize { .. } => "fmi2SerializedFMUstateSize",
            Call::SerializeFMUstate { .. } => "fmi2SerializeFMUstate",
            Call::DeSerializeFMUstate { .. } => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative { .. } => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives { .. } => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives { .. } => "fmi2GetRealOutputDerivatives",
            Call::DoStep { .. } => "fmi2DoStep",
            Call::CancelStep { .. } => "fmi2CancelStep",
            Call::GetStatus { .. } => "fmi2GetStatus",
            Call::GetRealStatus { .. } => "fmi2GetRealStatus",
            Call::GetIntegerStatus { .. } => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus { .. } => "fmi2GetBooleanStatus",
            Call::GetStringStatus { .. } => "fmi2GetStringStatus",
            Call::Me { call, .. } => call.function(),
        }
    }

    /// The FMU of the sequence the call goes to.
    pub fn lib(&self) -> Lib {
        match self {
            Call::GetTypesPlatform { lib, .. }
            | Call::GetVersion { lib, .. }
            | Call::Instantiate { lib, .. }
            | Call::FreeInstance { lib, .. }
            | Call::SetDebugLogging { lib, .. }
            | Call::SetupExperiment { lib, .. }
            | Call::EnterInitializationMode { lib, .. }
            | Call::ExitInitializationMode { lib, .. }
            | Call::Terminate { lib, .. }
            | Call::Reset { lib, .. }
            | Call::GetReal { lib, .. }
            | Call::GetInteger { lib, .. }
            | Call::GetBoolean { lib, .. }
            | Call::GetString { lib, .. }
            | Call::SetReal { lib, .. }
            | Call::SetInteger { lib, .. }
            | Call::SetBoolean { lib, .. }
            | Call::SetString { lib, .. }
            | Call::GetFMUstate { lib, .. }
            | Call::SetFMUstate { lib, .. }
            | Call::FreeFMUstate { lib, .. }
            | Call::SerializedFMUstateSize { lib, .. }
            | Call::SerializeFMUstate { lib, .. }
            | Call::DeSerializeFMUstate { lib, .. }
            | Call::GetDirectionalDerivative { lib, .. }
            | Call::SetRealInputDerivatives { lib, .. }
            | Call::GetRealOutputDerivatives { lib, .. }
            | Call::DoStep { lib, .. }
            | Call::CancelStep { lib, .. }
            | Call::GetStatus { lib, .. }
            | Call::GetRealStatus { lib, .. }
            | Call::GetIntegerStatus { lib, .. }
            | Call::GetBooleanStatus { lib, .. }
            | Call::GetStringStatus { lib, .. }
            | Call::Me { lib, .. } => *lib,
        }
    }

    /// The component argument, for the calls that take one.
    pub fn target(&self) -> Option<Target> {
        match self {
            Call::FreeInstance { t, .. }
            | Call::SetDebugLogging { t, .. }
            | Call::SetupExperiment { t, .. }
            | Call::EnterInitializationMode { t, .. }
            | Call::ExitInitializationMode { t, .. }
            | Call::Terminate { t, .. }
            | Call::Reset { t, .. }
            | Call::GetReal { t, .. }
            | Call::GetInteger { t, .. }
            | Call::GetBoolean { t, .. }
            | Call::GetString { t, .. }
            | Call::SetReal { t, .. }
            | Call::SetInteger { t, .. }
            | Call::SetBoolean { t, .. }
            | Call::SetString { t, .. }
            | Call::GetFMUstate { t, .. }
            | Call::SetFMUstate { t, .. }
            | Call::FreeFMUstate { t, .. }
            | Call::SerializedFMUstateSize { t, .. }
            | Call::SerializeFMUstate { t, .. }
            | Call::DeSerializeFMUstate { t, .. }
            | Call::GetDirectionalDerivative { t, .. }
            | Call::SetRealInputDerivatives { t, .. }
            | Call::GetRealOutputDerivatives { t, .. }
            | Call::DoStep { t, .. }
            | Call::CancelStep { t, .. }
            | Call::GetStatus { t, .. }
            | Call::GetRealStatus { t, .. }
            | Call::GetIntegerStatus { t, .. }
            | Call::GetBooleanStatus { t, .. }
            | Call::GetStringStatus { t, .. }
            | Call::Me { t, .. } => Some(*t),
            Call::GetTypesPlatform { .. } | Call::GetVersion { .. } | Call::Instantiate { .. } => {
                None
            }
        }
    }

    /// True when the call goes to the other FMU of the sequence.
    pub fn to_other(&self) -> bool {
        self.lib() == Lib::Other
    }
}
