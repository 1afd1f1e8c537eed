//! The stepping calls: directional and input/output derivatives, fmi2DoStep, the status
//! getters.

use std::ffi::{c_char, c_int};
use std::ptr::{null, null_mut};

use super::{array_ptrs, in_ptrs, Made, Op};
use crate::fuzz::calls::{Call, Nulls, Tc};
use crate::fuzz::exec::{real_text, timed, Exec, Update};
use crate::fuzz::ffi::{self, Caus, Ty, OK};

impl<'a> Exec<'a> {
    /// Directional and input/output derivatives, fmi2DoStep, the status getters.
    pub(super) fn stepping(&self, c: &Call, op: &mut Op<'a>) -> Made {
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
                let me = inst.is_some_and(|k| self.insts[k].info.me);
                let provided = if me {
                    fmu.directional.1
                } else {
                    fmu.directional.0
                };
                if !provided {
                    refuse("providesDirectionalDerivative is false".to_string());
                }
                if *nulls && !(u.is_empty() && k.is_empty()) {
                    refuse("an array is NULL".to_string());
                }
                let real =
                    |r: u32, c: Caus| fmu.by_vr(r, Ty::Real).is_some_and(|v| v.causality == c);
                for &r in &u {
                    if !(real(r, Caus::Output) || me && fmu.derivatives.contains(&r)) {
                        refuse(format!("{} is no unknown", self.vr_desc(l, r, Ty::Real)));
                    }
                }
                for &r in &k {
                    if !(real(r, Caus::Input) || me && fmu.states.contains(&r)) {
                        refuse(format!("{} is no known", self.vr_desc(l, r, Ty::Real)));
                    }
                }
                let (up, kp, dkp, dup) = if *nulls {
                    (null(), null(), null(), null_mut())
                } else {
                    (u.as_ptr(), k.as_ptr(), dk.as_ptr(), du.as_mut_ptr())
                };
                // SAFETY: arrays of the passed lengths or NULL.
                (status, dt) = timed(index, || unsafe {
                    (f.GetDirectionalDerivative)(ptr, up, u.len(), kp, k.len(), dkp, dup)
                });
                if status == OK {
                    if let Some(v) = du.iter().find(|v| !v.is_finite()) {
                        op.late = Some(("P5", format!("{function} gave {v}: {du:?}")));
                    }
                }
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
}
