//! Resolving selectors: the instances, value references, values and FMU states a call's
//! selectors designate in the sequence's state, and their descriptions for the trace.

use std::ffi::c_void;
use std::ptr::null_mut;

use super::super::calls::{RealV, StateSel, Target, VarSel};
use super::super::ffi::{Caus, Component, FmuState, Ty};
use super::{ty_name, Exec, Tgt};

impl<'a> Exec<'a> {
    pub(super) fn live(&self, l: usize) -> Vec<usize> {
        (0..self.insts.len())
            .filter(|&k| self.insts[k].live && self.insts[k].lib == l)
            .collect()
    }

    pub(super) fn live_at(&self, l: usize, ptr: Component) -> Option<usize> {
        self.live(l).into_iter().find(|&k| self.insts[k].ptr == ptr)
    }

    pub(super) fn inst_desc(&self, k: usize) -> String {
        let i = &self.insts[k];
        format!("{}#{}", self.fmus[i.lib].name, i.id)
    }

    pub(super) fn resolve(&self, l: usize, t: Target) -> Option<Tgt> {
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
    pub(super) fn vr(&self, l: usize, sel: VarSel, ty: Ty) -> u32 {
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

    pub(super) fn vr_desc(&self, l: usize, vr: u32, ty: Ty) -> String {
        let fmu = self.fmus[l];
        match fmu.by_vr(vr, ty) {
            Some(v) => format!("{vr} {}", v.name),
            None => match fmu.vars.iter().find(|v| v.vr == vr) {
                Some(v) => format!("{vr} {} (a {}, not {})", v.name, ty_name(v.ty), ty_name(ty)),
                None => format!("{vr} (unknown)"),
            },
        }
    }

    pub(super) fn real_value(&self, l: usize, vr: u32, v: RealV) -> f64 {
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

    pub(super) fn state_ptr(&self, s: StateSel) -> FmuState {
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

    pub(super) fn state_desc(&self, p: FmuState) -> String {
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
    pub(super) fn owned(&self, l: usize, k: usize, p: FmuState) -> bool {
        self.saved
            .get(&(p as usize))
            .is_some_and(|s| s.lib == l && s.owner == k)
    }
}
