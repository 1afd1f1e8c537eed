//! fmi2Instantiate, valid or not (P8): the arguments, the call, the instance recorded.

use std::ffi::{c_int, c_void, CString};
use std::ptr::{null, null_mut};

use crate::fuzz::calls::InstKind;
use crate::fuzz::exec::{log_summary, timed, Exec, Finding, Inst, MAX_LIVE};
use crate::fuzz::ffi::{self, CallbackFunctions, LogRecord, ERROR, OK};
use crate::fuzz::model::{Info, Logging};

impl<'a> Exec<'a> {
    pub(super) fn instantiate(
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
        if kind == InstKind::ModelExchange {
            self.count(l, kind.label(), counted, std::time::Duration::ZERO);
        }
        let mut result = Ok(());
        if dt > self.hang {
            result = Err(self.finding(
                l,
                "P6",
                "fmi2Instantiate",
                format!("took {:.2} s", dt.as_secs_f64()),
            ));
        } else if kind.must_fail(fmu.model_exchange) && !ptr.is_null() {
            result = Err(self.finding(
                l,
                "P8",
                kind.label(),
                format!("fmi2Instantiate({args}) returned an instance, not NULL"),
            ));
        } else if !kind.must_fail(fmu.model_exchange) && ptr.is_null() {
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
                info: Info::fresh(kind == InstKind::ModelExchange),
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
}
