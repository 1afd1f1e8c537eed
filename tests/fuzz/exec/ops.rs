//! The calls: resolving each call's arguments, knowing which of them the FMUs must refuse,
//! making the call, and what it changes in the host's model when it succeeds.

use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr::{null, null_mut};

use super::super::calls::{BlobSel, Buf, Call, Cats, InstKind, Mutation, Nulls, Slot, Stop, Tc};
use super::super::ffi::{
    self, CallbackFunctions, Caus, Component, Fmu, FmuState, LogRecord, Status, Ty, ERROR, OK,
};
use super::super::model::{Info, Logging, Machine};
use super::{
    lib_index, log_summary, real_text, timed, ty_name, Done, Exec, Finding, Inst, Update, MAX_LIVE,
};

/// The resolved component argument and what the checks need to know about the call.
struct Op<'a> {
    fmu: &'a Fmu,
    l: usize,
    ptr: Component,
    index: usize,
    inst: Option<usize>,
    machine: Option<Machine>,
    /// Why the arguments must be refused (checked when the state allows the call).
    invalid: Option<String>,
    /// A returned value out of range (P2).
    bad_value: Option<String>,
}

impl Op<'_> {
    fn refuse(&mut self, why: String) {
        if self.invalid.is_none() {
            self.invalid = Some(why);
        }
    }
}

/// A call made.
struct Made {
    function: &'static str,
    args: String,
    status: Status,
    dt: std::time::Duration,
    update: Update,
}

impl<'a> Exec<'a> {
    pub(super) fn exec(&mut self, c: &Call) -> Result<(), Finding> {
        let index = self.index;
        match c {
            Call::GetTypesPlatform { lib } | Call::GetVersion { lib } => {
                let l = lib_index(*lib);
                let fmu = self.fmus[l];
                let (function, want, fp) = match c {
                    Call::GetTypesPlatform { .. } => {
                        ("fmi2GetTypesPlatform", "default", fmu.f.GetTypesPlatform)
                    }
                    _ => ("fmi2GetVersion", "2.0", fmu.f.GetVersion),
                };
                // SAFETY: no arguments; returns a static string.
                let (p, dt) = timed(index, || unsafe { fp() });
                self.calls += 1;
                let got = if p.is_null() {
                    "<NULL>".to_string()
                } else {
                    // SAFETY: NUL-terminated static string.
                    unsafe { std::ffi::CStr::from_ptr(p) }
                        .to_string_lossy()
                        .into_owned()
                };
                if self.tracing {
                    self.trace.push(format!(
                        "{index:>3}  {function}() of {} -> {got:?}",
                        fmu.name
                    ));
                }
                if got != want {
                    return Err(self.finding(
                        l,
                        "P2",
                        function,
                        format!("returned {got:?}, not {want:?}"),
                    ));
                }
                if dt > self.hang {
                    return Err(self.finding(
                        l,
                        "P6",
                        function,
                        format!("took {:.2} s", dt.as_secs_f64()),
                    ));
                }
                Ok(())
            }
            Call::Instantiate {
                lib,
                kind,
                logging_on,
                visible,
            } => self.instantiate(lib_index(*lib), *kind, *logging_on, *visible),
            Call::FreeInstance { lib, t } => {
                let l = lib_index(*lib);
                let Some(tgt) = self.resolve(l, *t) else {
                    return Ok(());
                };
                let before: Vec<_> = self
                    .snapshots(l)
                    .into_iter()
                    .filter(|(k, _)| Some(*k) != tgt.inst)
                    .collect();
                let fp = self.fmus[l].f.FreeInstance;
                // SAFETY: the FMU must accept any pointer here (it checks its live set).
                let ((), dt) = timed(index, || unsafe { fp(tgt.ptr) });
                self.calls += 1;
                if self.tracing {
                    self.trace
                        .push(format!("{index:>3}  fmi2FreeInstance({})", tgt.desc));
                }
                if dt > self.hang {
                    return Err(self.finding(
                        l,
                        "P6",
                        "fmi2FreeInstance",
                        format!("took {:.2} s", dt.as_secs_f64()),
                    ));
                }
                for (k, b) in &before {
                    if self.snapshot(*k).as_ref() != Some(b) {
                        return Err(self.finding(
                            l,
                            "P4",
                            "fmi2FreeInstance",
                            format!(
                                "fmi2FreeInstance({}) changed another instance, {}",
                                tgt.desc,
                                self.inst_desc(*k)
                            ),
                        ));
                    }
                }
                if let Some(k) = tgt.inst {
                    self.insts[k].live = false;
                    self.freed.push(tgt.ptr);
                    self.saved.retain(|_, s| s.owner != k);
                }
                Ok(())
            }
            _ => self.component_call(c),
        }
    }

    fn instantiate(
        &mut self,
        l: usize,
        kind: InstKind,
        logging_on: bool,
        visible: bool,
    ) -> Result<(), Finding> {
        if self.live(l).len() >= MAX_LIVE {
            return Ok(());
        }
        let fmu = self.fmus[l];
        let id = self.insts.len();
        let rec = Box::new(LogRecord::default());
        let env = if kind == InstKind::NullEnvironment {
            null_mut()
        } else {
            &*rec as *const LogRecord as *mut c_void
        };
        let callbacks = Box::new(CallbackFunctions::new(kind != InstKind::NullLogger, env));
        let name = CString::new(format!("{}#{id}", fmu.name)).unwrap_or_default();
        let guid = match kind {
            InstKind::WrongGuid => "{00000000-0000-0000-0000-000000000000}".to_string(),
            InstKind::OtherGuid => self.fmus[1 - l].guid.clone(),
            _ => fmu.guid.clone(),
        };
        let guid = CString::new(guid).unwrap_or_default();
        let resource = c"file:///nonexistent/resources/";
        let name_ptr = match kind {
            InstKind::EmptyName => c"".as_ptr(),
            InstKind::NullName => null(),
            _ => name.as_ptr(),
        };
        let guid_ptr = if kind == InstKind::NullGuid {
            null()
        } else {
            guid.as_ptr()
        };
        let resource_ptr = if kind == InstKind::NullResource {
            null()
        } else {
            resource.as_ptr()
        };
        let fmu_type = match kind {
            InstKind::ModelExchange => 0,
            InstKind::BadType(t) => t,
            _ => ffi::CO_SIMULATION,
        };
        let functions: *const CallbackFunctions = if kind == InstKind::NullFunctions {
            null()
        } else {
            &*callbacks
        };
        let fp = fmu.f.Instantiate;
        // SAFETY: every pointer is NULL or valid for the duration of the call (the callback
        // struct and the log record live until the end of the sequence).
        let (ptr, dt) = timed(self.index, || unsafe {
            fp(
                name_ptr,
                fmu_type,
                guid_ptr,
                resource_ptr,
                functions,
                c_int::from(visible),
                c_int::from(logging_on),
            )
        });
        self.calls += 1;
        let logs = rec.drain();
        let args = format!("{kind:?}, loggingOn={logging_on}");
        if self.tracing {
            let r = if ptr.is_null() {
                "NULL".to_string()
            } else {
                format!("{}#{id}", fmu.name)
            };
            self.trace.push(format!(
                "{:>3}  fmi2Instantiate({}, {args}) -> {r}{}",
                self.index,
                fmu.name,
                log_summary(&logs)
            ));
        }
        let counted = if ptr.is_null() { ERROR } else { OK };
        self.count(l, "fmi2Instantiate", counted, dt);
        let mut result = Ok(());
        if dt > self.hang {
            result = Err(self.finding(
                l,
                "P6",
                "fmi2Instantiate",
                format!("took {:.2} s", dt.as_secs_f64()),
            ));
        } else if kind.must_fail() && !ptr.is_null() {
            result = Err(self.finding(
                l,
                "P8",
                kind.label(),
                format!("fmi2Instantiate({args}) returned an instance, not NULL"),
            ));
        } else if !kind.must_fail() && ptr.is_null() {
            result = Err(self.finding(
                l,
                "P8",
                kind.label(),
                format!(
                    "fmi2Instantiate({args}) with valid arguments returned NULL{}",
                    log_summary(&logs)
                ),
            ));
        }
        if ptr.is_null() {
            self.failed_records.push((rec, callbacks));
        } else {
            let attributable = !matches!(
                kind,
                InstKind::NullLogger | InstKind::NullFunctions | InstKind::NullEnvironment
            );
            self.insts.push(Inst {
                lib: l,
                id,
                ptr,
                rec,
                _callbacks: callbacks,
                _name: name,
                info: Info::fresh(),
                log: Logging {
                    attributable,
                    errors: true,
                    reconfigured: false,
                },
                live: true,
            });
        }
        result
    }

    fn component_call(&mut self, c: &Call) -> Result<(), Finding> {
        let Some(t) = c.target() else {
            return Ok(());
        };
        let l = lib_index(c.lib());
        let Some(tgt) = self.resolve(l, t) else {
            return Ok(());
        };
        let before = self.snapshots(l);
        for k in self.live(l) {
            let _ = self.drain(k);
        }
        let mut op = Op {
            fmu: self.fmus[l],
            l,
            ptr: tgt.ptr,
            index: self.index,
            inst: tgt.inst,
            machine: tgt.inst.map(|k| self.insts[k].info.machine),
            invalid: None,
            bad_value: None,
        };
        let made = match c {
            Call::SetDebugLogging { .. }
            | Call::SetupExperiment { .. }
            | Call::EnterInitializationMode { .. }
            | Call::ExitInitializationMode { .. }
            | Call::Terminate { .. }
            | Call::Reset { .. }
            | Call::CancelStep { .. } => self.lifecycle(c, &mut op),
            Call::GetReal { .. }
            | Call::GetInteger { .. }
            | Call::GetBoolean { .. }
            | Call::GetString { .. }
            | Call::SetReal { .. }
            | Call::SetInteger { .. }
            | Call::SetBoolean { .. }
            | Call::SetString { .. } => self.values(c, &mut op),
            Call::GetFMUstate { .. }
            | Call::SetFMUstate { .. }
            | Call::FreeFMUstate { .. }
            | Call::SerializedFMUstateSize { .. }
            | Call::SerializeFMUstate { .. }
            | Call::DeSerializeFMUstate { .. } => self.states(c, &mut op),
            _ => self.stepping(c, &mut op),
        };
        if let Some(detail) = op.bad_value {
            return Err(self.finding(l, "P2", made.function, detail));
        }
        self.finish(Done {
            function: made.function,
            l,
            tgt,
            status: made.status,
            dt: made.dt,
            args: made.args,
            invalid: op.invalid,
            update: made.update,
            before,
        })
    }

    /// fmi2SetDebugLogging, fmi2SetupExperiment, fmi2Enter/ExitInitializationMode, fmi2Terminate, fmi2Reset, fmi2CancelStep.
    fn lifecycle(&self, c: &Call, op: &mut Op<'a>) -> Made {
        let (fmu, ptr, index) = (op.fmu, op.ptr, op.index);
        let f = &fmu.f;
        let mut refuse = |why: String| op.refuse(why);
        let mut update = Update::None;
        let args;
        let function: &'static str;
        let (status, dt);
        match c {
            Call::SetDebugLogging { on, cats, .. } => {
                function = "fmi2SetDebugLogging";
                let owned: Vec<CString> = match cats {
                    Cats::Names(v) => v
                        .iter()
                        .map(|s| CString::new(*s).unwrap_or_default())
                        .collect(),
                    _ => vec![],
                };
                let mut ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
                let (array, n) = match cats {
                    Cats::Names(v) => {
                        for name in v {
                            if !fmu.log_categories.iter().any(|c| c == name) {
                                refuse(format!("{name:?} is no log category of the FMU"));
                            }
                        }
                        update = Update::Logging {
                            on: *on,
                            cats: v.clone(),
                        };
                        (if v.is_empty() { null() } else { ptrs.as_ptr() }, v.len())
                    }
                    Cats::NullArray => {
                        refuse("categories is NULL with nCategories = 2".into());
                        (null(), 2)
                    }
                    Cats::NullElement => {
                        ptrs = vec![c"logAll".as_ptr(), null()];
                        refuse("a category is NULL".into());
                        (ptrs.as_ptr(), 2)
                    }
                };
                args = format!("loggingOn={on}, {cats:?}");
                // SAFETY: `array` is NULL or holds `n` pointers (NUL-terminated strings or NULL).
                (status, dt) = timed(index, || unsafe {
                    (f.SetDebugLogging)(ptr, c_int::from(*on), n, array)
                });
            }
            Call::SetupExperiment {
                tolerance,
                start,
                stop,
                ..
            } => {
                function = "fmi2SetupExperiment";
                let (defined, stop_time) = match *stop {
                    Stop::Undefined(x) => (false, x),
                    Stop::Rel(d) => (true, start + d),
                    Stop::Abs(x) => (true, x),
                };
                if !start.is_finite() {
                    refuse("startTime is not finite".into());
                }
                if defined && !(stop_time.is_finite() && stop_time >= *start) {
                    refuse("stopTime is not finite or < startTime".into());
                }
                update = Update::Setup {
                    start: *start,
                    stop: defined.then_some(stop_time),
                };
                args = format!(
                    "tolerance={}, startTime={}, stopTime={}{}",
                    tolerance.map_or("undefined".into(), real_text),
                    real_text(*start),
                    real_text(stop_time),
                    if defined { "" } else { " (undefined)" }
                );
                let (td, tv) = (c_int::from(tolerance.is_some()), tolerance.unwrap_or(0.0));
                // SAFETY: scalar arguments only.
                (status, dt) = timed(index, || unsafe {
                    (f.SetupExperiment)(ptr, td, tv, *start, c_int::from(defined), stop_time)
                });
            }
            Call::EnterInitializationMode { .. }
            | Call::ExitInitializationMode { .. }
            | Call::Terminate { .. }
            | Call::Reset { .. }
            | Call::CancelStep { .. } => {
                let fp;
                (function, fp, update) = match c {
                    Call::EnterInitializationMode { .. } => (
                        "fmi2EnterInitializationMode",
                        f.EnterInitializationMode,
                        Update::Machine(Machine::InitializationMode),
                    ),
                    Call::ExitInitializationMode { .. } => (
                        "fmi2ExitInitializationMode",
                        f.ExitInitializationMode,
                        Update::Exit,
                    ),
                    Call::Terminate { .. } => (
                        "fmi2Terminate",
                        f.Terminate,
                        Update::Machine(Machine::Terminated),
                    ),
                    Call::Reset { .. } => ("fmi2Reset", f.Reset, Update::Reset),
                    _ => ("fmi2CancelStep", f.CancelStep, Update::None),
                };
                args = String::new();
                // SAFETY: the component argument only.
                (status, dt) = timed(index, || unsafe { fp(ptr) });
            }
            _ => unreachable!("not a lifecycle call"),
        }
        Made {
            function,
            args,
            status,
            dt,
            update,
        }
    }

    /// fmi2Get/Set Real, Integer, Boolean, String.
    fn values(&self, c: &Call, op: &mut Op<'a>) -> Made {
        let (fmu, l, ptr, index, machine) = (op.fmu, op.l, op.ptr, op.index, op.machine);
        let f = &fmu.f;
        let mut refuse = |why: String| op.refuse(why);
        let update = Update::None;
        let args;
        let function: &'static str;
        let (status, dt);
        match c {
            Call::GetReal { vrs, nulls, .. } => {
                function = "fmi2GetReal";
                let vr: Vec<u32> = vrs.iter().map(|s| self.vr(l, *s, Ty::Real)).collect();
                let mut out = vec![0.0f64; vr.len()];
                self.check_vrs(l, &vr, Ty::Real, *nulls, &mut refuse);
                args = self.vrs_text(l, &vr, Ty::Real, *nulls);
                let (vp, op) = array_ptrs(&vr, &mut out, *nulls);
                // SAFETY: arrays of vr.len() elements or NULL.
                (status, dt) = timed(index, || unsafe { (f.GetReal)(ptr, vp, vr.len(), op) });
            }
            Call::GetInteger { vrs, nulls, .. } | Call::GetBoolean { vrs, nulls, .. } => {
                let (ty, fp) = match c {
                    Call::GetInteger { .. } => {
                        function = "fmi2GetInteger";
                        (Ty::Integer, f.GetInteger)
                    }
                    _ => {
                        function = "fmi2GetBoolean";
                        (Ty::Boolean, f.GetBoolean)
                    }
                };
                let vr: Vec<u32> = vrs.iter().map(|s| self.vr(l, *s, ty)).collect();
                let mut out = vec![0 as c_int; vr.len()];
                self.check_vrs(l, &vr, ty, *nulls, &mut refuse);
                args = self.vrs_text(l, &vr, ty, *nulls);
                let (vp, op) = array_ptrs(&vr, &mut out, *nulls);
                // SAFETY: arrays of vr.len() elements or NULL.
                (status, dt) = timed(index, || unsafe { fp(ptr, vp, vr.len(), op) });
            }
            Call::GetString { vrs, nulls, .. } => {
                function = "fmi2GetString";
                let vr: Vec<u32> = vrs.iter().map(|s| self.vr(l, *s, Ty::Other)).collect();
                let mut out = vec![null::<c_char>(); vr.len()];
                if !vr.is_empty() {
                    refuse("the FMU has no String variables".into());
                }
                args = self.vrs_text(l, &vr, Ty::Other, *nulls);
                let (vp, op) = array_ptrs(&vr, &mut out, *nulls);
                // SAFETY: arrays of vr.len() elements or NULL.
                (status, dt) = timed(index, || unsafe { (f.GetString)(ptr, vp, vr.len(), op) });
            }
            Call::SetReal { items, nulls, .. } => {
                function = "fmi2SetReal";
                let vr: Vec<u32> = items
                    .iter()
                    .map(|(s, _)| self.vr(l, *s, Ty::Real))
                    .collect();
                let vals: Vec<f64> = items
                    .iter()
                    .zip(&vr)
                    .map(|((_, v), r)| self.real_value(l, *r, *v))
                    .collect();
                self.check_vrs(l, &vr, Ty::Real, *nulls, &mut refuse);
                self.check_settable(l, &vr, Ty::Real, machine, &mut refuse);
                for (r, x) in vr.iter().zip(&vals) {
                    if fmu
                        .by_vr(*r, Ty::Real)
                        .is_some_and(|v| v.causality == Caus::Input)
                        && !x.is_finite()
                    {
                        refuse(format!("the input value {x} is not finite"));
                    }
                }
                args = self.values_text(
                    l,
                    &vr,
                    Ty::Real,
                    &vals.iter().map(|x| real_text(*x)).collect::<Vec<_>>(),
                    *nulls,
                );
                let (vp, xp) = in_ptrs(&vr, &vals, *nulls);
                // SAFETY: arrays of vr.len() elements or NULL.
                (status, dt) = timed(index, || unsafe { (f.SetReal)(ptr, vp, vr.len(), xp) });
            }
            Call::SetInteger { items, nulls, .. } | Call::SetBoolean { items, nulls, .. } => {
                let (ty, fp) = match c {
                    Call::SetInteger { .. } => {
                        function = "fmi2SetInteger";
                        (Ty::Integer, f.SetInteger)
                    }
                    _ => {
                        function = "fmi2SetBoolean";
                        (Ty::Boolean, f.SetBoolean)
                    }
                };
                let vr: Vec<u32> = items.iter().map(|(s, _)| self.vr(l, *s, ty)).collect();
                let vals: Vec<c_int> = items.iter().map(|(_, v)| *v).collect();
                self.check_vrs(l, &vr, ty, *nulls, &mut refuse);
                self.check_settable(l, &vr, ty, machine, &mut refuse);
                args = self.values_text(
                    l,
                    &vr,
                    ty,
                    &vals.iter().map(|x| x.to_string()).collect::<Vec<_>>(),
                    *nulls,
                );
                let (vp, xp) = in_ptrs(&vr, &vals, *nulls);
                // SAFETY: arrays of vr.len() elements or NULL.
                (status, dt) = timed(index, || unsafe { fp(ptr, vp, vr.len(), xp) });
            }
            Call::SetString { vrs, nulls, .. } => {
                function = "fmi2SetString";
                let vr: Vec<u32> = vrs.iter().map(|s| self.vr(l, *s, Ty::Other)).collect();
                let vals = vec![c"text".as_ptr(); vr.len()];
                if !vr.is_empty() {
                    refuse("the FMU has no String variables".into());
                }
                args = self.vrs_text(l, &vr, Ty::Other, *nulls);
                let (vp, xp) = in_ptrs(&vr, &vals, *nulls);
                // SAFETY: arrays of vr.len() elements or NULL.
                (status, dt) = timed(index, || unsafe { (f.SetString)(ptr, vp, vr.len(), xp) });
            }
            _ => unreachable!("not a values call"),
        }
        Made {
            function,
            args,
            status,
            dt,
            update,
        }
    }

    /// The FMU-state functions.
    fn states(&self, c: &Call, op: &mut Op<'a>) -> Made {
        let (fmu, l, ptr, index, inst) = (op.fmu, op.l, op.ptr, op.index, op.inst);
        let f = &fmu.f;
        let mut refuse = |why: String| op.refuse(why);
        let mut update = Update::None;
        let args;
        let function: &'static str;
        let (status, dt);
        match c {
            Call::GetFMUstate { slot, .. } => {
                function = "fmi2GetFMUstate";
                let (mut var, null_ptr) = self.slot(*slot);
                if null_ptr {
                    refuse("FMUstate is NULL".into());
                } else if let Some(k) = inst {
                    if !var.is_null() && !self.owned(l, k, var) {
                        refuse(format!("*FMUstate is {}", self.state_desc(var)));
                    }
                }
                args = if null_ptr {
                    "NULL".into()
                } else {
                    format!("&({})", self.state_desc(var))
                };
                let p: *mut FmuState = if null_ptr { null_mut() } else { &mut var };
                // SAFETY: p is NULL or points to a host variable.
                (status, dt) = timed(index, || unsafe { (f.GetFMUstate)(ptr, p) });
                update = Update::Got { addr: var as usize };
            }
            Call::SetFMUstate { state, .. } => {
                function = "fmi2SetFMUstate";
                let s = self.state_ptr(*state);
                if let Some(k) = inst {
                    if !self.owned(l, k, s) {
                        refuse(format!("FMUstate is {}", self.state_desc(s)));
                    }
                }
                args = self.state_desc(s);
                // SAFETY: the FMU must check the handle before using it.
                (status, dt) = timed(index, || unsafe { (f.SetFMUstate)(ptr, s) });
                update = Update::Restore { addr: s as usize };
            }
            Call::FreeFMUstate { slot, .. } => {
                function = "fmi2FreeFMUstate";
                let (mut var, null_ptr) = self.slot(*slot);
                let addr = var as usize;
                if let Some(k) = inst {
                    if !null_ptr && !var.is_null() && !self.owned(l, k, var) {
                        refuse(format!("*FMUstate is {}", self.state_desc(var)));
                    }
                }
                args = if null_ptr {
                    "NULL".into()
                } else {
                    format!("&({})", self.state_desc(var))
                };
                let p: *mut FmuState = if null_ptr { null_mut() } else { &mut var };
                // SAFETY: p is NULL or points to a host variable.
                (status, dt) = timed(index, || unsafe { (f.FreeFMUstate)(ptr, p) });
                update = Update::Free { addr };
            }
            Call::SerializedFMUstateSize {
                state, null_size, ..
            } => {
                function = "fmi2SerializedFMUstateSize";
                let s = self.state_ptr(*state);
                if let Some(k) = inst {
                    if !self.owned(l, k, s) {
                        refuse(format!("FMUstate is {}", self.state_desc(s)));
                    }
                }
                if *null_size {
                    refuse("size is NULL".into());
                }
                args = format!(
                    "{}{}",
                    self.state_desc(s),
                    if *null_size { ", size=NULL" } else { "" }
                );
                let mut n = 0usize;
                let np: *mut usize = if *null_size { null_mut() } else { &mut n };
                // SAFETY: np is NULL or a host variable.
                (status, dt) = timed(index, || unsafe { (f.SerializedFMUstateSize)(ptr, s, np) });
            }
            Call::SerializeFMUstate { state, buf, .. } => {
                function = "fmi2SerializeFMUstate";
                let s = self.state_ptr(*state);
                let owned = inst.is_some_and(|k| self.owned(l, k, s));
                let n = if owned {
                    inst.and_then(|k| self.serialized_size(k, s)).unwrap_or(256)
                } else {
                    256
                };
                if !owned && inst.is_some() {
                    refuse(format!("FMUstate is {}", self.state_desc(s)));
                }
                let size = match buf {
                    Buf::Exact | Buf::Null => n,
                    Buf::Larger => n + 16,
                    Buf::Smaller => n.saturating_sub(1),
                    Buf::Zero => 0,
                };
                if matches!(buf, Buf::Smaller | Buf::Zero | Buf::Null) {
                    refuse(format!("the buffer ({buf:?}) cannot hold the state"));
                }
                let mut bytes = vec![0u8; size.max(1)];
                let bp: *mut c_char = if *buf == Buf::Null {
                    null_mut()
                } else {
                    bytes.as_mut_ptr() as *mut c_char
                };
                args = format!("{}, buffer {buf:?} ({size} bytes)", self.state_desc(s));
                // SAFETY: bp is NULL or a buffer of at least `size` bytes.
                (status, dt) = timed(index, || unsafe { (f.SerializeFMUstate)(ptr, s, bp, size) });
                if owned && size >= n {
                    bytes.truncate(n);
                    update = Update::Serialized {
                        addr: s as usize,
                        bytes,
                    };
                }
            }
            Call::DeSerializeFMUstate {
                blob,
                mutation,
                slot,
                ..
            } => {
                function = "fmi2DeSerializeFMUstate";
                let (mut bytes, origin, what) = match blob {
                    BlobSel::Latest => match self.blobs.last() {
                        Some(b) => (
                            b.bytes.clone(),
                            Some((b.lib, b.info)),
                            format!("blob#{}", self.blobs.len() - 1),
                        ),
                        None => (b"F2SLAVE\0no blob yet".to_vec(), None, "junk bytes".into()),
                    },
                    BlobSel::Any(k) => {
                        if self.blobs.is_empty() {
                            (b"F2SLAVE\0no blob yet".to_vec(), None, "junk bytes".into())
                        } else {
                            let i = *k as usize % self.blobs.len();
                            let b = &self.blobs[i];
                            (b.bytes.clone(), Some((b.lib, b.info)), format!("blob#{i}"))
                        }
                    }
                    BlobSel::Bytes(v) => (v.clone(), None, format!("{} random bytes", v.len())),
                };
                let what = match origin {
                    Some((bl, info)) => format!(
                        "{what} of {} saved in {:?}",
                        self.fmus[bl].name, info.machine
                    ),
                    None => what,
                };
                let mut valid = origin.is_some_and(|(bl, _)| bl == l);
                let mut size = bytes.len();
                let mut null_bytes = false;
                let len = bytes.len();
                match *mutation {
                    Mutation::None => {}
                    Mutation::BitFlip(p, b) if len > 0 => {
                        bytes[p as usize % len] ^= 1 << (b % 8);
                        valid = false;
                    }
                    Mutation::Truncate(n) if len > 0 => {
                        size = len - (1 + n as usize % len);
                        valid = false;
                    }
                    Mutation::Extend(x) => {
                        bytes.push(x);
                        size += 1;
                        valid = false;
                    }
                    Mutation::Empty => {
                        size = 0;
                        valid = false;
                    }
                    Mutation::NullPtr => {
                        null_bytes = true;
                        valid = false;
                    }
                    _ => {}
                }
                if !valid {
                    refuse(format!(
                        "the bytes are no valid state of this FMU ({what}, {mutation:?})"
                    ));
                }
                let (mut var, null_ptr) = self.slot(*slot);
                if null_ptr {
                    refuse("FMUstate is NULL".into());
                }
                args = format!(
                    "{what}, {mutation:?} ({size} bytes), {}",
                    if null_ptr {
                        "NULL".into()
                    } else {
                        format!("&({})", self.state_desc(var))
                    }
                );
                let bp: *const c_char = if null_bytes {
                    null()
                } else {
                    bytes.as_ptr() as *const c_char
                };
                let p: *mut FmuState = if null_ptr { null_mut() } else { &mut var };
                // SAFETY: bp is NULL or holds at least `size` bytes; p is NULL or a host variable.
                (status, dt) = timed(index, || unsafe {
                    (f.DeSerializeFMUstate)(ptr, bp, size, p)
                });
                update = Update::Deserialized {
                    addr: var as usize,
                    info: if valid { origin.map(|(_, i)| i) } else { None },
                };
            }
            _ => unreachable!("not a states call"),
        }
        Made {
            function,
            args,
            status,
            dt,
            update,
        }
    }

    /// Directional and input/output derivatives, fmi2DoStep, the status getters.
    fn stepping(&self, c: &Call, op: &mut Op<'a>) -> Made {
        let (fmu, l, ptr, index, inst) = (op.fmu, op.l, op.ptr, op.index, op.inst);
        let f = &fmu.f;
        let mut refuse = |why: String| op.refuse(why);
        let mut update = Update::None;
        let args;
        let function: &'static str;
        let (status, dt);
        match c {
            Call::GetDirectionalDerivative {
                unknowns,
                knowns,
                nulls,
                ..
            } => {
                function = "fmi2GetDirectionalDerivative";
                let u: Vec<u32> = unknowns.iter().map(|s| self.vr(l, *s, Ty::Real)).collect();
                let k: Vec<u32> = knowns.iter().map(|s| self.vr(l, *s, Ty::Real)).collect();
                let dk = vec![1.0f64; k.len()];
                let mut du = vec![0.0f64; u.len()];
                args = format!(
                    "unknowns {u:?}, knowns {k:?}{}",
                    if *nulls { ", all arrays NULL" } else { "" }
                );
                let (up, kp, dkp, dup) = if *nulls {
                    (null(), null(), null(), null_mut())
                } else {
                    (u.as_ptr(), k.as_ptr(), dk.as_ptr(), du.as_mut_ptr())
                };
                // SAFETY: arrays of the passed lengths or NULL.
                (status, dt) = timed(index, || unsafe {
                    (f.GetDirectionalDerivative)(ptr, up, u.len(), kp, k.len(), dkp, dup)
                });
            }
            Call::SetRealInputDerivatives { items, nulls, .. } => {
                function = "fmi2SetRealInputDerivatives";
                let vr: Vec<u32> = items
                    .iter()
                    .map(|(s, _, _)| self.vr(l, *s, Ty::Real))
                    .collect();
                let orders: Vec<c_int> = items.iter().map(|(_, o, _)| *o).collect();
                let vals: Vec<f64> = items
                    .iter()
                    .zip(&vr)
                    .map(|((_, _, v), r)| self.real_value(l, *r, *v))
                    .collect();
                self.check_vrs(l, &vr, Ty::Real, *nulls, &mut refuse);
                for ((r, o), x) in vr.iter().zip(&orders).zip(&vals) {
                    if !fmu
                        .by_vr(*r, Ty::Real)
                        .is_some_and(|v| v.causality == Caus::Input)
                    {
                        refuse(format!(
                            "{} is no Real input",
                            self.vr_desc(l, *r, Ty::Real)
                        ));
                    }
                    if *o < 1 {
                        refuse(format!("derivative order {o} < 1"));
                    }
                    if !x.is_finite() {
                        refuse(format!("derivative value {x} is not finite"));
                    }
                }
                args = self.values_text(
                    l,
                    &vr,
                    Ty::Real,
                    &orders
                        .iter()
                        .zip(&vals)
                        .map(|(o, x)| format!("d{o} {}", real_text(*x)))
                        .collect::<Vec<_>>(),
                    *nulls,
                );
                let (vp, xp) = in_ptrs(&vr, &vals, *nulls);
                let opp = if *nulls == Nulls::Order && !vr.is_empty() {
                    null()
                } else {
                    orders.as_ptr()
                };
                // SAFETY: arrays of vr.len() elements or NULL.
                (status, dt) = timed(index, || unsafe {
                    (f.SetRealInputDerivatives)(ptr, vp, vr.len(), opp, xp)
                });
            }
            Call::GetRealOutputDerivatives { items, nulls, .. } => {
                function = "fmi2GetRealOutputDerivatives";
                let vr: Vec<u32> = items
                    .iter()
                    .map(|(s, _)| self.vr(l, *s, Ty::Real))
                    .collect();
                let orders: Vec<c_int> = items.iter().map(|(_, o)| *o).collect();
                let mut out = vec![0.0f64; vr.len()];
                self.check_vrs(l, &vr, Ty::Real, *nulls, &mut refuse);
                let max = fmu.max_output_derivative_order as c_int;
                for (r, o) in vr.iter().zip(&orders) {
                    if !fmu
                        .by_vr(*r, Ty::Real)
                        .is_some_and(|v| v.causality == Caus::Output)
                    {
                        refuse(format!(
                            "{} is no Real output",
                            self.vr_desc(l, *r, Ty::Real)
                        ));
                    }
                    if !(1..=max).contains(o) {
                        refuse(format!(
                            "order {o} is outside 1..={max} (maxOutputDerivativeOrder)"
                        ));
                    }
                }
                args = self.values_text(
                    l,
                    &vr,
                    Ty::Real,
                    &orders
                        .iter()
                        .map(|o| format!("order {o}"))
                        .collect::<Vec<_>>(),
                    *nulls,
                );
                let (vp, op) = array_ptrs(&vr, &mut out, *nulls);
                let opp = if *nulls == Nulls::Order && !vr.is_empty() {
                    null()
                } else {
                    orders.as_ptr()
                };
                // SAFETY: arrays of vr.len() elements or NULL.
                (status, dt) = timed(index, || unsafe {
                    (f.GetRealOutputDerivatives)(ptr, vp, vr.len(), opp, op)
                });
            }
            Call::DoStep {
                tc,
                h,
                no_set_prior,
                ..
            } => {
                function = "fmi2DoStep";
                let now = inst.map_or(0.0, |k| self.insts[k].info.time);
                let point = match *tc {
                    Tc::Current => now,
                    Tc::Plus(x) => now + x,
                    Tc::Scaled(x) => now * (1.0 + x),
                    Tc::Abs(x) => x,
                };
                if !(h.is_finite() && *h > 0.0) {
                    refuse(format!("communicationStepSize = {h} is not finite and > 0"));
                }
                if !point.is_finite() || (point - now).abs() > 1e-8 * now.abs().max(1.0) {
                    refuse(format!(
                        "currentCommunicationPoint = {point} is not the current time {now}"
                    ));
                }
                if let Some(stop) = inst.and_then(|k| self.insts[k].info.stop) {
                    if point + h > stop + 1e-8 * stop.abs().max(1.0) {
                        refuse(format!(
                            "the step to {} goes past stopTime = {stop}",
                            point + h
                        ));
                    }
                }
                args = format!(
                    "tc={} ({tc:?}), h={}, noSetFMUStatePriorToCurrentPoint={no_set_prior}",
                    real_text(point),
                    real_text(*h)
                );
                // SAFETY: scalar arguments only.
                (status, dt) = timed(index, || unsafe {
                    (f.DoStep)(ptr, point, *h, c_int::from(*no_set_prior))
                });
                update = Update::Step { end: point + h };
            }
            Call::GetStatus {
                kind, null_value, ..
            }
            | Call::GetIntegerStatus {
                kind, null_value, ..
            }
            | Call::GetBooleanStatus {
                kind, null_value, ..
            } => {
                let (fp, provided) = match c {
                    Call::GetStatus { .. } => {
                        function = "fmi2GetStatus";
                        (f.GetStatus, Some(ffi::DO_STEP_STATUS))
                    }
                    Call::GetIntegerStatus { .. } => {
                        function = "fmi2GetIntegerStatus";
                        (f.GetIntegerStatus, None)
                    }
                    _ => {
                        function = "fmi2GetBooleanStatus";
                        (f.GetBooleanStatus, Some(ffi::TERMINATED))
                    }
                };
                if *null_value {
                    refuse("value is NULL".into());
                }
                if provided != Some(*kind) {
                    refuse(format!("status kind {kind} is not provided"));
                }
                args = format!(
                    "kind={kind}{}",
                    if *null_value { ", value=NULL" } else { "" }
                );
                let mut v: c_int = -7;
                let vp: *mut c_int = if *null_value { null_mut() } else { &mut v };
                // SAFETY: vp is NULL or a host variable.
                (status, dt) = timed(index, || unsafe { fp(ptr, *kind, vp) });
                if function == "fmi2GetStatus" && status == OK && !(0..=4).contains(&v) {
                    op.bad_value = Some(format!("fmi2GetStatus gave the status value {v}"));
                }
            }
            Call::GetRealStatus {
                kind, null_value, ..
            } => {
                function = "fmi2GetRealStatus";
                if *null_value {
                    refuse("value is NULL".into());
                }
                if *kind != ffi::LAST_SUCCESSFUL_TIME {
                    refuse(format!("status kind {kind} is not provided"));
                }
                args = format!(
                    "kind={kind}{}",
                    if *null_value { ", value=NULL" } else { "" }
                );
                let mut v = f64::NAN;
                let vp: *mut f64 = if *null_value { null_mut() } else { &mut v };
                // SAFETY: vp is NULL or a host variable.
                (status, dt) = timed(index, || unsafe { (f.GetRealStatus)(ptr, *kind, vp) });
            }
            Call::GetStringStatus {
                kind, null_value, ..
            } => {
                function = "fmi2GetStringStatus";
                args = format!(
                    "kind={kind}{}",
                    if *null_value { ", value=NULL" } else { "" }
                );
                let mut v: *const c_char = null();
                let vp: *mut *const c_char = if *null_value { null_mut() } else { &mut v };
                // SAFETY: vp is NULL or a host variable.
                (status, dt) = timed(index, || unsafe { (f.GetStringStatus)(ptr, *kind, vp) });
            }

            _ => unreachable!("not a stepping call"),
        }
        Made {
            function,
            args,
            status,
            dt,
            update,
        }
    }

    /// The `fmi2FMUstate*` argument: (the variable's initial value, pass NULL instead).
    fn slot(&self, s: Slot) -> (FmuState, bool) {
        match s {
            Slot::NullPtr => (null_mut(), true),
            Slot::Holding(sel) => (self.state_ptr(sel), false),
        }
    }

    fn check_vrs(
        &self,
        l: usize,
        vr: &[u32],
        ty: Ty,
        nulls: Nulls,
        refuse: &mut impl FnMut(String),
    ) {
        if !vr.is_empty() && matches!(nulls, Nulls::Vr | Nulls::Value) {
            refuse(format!("{nulls:?} array is NULL with n = {}", vr.len()));
        }
        for r in vr {
            if self.fmus[l].by_vr(*r, ty).is_none() {
                refuse(format!(
                    "{} is no {} variable",
                    self.vr_desc(l, *r, ty),
                    ty_name(ty)
                ));
            }
        }
    }

    fn check_settable(
        &self,
        l: usize,
        vr: &[u32],
        ty: Ty,
        machine: Option<Machine>,
        refuse: &mut impl FnMut(String),
    ) {
        for r in vr {
            if let Some(v) = self.fmus[l].by_vr(*r, ty) {
                let ok = match v.causality {
                    Caus::Input => true,
                    Caus::Parameter => matches!(
                        machine,
                        Some(Machine::Instantiated | Machine::InitializationMode)
                    ),
                    _ => false,
                };
                if !ok {
                    refuse(format!(
                        "{} ({:?}, {}) cannot be set in state {machine:?}",
                        v.name, v.causality, v.variability
                    ));
                }
            }
        }
    }

    fn vrs_text(&self, l: usize, vr: &[u32], ty: Ty, nulls: Nulls) -> String {
        let list: Vec<String> = vr.iter().map(|r| self.vr_desc(l, *r, ty)).collect();
        format!("[{}]{}", list.join(", "), nulls_text(nulls, vr.len()))
    }

    fn values_text(&self, l: usize, vr: &[u32], ty: Ty, vals: &[String], nulls: Nulls) -> String {
        let list: Vec<String> = vr
            .iter()
            .zip(vals)
            .map(|(r, v)| format!("{} = {v}", self.vr_desc(l, *r, ty)))
            .collect();
        format!("[{}]{}", list.join(", "), nulls_text(nulls, vr.len()))
    }
}

fn nulls_text(nulls: Nulls, n: usize) -> String {
    match nulls {
        Nulls::None => String::new(),
        _ if n == 0 => format!(" ({nulls:?} NULL, n = 0)"),
        _ => format!(" ({nulls:?} array NULL)"),
    }
}

/// (vr pointer, output pointer) with the NULLs of `nulls` (only when n > 0: with n = 0 the
/// pointers are NULL anyway, which is valid).
fn array_ptrs<T>(vr: &[u32], out: &mut [T], nulls: Nulls) -> (*const u32, *mut T) {
    if vr.is_empty() {
        return (null(), null_mut());
    }
    (
        if nulls == Nulls::Vr {
            null()
        } else {
            vr.as_ptr()
        },
        if nulls == Nulls::Value {
            null_mut()
        } else {
            out.as_mut_ptr()
        },
    )
}

fn in_ptrs<T>(vr: &[u32], vals: &[T], nulls: Nulls) -> (*const u32, *const T) {
    if vr.is_empty() {
        return (null(), null());
    }
    (
        if nulls == Nulls::Vr {
            null()
        } else {
            vr.as_ptr()
        },
        if nulls == Nulls::Value {
            null()
        } else {
            vals.as_ptr()
        },
    )
}
