//! The one error type of `quatvo-control`.

/// A control law could not produce a command.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A gain or setting is out of range.
    #[error("invalid control parameter `{name}`: {problem}")]
    InvalidParameter {
        /// The parameter (as named in scenario files).
        name: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// An input (state, target) is NaN or infinite.
    #[error("non-finite control input `{name}`")]
    NonFinite {
        /// Which input.
        name: &'static str,
    },
}

pub(crate) fn positive(name: &'static str, v: f64) -> Result<f64, ControlError> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(ControlError::InvalidParameter {
            name,
            problem: format!("must be positive and finite, got {v}"),
        })
    }
}
