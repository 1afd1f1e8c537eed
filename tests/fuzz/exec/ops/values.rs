//! The value calls: fmi2Get/Set Real, Integer, Boolean, String.

use std::ffi::{c_char, c_int};
use std::ptr::null;

use super::{array_ptrs, in_ptrs, Made, Op};
use crate::fuzz::calls::Call;
use crate::fuzz::exec::{real_text, timed, Exec, Update};
use crate::fuzz::ffi::{Caus, Ty};

impl<'a> Exec<'a> {
    /// fmi2Get/Set Real, Integer, Boolean, String.
    pub(super) fn values(&self, c: &Call, op: &mut Op<'a>) -> Made {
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
}
