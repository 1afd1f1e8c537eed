//! The ten Model Exchange calls (`Call::Me`): their arguments (array lengths against the
//! declared nx and ni, NULL arrays, non-finite or huge times and states), the call, and what
//! the host checks of the values returned with fmi2OK/fmi2Warning: every array element finite
//! (P5), nominals > 0 and the fmi2Boolean flags 0 or 1 (P2), a next event time ahead
//! (P2), and `valuesOfContinuousStatesChanged = fmi2False` only when the event iteration left
//! the continuous states as they were (P11).

use std::ffi::c_int;
use std::ptr::{null, null_mut};

use super::{Made, Op};
use crate::fuzz::calls::{Call, Len, MeCall, StatesSel, TimeSel};
use crate::fuzz::exec::{guarded, real_text, timed, Exec, Update};
use crate::fuzz::ffi::{EventInfo, FnGetArray, Fns, OK, WARNING};
use crate::fuzz::model::Machine;

/// The largest |time| and |state| the FrictionWedge FMU accepts (README, Limits).
const MAX_STATE: f64 = 1e100;

fn length(n: Len, declared: usize) -> usize {
    match n {
        Len::Declared => declared,
        Len::Off(d) => declared.saturating_add_signed(isize::from(d)),
    }
}

fn list(x: &[f64]) -> String {
    let v: Vec<String> = x.iter().map(|v| real_text(*v)).collect();
    format!("[{}]", v.join(", "))
}

fn flag_ok(b: c_int) -> bool {
    b == 0 || b == 1
}

impl<'a> Exec<'a> {
    /// One of the host's own reads of an ME array of instance `k` (not counted, logs dropped).
    pub(in crate::fuzz::exec) fn me_read(
        &self,
        k: usize,
        read: impl Fn(&Fns) -> FnGetArray,
        n: usize,
    ) -> Option<Vec<f64>> {
        let i = &self.insts[k];
        let fp = read(&self.fmus[i.lib].f);
        let mut out = vec![f64::NAN; n];
        // SAFETY: a live instance, an array of n elements.
        let st = guarded(self.index, || unsafe { fp(i.ptr, out.as_mut_ptr(), n) });
        let _ = self.drain(k);
        (st == OK || st == WARNING).then_some(out)
    }

    /// The Model Exchange functions.
    pub(super) fn model_exchange(&self, c: &Call, op: &mut Op<'a>) -> Made {
        let Call::Me { call, .. } = c else {
            unreachable!("not a Model Exchange call")
        };
        let (fmu, ptr, index, inst) = (op.fmu, op.ptr, op.index, op.inst);
        let f = &fmu.f;
        let function = call.function();
        let mut update = Update::None;
        let args;
        let (status, dt);
        // The instance this call is meant for, if it is a Model Exchange instance.
        let me_inst = inst.filter(|&k| self.insts[k].info.me);
        let now = inst.map_or(0.0, |k| self.insts[k].info.time);
        match call {
            MeCall::EnterEventMode | MeCall::EnterContinuousTimeMode => {
                let (fp, to) = match call {
                    MeCall::EnterEventMode => (f.EnterEventMode, Machine::EventMode),
                    _ => (f.EnterContinuousTimeMode, Machine::ContinuousTimeMode),
                };
                args = String::new();
                // SAFETY: the component argument only.
                (status, dt) = timed(index, || unsafe { fp(ptr) });
                update = Update::Machine(to);
            }
            MeCall::NewDiscreteStates { null_info } => {
                if *null_info {
                    op.refuse("eventInfo is NULL".into());
                }
                let states =
                    me_inst.and_then(|k| self.me_read(k, |f| f.GetContinuousStates, fmu.nx));
                let mut info = EventInfo::poisoned();
                let p: *mut EventInfo = if *null_info { null_mut() } else { &mut info };
                args = if *null_info {
                    "eventInfo=NULL".into()
                } else {
                    String::new()
                };
                // SAFETY: p is NULL or a host variable.
                (status, dt) = timed(index, || unsafe { (f.NewDiscreteStates)(ptr, p) });
                if (status == OK || status == WARNING) && !*null_info {
                    let flags = [
                        info.new_discrete_states_needed,
                        info.terminate_simulation,
                        info.nominals_of_continuous_states_changed,
                        info.values_of_continuous_states_changed,
                        info.next_event_time_defined,
                    ];
                    if !flags.iter().all(|b| flag_ok(*b)) {
                        op.bad_value = Some(format!("fmi2EventInfo flags {flags:?} (not 0/1)"));
                    } else if info.next_event_time_defined == 1
                        && !(info.next_event_time.is_finite()
                            && info.next_event_time > now - 1e-9 * now.abs().max(1.0))
                    {
                        op.bad_value = Some(format!(
                            "nextEventTime = {} is not ahead of the time {now}",
                            info.next_event_time
                        ));
                    }
                    let after =
                        me_inst.and_then(|k| self.me_read(k, |f| f.GetContinuousStates, fmu.nx));
                    if let (Some(b), Some(a), 0) =
                        (&states, &after, info.values_of_continuous_states_changed)
                    {
                        let same = b.iter().zip(a).all(|(x, y)| x.to_bits() == y.to_bits());
                        if !same {
                            op.late = Some((
                                "P11",
                                format!(
                                    "valuesOfContinuousStatesChanged = fmi2False, but the \
                                     states went from {} to {}",
                                    list(b),
                                    list(a)
                                ),
                            ));
                        }
                    }
                }
            }
            MeCall::CompletedIntegratorStep {
                no_set_prior,
                null_flags,
            } => {
                if *null_flags {
                    op.refuse("enterEventMode and terminateSimulation are NULL".into());
                }
                let (mut enter, mut terminate): (c_int, c_int) = (-7, -7);
                let (ep, tp): (*mut c_int, *mut c_int) = if *null_flags {
                    (null_mut(), null_mut())
                } else {
                    (&mut enter, &mut terminate)
                };
                args = format!(
                    "noSetFMUStatePriorToCurrentPoint={no_set_prior}{}",
                    if *null_flags { ", flags NULL" } else { "" }
                );
                // SAFETY: ep and tp are NULL or host variables.
                (status, dt) = timed(index, || unsafe {
                    (f.CompletedIntegratorStep)(ptr, c_int::from(*no_set_prior), ep, tp)
                });
                if (status == OK || status == WARNING)
                    && !*null_flags
                    && !(flag_ok(enter) && flag_ok(terminate))
                {
                    op.bad_value = Some(format!(
                        "enterEventMode = {enter}, terminateSimulation = {terminate} (not 0/1)"
                    ));
                }
            }
            MeCall::SetTime(sel) => {
                let t = match *sel {
                    TimeSel::Current => now,
                    TimeSel::Plus(d) => now + d,
                    TimeSel::Abs(x) => x,
                };
                if !(t.is_finite() && t.abs() <= MAX_STATE) {
                    op.refuse(format!("time = {t} is not finite or beyond ±{MAX_STATE:e}"));
                }
                args = format!("time={} ({sel:?})", real_text(t));
                // SAFETY: scalar arguments only.
                (status, dt) = timed(index, || unsafe { (f.SetTime)(ptr, t) });
                update = Update::Step { end: t };
            }
            MeCall::SetContinuousStates { x, n, null: nulled } => {
                let n = length(*n, fmu.nx);
                let current = || {
                    me_inst
                        .and_then(|k| self.me_read(k, |f| f.GetContinuousStates, fmu.nx))
                        .unwrap_or_else(|| vec![0.0; fmu.nx])
                };
                let mut values = match x {
                    StatesSel::Current => current(),
                    StatesSel::Euler(h) => {
                        let x0 = current();
                        let dx = me_inst
                            .and_then(|k| self.me_read(k, |f| f.GetDerivatives, fmu.nx))
                            .unwrap_or_else(|| vec![0.0; fmu.nx]);
                        x0.iter().zip(&dx).map(|(x, d)| x + h * d).collect()
                    }
                    StatesSel::Poke(k, v) => {
                        let mut x0 = current();
                        if !x0.is_empty() {
                            let len = x0.len();
                            x0[*k as usize % len] = *v;
                        }
                        x0
                    }
                    StatesSel::Lit(v) => v.clone(),
                };
                values.resize(n, 0.0);
                if n != fmu.nx {
                    op.refuse(format!("nx = {n}, declared {}", fmu.nx));
                }
                if *nulled && n > 0 {
                    op.refuse("x is NULL".into());
                }
                if let Some(v) = values
                    .iter()
                    .find(|v| !(v.is_finite() && v.abs() <= MAX_STATE))
                {
                    op.refuse(format!(
                        "a state is {v} (not finite or beyond ±{MAX_STATE:e})"
                    ));
                }
                args = format!(
                    "{}{}, nx={n} ({x:?})",
                    if *nulled { "NULL instead of " } else { "" },
                    list(&values)
                );
                let p = if *nulled { null() } else { values.as_ptr() };
                // SAFETY: p is NULL or holds n values.
                (status, dt) = timed(index, || unsafe { (f.SetContinuousStates)(ptr, p, n) });
            }
            MeCall::GetDerivatives { n, null }
            | MeCall::GetEventIndicators { n, null }
            | MeCall::GetContinuousStates { n, null }
            | MeCall::GetNominalsOfContinuousStates { n, null } => {
                let (fp, declared, what) = match call {
                    MeCall::GetDerivatives { .. } => (f.GetDerivatives, fmu.nx, "nx"),
                    MeCall::GetEventIndicators { .. } => (f.GetEventIndicators, fmu.ni, "ni"),
                    MeCall::GetContinuousStates { .. } => (f.GetContinuousStates, fmu.nx, "nx"),
                    _ => (f.GetNominalsOfContinuousStates, fmu.nx, "nx"),
                };
                let n = length(*n, declared);
                if n != declared {
                    op.refuse(format!("{what} = {n}, declared {declared}"));
                }
                if *null && n > 0 {
                    op.refuse("the array is NULL".into());
                }
                // Large enough for anything the FMU might write.
                let mut out = vec![f64::NAN; n.max(declared) + 1];
                let p = if *null { null_mut() } else { out.as_mut_ptr() };
                args = format!("{what}={n}{}", if *null { ", NULL" } else { "" });
                // SAFETY: p is NULL or holds at least n values.
                (status, dt) = timed(index, || unsafe { fp(ptr, p, n) });
                if (status == OK || status == WARNING) && !*null {
                    let got = &out[..n];
                    let nominals = function == "fmi2GetNominalsOfContinuousStates";
                    if let Some(v) = got.iter().find(|v| !v.is_finite()) {
                        op.late = Some(("P5", format!("{function} gave {v}: {}", list(got))));
                    } else if nominals && got.iter().any(|v| *v <= 0.0) {
                        op.bad_value = Some(format!("nominals not > 0: {}", list(got)));
                    }
                }
            }
        }
        Made {
            function,
            args,
            status,
            dt,
            update,
        }
    }
}
