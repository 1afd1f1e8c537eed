//! Runs a call sequence against two loaded FMUs and checks every call.
//!
//! Properties (numbering of the brief, plus two extras):
//! - P1 no crash (a crash kills the test process);
//! - P2 every status is one of fmi2OK..fmi2Fatal (also the value of fmi2GetStatus), and
//!   fmi2GetTypesPlatform/fmi2GetVersion return "default"/"2.0";
//! - P3 a call not allowed in the modelled state returns fmi2Error (fmi2Fatal in Fatal);
//! - P4 a call returning fmi2Error, or fmi2Discard for a refused argument, leaves its instance
//!   bit-identical (serialized FMU state before/after), except fmi2Discard from fmi2DoStep at
//!   a contact loss (contact_loss_action = 1: the documented advance to the loss time); and no
//!   call changes another instance;
//! - P5 after fmi2OK/fmi2Warning from fmi2DoStep or fmi2ExitInitializationMode (and the Model
//!   Exchange calls below) every Real output is finite (and readable);
//! - P6 every call returns within the hang bound (2 s; a call that does not return at all is
//!   reported by the supervisor in fuzz_fmi.rs as a hang);
//! - P7 every fmi2Error from a live instance came with an fmi2Error log message for that
//!   instance (errors are logged whatever loggingOn), unless the host switched
//!   logStatusError (or logAll) off by name with fmi2SetDebugLogging(fmi2False, ...); failures
//!   after an accepted fmi2SetDebugLogging are grouped under one key (one likely cause);
//! - P8 fmi2Instantiate with functions = NULL, logger = NULL, a wrong fmuType, a wrong/NULL
//!   GUID or an empty/NULL name returns NULL (and with valid arguments an instance; with
//!   fmuType = fmi2ModelExchange an instance exactly when the FMU declares that interface);
//! - P9 (extra) an argument the FMUs document as refused (a non-live instance pointer, a freed
//!   or foreign FMU state, a damaged blob, NULL arrays with n > 0, an unknown or wrongly typed
//!   value reference, a non-settable variable, a non-finite input, h <= 0, a wrong
//!   communication point, an unknown log category, ...) returns fmi2Error;
//! - P10 (extra) no fmi2Fatal outside Fatal: fmi2Fatal means the FMU caught a panic;
//! - P11 (extra, Model Exchange) fmi2NewDiscreteStates reports
//!   `valuesOfContinuousStatesChanged = fmi2False` only when the continuous states are as
//!   before the call.
//!
//! Model Exchange instances (FrictionWedge) get the same checks: the state machine of that
//! interface (P3: Co-Simulation functions refused on them, Model Exchange functions on
//! Co-Simulation instances), refused calls unchanged (P4), finite outputs after fmi2OK from
//! fmi2SetTime, fmi2SetContinuousStates, fmi2NewDiscreteStates and
//! fmi2CompletedIntegratorStep and finite derivatives, indicators, states and nominals (P5),
//! wrong nx/ni, NULL arrays and non-finite times and states refused (P9).
//!
//! This file holds the executor and [`run`]; resolving selectors is in `resolve`, the host's own
//! queries in `queries`, the checks after every call in `checks`, the calls in `ops`.

use std::collections::HashMap;
use std::ffi::CString;
use std::time::{Duration, Instant};

use super::calls::{Call, Lib};
use super::ffi::{status_name, CallbackFunctions, Component, Fmu, LogData, LogRecord, Status, Ty};
use super::model::{Info, Logging, Machine};
use super::watchdog;

mod checks;
mod ops;
mod queries;
mod resolve;

/// Live instances per library at most (further fmi2Instantiate calls are skipped).
const MAX_LIVE: usize = 4;

/// A sequence stops (without a finding) once its FMU calls have taken this long in total:
/// a few pathological calls (e.g. a refusal after 10^6 events) must not dominate the run.
const SEQUENCE_BUDGET: Duration = Duration::from_millis(1500);

/// A property violation.
#[derive(Debug, Clone)]
pub struct Finding {
    pub fmu: String,
    pub property: &'static str,
    pub function: &'static str,
    pub detail: String,
    /// Index of the offending call in the sequence.
    pub call: usize,
}

/// What identifies a finding across sequences.
pub type Key = (String, &'static str, &'static str);

impl Finding {
    pub fn key(&self) -> Key {
        (self.fmu.clone(), self.property, self.function)
    }
}

/// Status counts and time spent of one function of one library.
#[derive(Debug, Clone, Copy, Default)]
pub struct Tally {
    pub statuses: [u64; 5],
    pub time: Duration,
}

/// [`Tally`] per (library, function).
pub type Histogram = HashMap<(usize, &'static str), Tally>;

/// The result of one sequence.
pub struct Outcome {
    /// FMU calls made (the host's own snapshot and output reads not counted).
    pub calls: u64,
    /// The first property violation (the sequence stops there).
    pub finding: Option<Finding>,
    /// One line per call, when tracing.
    pub trace: Vec<String>,
    /// Statuses per (library, function).
    pub statuses: Histogram,
    /// The sequence was cut short by [`SEQUENCE_BUDGET`].
    pub cut_short: bool,
    /// Indices of the calls skipped because what they name does not exist (no-ops).
    pub skipped: Vec<usize>,
}

struct Inst {
    lib: usize,
    id: usize,
    ptr: Component,
    rec: Box<LogRecord>,
    _callbacks: Box<CallbackFunctions>,
    _name: CString,
    info: Info,
    log: Logging,
    live: bool,
}

struct Saved {
    lib: usize,
    owner: usize,
    info: Info,
}

struct Blob {
    lib: usize,
    bytes: Vec<u8>,
    info: Info,
}

/// The component argument of a call, resolved.
struct Tgt {
    ptr: Component,
    /// The live instance of the called library it designates.
    inst: Option<usize>,
    desc: String,
}

/// Model effect of a call that returned fmi2OK/fmi2Warning.
enum Update {
    None,
    Logging { on: bool, cats: Vec<&'static str> },
    Setup { start: f64, stop: Option<f64> },
    Machine(Machine),
    Exit,
    Reset,
    Step { end: f64 },
    Got { addr: usize },
    Restore { addr: usize },
    Free { addr: usize },
    Serialized { addr: usize, bytes: Vec<u8> },
    Deserialized { addr: usize, info: Option<Info> },
}

/// A call made, ready for the checks.
struct Done {
    function: &'static str,
    l: usize,
    tgt: Tgt,
    status: Status,
    dt: Duration,
    args: String,
    /// Why the arguments must be refused (checked when the state allows the call).
    invalid: Option<String>,
    update: Update,
    before: Vec<(usize, Vec<u8>)>,
}

thread_local! {
    /// Time spent in FMU calls by the running sequence.
    static SPENT: std::cell::Cell<Duration> = const { std::cell::Cell::new(Duration::ZERO) };
}

/// The host's own FMU queries (snapshots, output reads, cleanup): watched for hangs, not timed.
fn guarded<R>(index: usize, f: impl FnOnce() -> R) -> R {
    watchdog::begin(index);
    let r = f();
    watchdog::end();
    r
}

fn timed<R>(index: usize, f: impl FnOnce() -> R) -> (R, Duration) {
    watchdog::begin(index);
    let t0 = Instant::now();
    let r = f();
    let dt = t0.elapsed();
    watchdog::end();
    SPENT.with(|s| s.set(s.get() + dt));
    (r, dt)
}

fn lib_index(l: Lib) -> usize {
    match l {
        Lib::Primary => 0,
        Lib::Other => 1,
    }
}

fn ty_name(ty: Ty) -> &'static str {
    match ty {
        Ty::Real => "Real",
        Ty::Integer => "Integer",
        Ty::Boolean => "Boolean",
        Ty::Other => "String",
    }
}

fn real_text(x: f64) -> String {
    if x == 0.0 || (1e-4..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

fn first_difference(a: &[u8], b: &[u8]) -> String {
    let i = a.iter().zip(b).position(|(x, y)| x != y);
    match i {
        Some(i) => format!(
            "{} vs {} bytes, first difference at byte {i}",
            a.len(),
            b.len()
        ),
        None => format!("{} vs {} bytes (one is a prefix)", a.len(), b.len()),
    }
}

fn log_summary(d: &LogData) -> String {
    if d.texts.is_empty() {
        return String::new();
    }
    let mut parts = vec![];
    for (s, cat, text) in d.texts.iter().take(2) {
        let mut t: String = text.chars().take(160).collect();
        if t.len() < text.len() {
            t.push('…');
        }
        parts.push(format!("{} {cat}: {t}", status_name(*s)));
    }
    let total: u64 = d.counts.iter().sum();
    let more = if total > 2 {
        format!(" (+{} more)", total - 2)
    } else {
        String::new()
    };
    format!("   [log: {}{more}]", parts.join(" | "))
}

/// The executor: the live objects of a sequence and the host's model of them.
pub struct Exec<'a> {
    fmus: [&'a Fmu; 2],
    tracing: bool,
    hang: Duration,
    index: usize,
    insts: Vec<Inst>,
    freed: Vec<Component>,
    saved: HashMap<usize, Saved>,
    states: Vec<usize>,
    blobs: Vec<Blob>,
    garbage: Box<[u64; 64]>,
    failed_records: Vec<(Box<LogRecord>, Box<CallbackFunctions>)>,
    trace: Vec<String>,
    calls: u64,
    statuses: Histogram,
}

/// Runs `calls` with `fmus[0]` the FMU under test and `fmus[1]` the other one; every instance
/// is freed at the end.
pub fn run(fmus: [&Fmu; 2], calls: &[Call], tracing: bool, hang: Duration) -> Outcome {
    let mut e = Exec {
        fmus,
        tracing,
        hang,
        index: 0,
        insts: vec![],
        freed: vec![],
        saved: HashMap::new(),
        states: vec![],
        blobs: vec![],
        garbage: Box::new([0; 64]),
        failed_records: vec![],
        trace: vec![],
        calls: 0,
        statuses: HashMap::new(),
    };
    let mut finding = None;
    let mut cut_short = false;
    let mut skipped = vec![];
    SPENT.with(|s| s.set(Duration::ZERO));
    for (i, c) in calls.iter().enumerate() {
        e.index = i;
        let made = e.calls;
        if let Err(f) = e.exec(c) {
            finding = Some(f);
            break;
        }
        if e.calls == made {
            skipped.push(i);
            if e.tracing {
                e.trace.push(format!(
                    "{i:>3}  ({} skipped: the instance, pointer or slot it names does not exist)",
                    c.function()
                ));
            }
        }
        if SPENT.with(|s| s.get()) > SEQUENCE_BUDGET {
            cut_short = true;
            break;
        }
    }
    e.cleanup();
    Outcome {
        calls: e.calls,
        finding,
        trace: e.trace,
        statuses: e.statuses,
        cut_short,
        skipped,
    }
}

impl<'a> Exec<'a> {
    fn finding(
        &self,
        l: usize,
        property: &'static str,
        function: &'static str,
        detail: String,
    ) -> Finding {
        Finding {
            fmu: self.fmus[l].name.clone(),
            property,
            function,
            detail,
            call: self.index,
        }
    }

    fn cleanup(&mut self) {
        for inst in self.insts.iter_mut().filter(|i| i.live) {
            let f = &self.fmus[inst.lib].f;
            // SAFETY: a live instance of this library.
            guarded(self.index, || unsafe { (f.FreeInstance)(inst.ptr) });
            inst.live = false;
        }
    }
}
