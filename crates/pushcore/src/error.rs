//! One error type for the whole core; the binding layer maps it to Python
//! exceptions in one place.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// Bad input: `field` is the dotted path of the offending field
    /// (for example `finger.radius` or `finger_motion[1].duration`).
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    /// A numerical failure that is not the caller's fault.
    #[error("numerical failure: {0}")]
    Numerical(String),
}

impl Error {
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid { field: field.into(), message: message.into() }
    }
}

pub type Result<T> = std::result::Result<T, Error>;
