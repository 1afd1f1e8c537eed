//! Where a model sends its messages; each front end delivers them through its host's logger
//! (with that version's status codes and category names).

/// The kinds of message a model sends (the FMU's log categories).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogCategory {
    /// Mode switches and other discrete events.
    Events,
    /// Warnings (sent with a warning status).
    Warning,
    /// A warning the model reports without a warning status: filtered like warnings, sent
    /// with status OK, for hosts that stop on any warning status.
    Notice,
    /// Errors.
    Error,
}

/// Where a model sends its messages during a call.
pub trait LogSink {
    /// True when messages of `category` reach the host (check before formatting).
    fn enabled(&self, category: LogCategory) -> bool;
    /// Sends one message.
    fn log(&self, category: LogCategory, message: &str);
}

/// Log sink handed to the model during a call.
pub type Log<'a> = &'a dyn LogSink;
