//! The checks after every call (the properties P2..P11 of the module doc) and the update of
//! the host's model when the call succeeded.

use std::time::Duration;

use super::super::ffi::{status_name, Status, DISCARD, ERROR, FATAL, OK, WARNING};
use super::super::model::{foreign, gate, Gate, Info, Machine};

use super::{first_difference, log_summary, Blob, Done, Exec, Finding, Saved, Update};

impl<'a> Exec<'a> {
    pub(super) fn count(&mut self, l: usize, function: &'static str, status: Status, dt: Duration) {
        let t = self.statuses.entry((l, function)).or_default();
        t.time += dt;
        if (0..=4).contains(&status) {
            t.statuses[status as usize] += 1;
        }
    }

    pub(super) fn finish(&mut self, d: Done) -> Result<(), Finding> {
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
            (Some(_), Some(m)) => {
                match gate(function, m, self.insts[d.tgt.inst.unwrap_or(0)].info.me) {
                    Gate::Refused | Gate::AlwaysError if !refused_ok(m) => {
                        let me = d.tgt.inst.is_some_and(|k| self.insts[k].info.me);
                        let why = if gate(function, m, me) == Gate::AlwaysError {
                            "a function these FMUs do not provide".to_string()
                        } else if foreign(function, me) {
                            format!(
                                "a {} function on a {} instance",
                                if me {
                                    "Co-Simulation"
                                } else {
                                    "Model Exchange"
                                },
                                if me {
                                    "Model Exchange"
                                } else {
                                    "Co-Simulation"
                                }
                            )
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
                }
            }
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
                && matches!(
                    function,
                    "fmi2DoStep"
                        | "fmi2ExitInitializationMode"
                        | "fmi2SetTime"
                        | "fmi2SetContinuousStates"
                        | "fmi2NewDiscreteStates"
                        | "fmi2CompletedIntegratorStep"
                )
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

    pub(super) fn apply(&mut self, k: usize, u: Update) {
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
                i.machine = if i.me {
                    Machine::EventMode
                } else {
                    Machine::StepComplete
                };
                i.time = i.start;
            }
            Update::Reset => self.insts[k].info = Info::fresh(info.me),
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
