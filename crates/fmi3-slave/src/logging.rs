//! The host's `logMessage`, with the category filter of fmi3SetDebugLogging (the categories
//! and their rules are those of the FMI 2.0 front end).

use std::ffi::{c_char, CString};

use crate::abi::{fmi3InstanceEnvironment, fmi3LogMessageCallback, fmi3Status};
use crate::abi::{fmi3Status_fmi3Error, fmi3Status_fmi3OK, fmi3Status_fmi3Warning};
use fmi_core::LogCategory;

/// The log categories of modelDescription.xml.
pub const CATEGORIES: [&str; 4] = ["logEvents", "logStatusWarning", "logStatusError", "logAll"];

fn category_name(c: LogCategory) -> &'static [u8] {
    match c {
        LogCategory::Events => b"logEvents\0",
        LogCategory::Warning | LogCategory::Notice => b"logStatusWarning\0",
        LogCategory::Error => b"logStatusError\0",
    }
}

fn status(c: LogCategory) -> fmi3Status {
    match c {
        LogCategory::Events | LogCategory::Notice => fmi3Status_fmi3OK,
        LogCategory::Warning => fmi3Status_fmi3Warning,
        LogCategory::Error => fmi3Status_fmi3Error,
    }
}

/// The host's callback plus what is switched on. Errors and warnings reach the host whatever
/// `loggingOn` says, until the host names `logStatusError` / `logStatusWarning` (or `logAll`)
/// in `fmi3SetDebugLogging(fmi3False, ...)`; `logEvents` follows `loggingOn`.
#[derive(Debug, Clone)]
pub struct Logger {
    callback: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
    events: bool,
    warnings: bool,
    errors: bool,
}

// SAFETY: the environment pointer is only handed back to the host's own callback.
unsafe impl Send for Logger {}

impl Logger {
    /// A logger for one instance.
    pub fn new(
        callback: fmi3LogMessageCallback,
        environment: fmi3InstanceEnvironment,
        logging_on: bool,
    ) -> Self {
        Self {
            callback,
            environment,
            events: logging_on,
            warnings: true,
            errors: true,
        }
    }

    /// Applies fmi3SetDebugLogging: each named category is switched to `on`, the others keep
    /// their setting; with no categories, `on` switches on every category and off only
    /// `logEvents`. Unknown names are an error and change nothing.
    pub fn configure(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        if let Some(c) = categories.iter().find(|c| !CATEGORIES.contains(c)) {
            return Err(format!(
                "unknown log category '{c}' (known: {})",
                CATEGORIES.join(", ")
            ));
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

    /// Sends one message.
    pub fn log(&self, category: LogCategory, message: &str) {
        if !self.enabled(category) {
            return;
        }
        let Some(cb) = self.callback else {
            return;
        };
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the host's callback with valid NUL-terminated strings.
        unsafe {
            cb(
                self.environment,
                status(category),
                category_name(category).as_ptr() as *const c_char,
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
