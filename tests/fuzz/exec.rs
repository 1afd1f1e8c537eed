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
//! - P5 after fmi2OK/fmi2Warning from fmi2DoStep or fmi2ExitInitializationMode every Real
//!   output is finite (and readable);
//! - P6 every call returns within the hang bound (2 s; a call that does not return at all is
//!   reported by the supervisor in fuzz_fmi.rs as a hang);
//! - P7 every fmi2Error from a live instance came with an fmi2Error log message for that
//!   instance (errors are logged whatever loggingOn), unless the host switched
//!   logStatusError (or logAll) off by name with fmi2SetDebugLogging(fmi2False, ...); failures
//!   after an accepted fmi2SetDebugLogging are grouped under one key (one likely cause);
//! - P8 fmi2Instantiate with functions = NULL, logger = NULL, a wrong fmuType, a wrong/NULL
//!   GUID or an empty/NULL name returns NULL (and with valid arguments an instance);
//! - P9 (extra) an argument the FMUs document as refused (a non-live instance pointer, a freed
//!   or foreign FMU state, a damaged blob, NULL arrays with n > 0, an unknown or wrongly typed
//!   value reference, a non-settable variable, a non-finite input, h <= 0, a wrong
//!   communication point, an unknown log category, ...) returns fmi2Error;
//! - P10 (extra) no fmi2Fatal outside Fatal: fmi2Fatal means the FMU caught a panic.

use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr::null_mut;
use std::time::{Duration, Instant};

use super::calls::{Call, Lib, RealV, StateSel, Target, VarSel};
use super::ffi::{
    self, status_name, CallbackFunctions, Caus, Component, Fmu, FmuState, LogData, LogRecord,
    Status, Ty, DISCARD, ERROR, FATAL, OK, WARNING,
};
use super::model::{gate, Gate, Info, Logging, Machine};
use super::watchdog;

mod ops;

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

    // -----------------------------------------------------------------------------------
    // Resolving selectors
    // -----------------------------------------------------------------------------------

    fn live(&self, l: usize) -> Vec<usize> {
        (0..self.insts.len())
            .filter(|&k| self.insts[k].live && self.insts[k].lib == l)
            .collect()
    }

    fn live_at(&self, l: usize, ptr: Component) -> Option<usize> {
        self.live(l).into_iter().find(|&k| self.insts[k].ptr == ptr)
    }

    fn inst_desc(&self, k: usize) -> String {
        let i = &self.insts[k];
        format!("{}#{}", self.fmus[i.lib].name, i.id)
    }

    fn resolve(&self, l: usize, t: Target) -> Option<Tgt> {
        let live = self.live(l);
        let pick = |ptr: Component, what: String| {
            let inst = self.live_at(l, ptr);
            let desc = match inst {
                Some(k) => format!("{} (= {what})", self.inst_desc(k)),
                None => what,
            };
            Tgt { ptr, inst, desc }
        };
        Some(match t {
            Target::Last => {
                let k = *live.last()?;
                Tgt {
                    ptr: self.insts[k].ptr,
                    inst: Some(k),
                    desc: self.inst_desc(k),
                }
            }
            Target::Live(n) => {
                if live.is_empty() {
                    return None;
                }
                let k = live[n as usize % live.len()];
                Tgt {
                    ptr: self.insts[k].ptr,
                    inst: Some(k),
                    desc: self.inst_desc(k),
                }
            }
            Target::Null => pick(null_mut(), "NULL".into()),
            Target::Freed(n) => {
                if self.freed.is_empty() {
                    return None;
                }
                let p = self.freed[n as usize % self.freed.len()];
                pick(p, format!("freed instance {p:p}"))
            }
            Target::Foreign(n) => {
                let other = self.live(1 - l);
                if other.is_empty() {
                    return None;
                }
                let k = other[n as usize % other.len()];
                pick(
                    self.insts[k].ptr,
                    format!("{} of the other FMU", self.inst_desc(k)),
                )
            }
            Target::Garbage => pick(
                self.garbage.as_ptr() as *mut c_void,
                "a pointer to host memory (no instance)".into(),
            ),
        })
    }

    /// The value reference a selector designates for a call of type `ty`.
    fn vr(&self, l: usize, sel: VarSel, ty: Ty) -> u32 {
        let fmu = self.fmus[l];
        let of = |c: Caus, k: u8| {
            let typed = fmu.select(c, ty);
            let list = if typed.is_empty() {
                fmu.vars.iter().filter(|v| v.causality == c).collect()
            } else {
                typed
            };
            if list.is_empty() {
                999_999
            } else {
                list[k as usize % list.len()].vr
            }
        };
        match sel {
            VarSel::Input(k) => of(Caus::Input, k),
            VarSel::Param(k) => of(Caus::Parameter, k),
            VarSel::Output(k) => of(Caus::Output, k),
            VarSel::CalcParam(k) => of(Caus::CalculatedParameter, k),
            VarSel::Any(k) => fmu.vars[k as usize % fmu.vars.len()].vr,
            VarSel::Raw(vr) => vr,
            VarSel::Named(name) => fmu
                .vars
                .iter()
                .find(|v| v.name == name && v.ty == ty)
                .map_or(999_999, |v| v.vr),
        }
    }

    fn vr_desc(&self, l: usize, vr: u32, ty: Ty) -> String {
        let fmu = self.fmus[l];
        match fmu.by_vr(vr, ty) {
            Some(v) => format!("{vr} {}", v.name),
            None => match fmu.vars.iter().find(|v| v.vr == vr) {
                Some(v) => format!("{vr} {} (a {}, not {})", v.name, ty_name(v.ty), ty_name(ty)),
                None => format!("{vr} (unknown)"),
            },
        }
    }

    fn real_value(&self, l: usize, vr: u32, v: RealV) -> f64 {
        match v {
            RealV::Lit(x) => x,
            RealV::Start(f) => {
                let start = self.fmus[l]
                    .vars
                    .iter()
                    .find(|x| x.vr == vr)
                    .and_then(|x| x.start)
                    .unwrap_or(1.0);
                start * f
            }
        }
    }

    fn state_ptr(&self, s: StateSel) -> FmuState {
        match s {
            StateSel::Null => null_mut(),
            StateSel::Latest => self.states.last().map_or(null_mut(), |&a| a as FmuState),
            StateSel::Any(k) => {
                if self.states.is_empty() {
                    null_mut()
                } else {
                    self.states[k as usize % self.states.len()] as FmuState
                }
            }
            StateSel::Garbage => self.garbage.as_ptr().wrapping_add(8) as FmuState,
        }
    }

    fn state_desc(&self, p: FmuState) -> String {
        if p.is_null() {
            return "NULL".into();
        }
        if p == self.garbage.as_ptr().wrapping_add(8) as FmuState {
            return "a pointer to host memory (no state)".into();
        }
        let n = self
            .states
            .iter()
            .rposition(|&a| a == p as usize)
            .unwrap_or(0);
        match self.saved.get(&(p as usize)) {
            Some(s) => format!(
                "state#{n} of {} (saved in {:?})",
                self.inst_desc(s.owner),
                s.info.machine
            ),
            None => format!("state#{n} (freed)"),
        }
    }

    /// True when `p` is a live FMU state of instance `k` of library `l`.
    fn owned(&self, l: usize, k: usize, p: FmuState) -> bool {
        self.saved
            .get(&(p as usize))
            .is_some_and(|s| s.lib == l && s.owner == k)
    }

    // -----------------------------------------------------------------------------------
    // The host's own queries (not counted as fuzz calls)
    // -----------------------------------------------------------------------------------

    fn drain(&self, k: usize) -> LogData {
        self.insts[k].rec.drain()
    }

    /// fmi2GetFMUstate + fmi2SerializeFMUstate + fmi2FreeFMUstate.
    fn snapshot(&self, k: usize) -> Option<Vec<u8>> {
        let i = &self.insts[k];
        let f = &self.fmus[i.lib].f;
        let mut s: FmuState = null_mut();
        // SAFETY: a live instance; every pointer below points to a host variable or buffer of
        // the size passed.
        let bytes = guarded(self.index, || unsafe {
            if (f.GetFMUstate)(i.ptr, &mut s) != OK {
                None
            } else {
                let mut n = 0usize;
                let mut out = None;
                if (f.SerializedFMUstateSize)(i.ptr, s, &mut n) == OK {
                    let mut buf = vec![0u8; n];
                    if (f.SerializeFMUstate)(i.ptr, s, buf.as_mut_ptr() as *mut c_char, n) == OK {
                        out = Some(buf);
                    }
                }
                (f.FreeFMUstate)(i.ptr, &mut s);
                out
            }
        });
        let _ = self.drain(k);
        bytes
    }

    /// Snapshots of the live, non-Fatal instances of library `l`.
    fn snapshots(&self, l: usize) -> Vec<(usize, Vec<u8>)> {
        self.live(l)
            .into_iter()
            .filter(|&k| self.insts[k].info.machine != Machine::Fatal)
            .filter_map(|k| self.snapshot(k).map(|s| (k, s)))
            .collect()
    }

    fn serialized_size(&self, k: usize, s: FmuState) -> Option<usize> {
        let i = &self.insts[k];
        let mut n = 0usize;
        // SAFETY: live instance, host variable.
        let st = guarded(self.index, || unsafe {
            (self.fmus[i.lib].f.SerializedFMUstateSize)(i.ptr, s, &mut n)
        });
        let _ = self.drain(k);
        (st == OK).then_some(n)
    }

    /// Every Real output finite (after a successful step or initialization).
    fn outputs_finite(&self, k: usize) -> Result<(), String> {
        let i = &self.insts[k];
        let fmu = self.fmus[i.lib];
        let outs = fmu.select(Caus::Output, Ty::Real);
        if outs.is_empty() {
            return Ok(());
        }
        let vrs: Vec<u32> = outs.iter().map(|v| v.vr).collect();
        let mut vals = vec![f64::NAN; vrs.len()];
        // SAFETY: live instance, arrays of vrs.len() elements.
        let st = guarded(self.index, || unsafe {
            (fmu.f.GetReal)(i.ptr, vrs.as_ptr(), vrs.len(), vals.as_mut_ptr())
        });
        let logs = self.drain(k);
        if st != OK && st != WARNING {
            return Err(format!(
                "fmi2GetReal of the Real outputs returned {}{}",
                status_name(st),
                log_summary(&logs)
            ));
        }
        let bad: Vec<String> = outs
            .iter()
            .zip(&vals)
            .filter(|(_, x)| !x.is_finite())
            .map(|(v, x)| format!("{} = {x}", v.name))
            .collect();
        if bad.is_empty() {
            Ok(())
        } else {
            Err(format!("non-finite outputs: {}", bad.join(", ")))
        }
    }

    /// The instance's Integer `contact_loss_action` is 1 (fmi2Discard at a contact loss).
    fn discards_at_contact_loss(&self, k: usize) -> bool {
        let i = &self.insts[k];
        let fmu = self.fmus[i.lib];
        let Some(v) = fmu
            .var("contact_loss_action")
            .filter(|v| v.ty == Ty::Integer)
        else {
            return false;
        };
        let mut x: c_int = 0;
        // SAFETY: live instance, one-element arrays.
        let st = guarded(self.index, || unsafe {
            (fmu.f.GetInteger)(i.ptr, &v.vr, 1, &mut x)
        });
        let _ = self.drain(k);
        st == OK && x == 1
    }

    fn last_successful_time(&self, k: usize) -> Option<f64> {
        let i = &self.insts[k];
        let mut t = f64::NAN;
        // SAFETY: live instance, host variable.
        let st = guarded(self.index, || unsafe {
            (self.fmus[i.lib].f.GetRealStatus)(i.ptr, ffi::LAST_SUCCESSFUL_TIME, &mut t)
        });
        let _ = self.drain(k);
        (st == OK).then_some(t)
    }

    // -----------------------------------------------------------------------------------
    // The checks after every call
    // -----------------------------------------------------------------------------------

    fn count(&mut self, l: usize, function: &'static str, status: Status, dt: Duration) {
        let t = self.statuses.entry((l, function)).or_default();
        t.time += dt;
        if (0..=4).contains(&status) {
            t.statuses[status as usize] += 1;
        }
    }

    fn finish(&mut self, d: Done) -> Result<(), Finding> {
        self.calls += 1;
        self.count(d.l, d.function, d.status, d.dt);
        let logs = d.tgt.inst.map(|k| self.drain(k)).unwrap_or_default();
        if self.tracing {
            let inst = if d.args.is_empty() {
                d.tgt.desc.clone()
            } else {
                format!("{}, {}", d.tgt.desc, d.args)
            };
            self.trace.push(format!(
                "{:>3}  {}({inst}) -> {}{}",
                self.index,
                d.function,
                status_name(d.status),
                log_summary(&logs)
            ));
        }
        let (l, function, status) = (d.l, d.function, d.status);
        let shown = || format!("{}({}, {})", function, d.tgt.desc, d.args);
        if !(0..=4).contains(&status) {
            return Err(self.finding(
                l,
                "P2",
                function,
                format!("{} returned status {status}", shown()),
            ));
        }
        if d.dt > self.hang {
            return Err(self.finding(
                l,
                "P6",
                function,
                format!(
                    "{} took {:.2} s (bound {:.1} s)",
                    shown(),
                    d.dt.as_secs_f64(),
                    self.hang.as_secs_f64()
                ),
            ));
        }
        let machine = d.tgt.inst.map(|k| self.insts[k].info.machine);
        let refused_ok = |m: Machine| status == ERROR || (m == Machine::Fatal && status == FATAL);
        match (d.tgt.inst, machine) {
            (Some(_), Some(m)) => match gate(function, m) {
                Gate::Refused | Gate::AlwaysError if !refused_ok(m) => {
                    let why = if gate(function, m) == Gate::AlwaysError {
                        "a function these FMUs do not provide".to_string()
                    } else {
                        format!("not allowed in state {m:?}")
                    };
                    return Err(self.finding(
                        l,
                        "P3",
                        function,
                        format!(
                            "{} returned {} ({why}){}",
                            shown(),
                            status_name(status),
                            log_summary(&logs)
                        ),
                    ));
                }
                Gate::Allowed if m != Machine::Fatal && status != ERROR => {
                    if let Some(why) = &d.invalid {
                        return Err(self.finding(
                            l,
                            "P9",
                            function,
                            format!(
                                "{} returned {} although {why}{}",
                                shown(),
                                status_name(status),
                                log_summary(&logs)
                            ),
                        ));
                    }
                }
                _ => {}
            },
            _ => {
                if status != ERROR {
                    return Err(self.finding(
                        l,
                        "P9",
                        function,
                        format!(
                            "{} returned {} for a component that is no live instance of {}",
                            shown(),
                            status_name(status),
                            self.fmus[l].name
                        ),
                    ));
                }
            }
        }
        if let Some(k) = d.tgt.inst {
            if status == ERROR
                && self.insts[k].log.errors_visible()
                && logs.counts[ERROR as usize] == 0
            {
                let key = if self.insts[k].log.reconfigured {
                    "any function, after an accepted fmi2SetDebugLogging"
                } else {
                    function
                };
                return Err(self.finding(
                    l,
                    "P7",
                    key,
                    format!(
                        "{} returned fmi2Error without logging an fmi2Error message{}",
                        shown(),
                        log_summary(&logs)
                    ),
                ));
            }
            if status == FATAL && machine != Some(Machine::Fatal) {
                return Err(self.finding(
                    l,
                    "P10",
                    function,
                    format!(
                        "{} returned fmi2Fatal (a caught panic){}",
                        shown(),
                        log_summary(&logs)
                    ),
                ));
            }
        }
        let contact_loss = status == DISCARD
            && function == "fmi2DoStep"
            && d.tgt.inst.is_some_and(|k| self.discards_at_contact_loss(k));
        let refused = status == ERROR || (status == DISCARD && !contact_loss);
        for (k, before) in &d.before {
            let is_target = Some(*k) == d.tgt.inst;
            if (is_target && !refused) || !self.insts[*k].live || (is_target && status == FATAL) {
                continue;
            }
            let Some(after) = self.snapshot(*k) else {
                return Err(self.finding(
                    l,
                    "P4",
                    function,
                    format!(
                        "after {} the FMU state of {} can no longer be taken",
                        shown(),
                        self.inst_desc(*k)
                    ),
                ));
            };
            if &after != before {
                let what = if is_target {
                    format!(
                        "{} returned {} but changed the instance",
                        shown(),
                        status_name(status)
                    )
                } else {
                    format!(
                        "{} changed another instance, {}",
                        shown(),
                        self.inst_desc(*k)
                    )
                };
                return Err(self.finding(
                    l,
                    "P4",
                    function,
                    format!(
                        "{what}: serialized state {}{}",
                        first_difference(before, &after),
                        log_summary(&logs)
                    ),
                ));
            }
        }
        if let Some(k) = d.tgt.inst {
            match status {
                FATAL => self.insts[k].info.machine = Machine::Fatal,
                OK | WARNING => self.apply(k, d.update),
                DISCARD if contact_loss => {
                    let t = self.last_successful_time(k);
                    let info = &mut self.insts[k].info;
                    info.machine = Machine::StepFailed;
                    info.time = t.unwrap_or(info.time);
                }
                _ => {}
            }
            if (status == OK || status == WARNING)
                && matches!(function, "fmi2DoStep" | "fmi2ExitInitializationMode")
            {
                if let Err(e) = self.outputs_finite(k) {
                    return Err(self.finding(
                        l,
                        "P5",
                        function,
                        format!("after {} -> {}: {e}", shown(), status_name(status)),
                    ));
                }
            }
        }
        Ok(())
    }

    fn apply(&mut self, k: usize, u: Update) {
        let l = self.insts[k].lib;
        let info = self.insts[k].info;
        match u {
            Update::None => {}
            Update::Logging { on, cats } => {
                self.insts[k].log = self.insts[k].log.configured(on, &cats);
            }
            Update::Setup { start, stop } => {
                self.insts[k].info.start = start;
                self.insts[k].info.stop = stop;
            }
            Update::Machine(m) => self.insts[k].info.machine = m,
            Update::Exit => {
                let i = &mut self.insts[k].info;
                i.machine = Machine::StepComplete;
                i.time = i.start;
            }
            Update::Reset => self.insts[k].info = Info::fresh(),
            Update::Step { end } => self.insts[k].info.time = end,
            Update::Got { addr } => {
                if addr != 0 {
                    self.saved.insert(
                        addr,
                        Saved {
                            lib: l,
                            owner: k,
                            info,
                        },
                    );
                    self.states.push(addr);
                }
            }
            Update::Restore { addr } => {
                if let Some(s) = self.saved.get(&addr) {
                    self.insts[k].info = s.info;
                }
            }
            Update::Free { addr } => {
                self.saved.remove(&addr);
            }
            Update::Serialized { addr, bytes } => {
                if let Some(s) = self.saved.get(&addr) {
                    self.blobs.push(Blob {
                        lib: l,
                        bytes,
                        info: s.info,
                    });
                }
            }
            Update::Deserialized { addr, info } => {
                if let (Some(info), true) = (info, addr != 0) {
                    self.saved.insert(
                        addr,
                        Saved {
                            lib: l,
                            owner: k,
                            info,
                        },
                    );
                    self.states.push(addr);
                }
            }
        }
    }
}
