//! The one error type of the model and solver.

use std::fmt;

/// An invalid parameter, input or request, with a message naming it and its valid range.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    /// Name of the offending parameter or input (the FMI variable name where there is one).
    pub name: &'static str,
    /// Human-readable explanation, including the valid range.
    pub message: String,
}

impl ModelError {
    /// A value outside its valid range.
    pub fn invalid(name: &'static str, value: f64, valid: &str) -> Self {
        Self {
            name,
            message: format!("{name} = {value} is invalid: valid is {valid}"),
        }
    }

    /// Any other error about `name`.
    pub fn other(name: &'static str, message: impl Into<String>) -> Self {
        Self {
            name,
            message: message.into(),
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ModelError {}
