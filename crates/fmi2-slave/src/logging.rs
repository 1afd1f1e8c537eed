//! The host logger, with the category filter of fmi2SetDebugLogging.

use std::ffi::{c_char, CString};

use fmi_core::LogCategory;
use fmi_sys::fmi2::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};

/// The fmi2 category name and status of each kind of message.
trait Fmi2Category {
    fn name(self) -> &'static [u8];
    fn status(self) -> fmi2Status;
}

impl Fmi2Category for LogCategory {
    fn name(self) -> &'static [u8] {
        match self {
            LogCategory::Events => b"logEvents\0",
            LogCategory::Warning | LogCategory::Notice => b"logStatusWarning\0",
            LogCategory::Error => b"logStatusError\0",
        }
    }

    fn status(self) -> fmi2Status {
        match self {
            LogCategory::Events | LogCategory::Notice => fmi_sys::fmi2::fmi2Status_fmi2OK,
            LogCategory::Warning => fmi_sys::fmi2::fmi2Status_fmi2Warning,
            LogCategory::Error => fmi_sys::fmi2::fmi2Status_fmi2Error,
        }
    }
}

/// The host's logger plus what is switched on. Errors and warnings reach the host whatever
/// `loggingOn` says, until the host names `logStatusError` / `logStatusWarning` (or `logAll`)
/// in `fmi2SetDebugLogging(fmi2False, ...)`; `logEvents` follows `loggingOn`.
#[derive(Debug, Clone)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    events: bool,
    warnings: bool,
    errors: bool,
}

// SAFETY: the environment pointer is only handed back to the host's own logger.
unsafe impl Send for Logger {}

impl Logger {
    /// A logger for one instance.
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Self {
        Self {
            callback,
            environment,
            instance_name,
            events: logging_on,
            warnings: true,
            errors: true,
        }
    }

    /// Applies fmi2SetDebugLogging: each named category is switched to `on`, the others keep
    /// their setting; with no categories, `on` switches on every category and off only the
    /// debug messages (`logEvents`). Unknown names are an error and change nothing.
    pub fn configure(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        for c in categories {
            if !matches!(
                *c,
                "logEvents" | "logStatusWarning" | "logStatusError" | "logAll"
            ) {
                return Err(format!(
                    "unknown log category '{c}' (known: logEvents, logStatusWarning, \
                     logStatusError, logAll)"
                ));
            }
        }
        if categories.is_empty() {
            self.events = on;
            if on {
                self.warnings = true;
                self.errors = true;
            }
        }
        for c in categories {
            let all = *c == "logAll";
            if all || *c == "logEvents" {
                self.events = on;
            }
            if all || *c == "logStatusWarning" {
                self.warnings = on;
            }
            if all || *c == "logStatusError" {
                self.errors = on;
            }
        }
        Ok(())
    }

    /// True when messages of `category` reach the host.
    pub fn enabled(&self, category: LogCategory) -> bool {
        self.callback.is_some()
            && match category {
                LogCategory::Error => self.errors,
                LogCategory::Warning | LogCategory::Notice => self.warnings,
                LogCategory::Events => self.events,
            }
    }

    /// Sends one message (as `"%s"`, so `%` in it is never parsed).
    pub fn log(&self, category: LogCategory, message: &str) {
        if !self.enabled(category) {
            return;
        }
        let Some(cb) = self.callback else {
            return;
        };
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the host's logger with valid NUL-terminated strings; "%s" consumes `text`.
        unsafe {
            cb(
                self.environment,
                self.instance_name.as_ptr(),
                category.status(),
                category.name().as_ptr() as *const c_char,
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }
}

impl fmi_core::LogSink for Logger {
    fn enabled(&self, category: LogCategory) -> bool {
        Logger::enabled(self, category)
    }

    fn log(&self, category: LogCategory, message: &str) {
        Logger::log(self, category, message)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    unsafe extern "C" fn never_called() {}

    fn logger(logging_on: bool) -> Logger {
        // Only `enabled` is exercised here: the callback is never called, only present.
        // SAFETY: a function pointer stored and never called through the other signature.
        let callback: fmi2CallbackLogger = unsafe {
            std::mem::transmute::<Option<unsafe extern "C" fn()>, fmi2CallbackLogger>(Some(
                never_called,
            ))
        };
        Logger::new(callback, std::ptr::null_mut(), c"i".to_owned(), logging_on)
    }

    fn on(l: &Logger) -> [bool; 3] {
        [
            LogCategory::Events,
            LogCategory::Warning,
            LogCategory::Error,
        ]
        .map(|c| l.enabled(c))
    }

    #[test]
    fn errors_and_warnings_reach_the_host_whatever_logging_on_says() {
        assert_eq!(on(&logger(false)), [false, true, true]);
        assert_eq!(on(&logger(true)), [true, true, true]);
        let mut l = logger(true);
        l.configure(false, &[]).unwrap();
        assert_eq!(on(&l), [false, true, true]);
        let none = Logger::new(None, std::ptr::null_mut(), c"i".to_owned(), true);
        assert_eq!(on(&none), [false, false, false]);
    }

    #[test]
    fn named_categories_switch_only_themselves() {
        let mut l = logger(false);
        l.configure(true, &["logEvents"]).unwrap();
        assert_eq!(
            on(&l),
            [true, true, true],
            "enabling events keeps warnings and errors"
        );
        l.configure(false, &["logStatusWarning"]).unwrap();
        assert_eq!(on(&l), [true, false, true]);
        l.configure(false, &["logStatusError"]).unwrap();
        assert_eq!(on(&l), [true, false, false]);
        l.configure(true, &["logStatusError", "logStatusWarning"])
            .unwrap();
        assert_eq!(on(&l), [true, true, true]);
        l.configure(false, &["logAll"]).unwrap();
        assert_eq!(on(&l), [false, false, false]);
        l.configure(true, &[]).unwrap();
        assert_eq!(on(&l), [true, true, true]);
    }

    #[test]
    fn unknown_categories_change_nothing() {
        let mut l = logger(false);
        assert!(l.configure(true, &["logEvents", "logNothing"]).is_err());
        assert_eq!(on(&l), [false, true, true]);
    }
}
