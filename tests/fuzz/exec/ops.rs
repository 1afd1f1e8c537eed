//! The calls: resolving each call's arguments, knowing which of them the FMUs must refuse,
//! making the call, and what it changes in the host's model when it succeeds.
//!
//! This file dispatches a call and holds the argument helpers the groups share; the calls are
//! in `instantiate`, `lifecycle` (setup, initialization, terminate, reset), `values` (get/set),
//! `states` (FMU states), `stepping` (derivatives, fmi2DoStep, status getters) and
//! `model_exchange` (the ten Model Exchange functions).

use std::ptr::{null, null_mut};

use super::super::calls::{Call, Nulls, Slot};
use super::super::ffi::{Caus, Component, Fmu, FmuState, Status, Ty};
use super::super::model::Machine;
use super::{lib_index, timed, ty_name, Done, Exec, Finding, Update};

mod instantiate;
mod lifecycle;
mod model_exchange;
mod states;
mod stepping;
mod values;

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
    /// A finding about what the call returned, reported after the checks of every call:
    /// (property, detail).
    late: Option<(&'static str, String)>,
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
            late: None,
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
            Call::Me { .. } => self.model_exchange(c, &mut op),
            _ => self.stepping(c, &mut op),
        };
        if let Some(detail) = op.bad_value {
            return Err(self.finding(l, "P2", made.function, detail));
        }
        let late = op.late.take().map(|(property, detail)| {
            let args = if made.args.is_empty() {
                String::new()
            } else {
                format!(" ({})", made.args)
            };
            (property, format!("{detail}{args}"))
        });
        let function = made.function;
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
        })?;
        match late {
            Some((property, detail)) => Err(self.finding(l, property, function, detail)),
            None => Ok(()),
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
