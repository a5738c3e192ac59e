//! The one error type of `quatvo-guidance`.

use quatvo_math::require::Violation;

/// A guidance configuration is invalid. Parameters are named by their
/// [`crate::GuidanceConfig`] field; the file layer maps them to file keys.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GuidanceError {
    /// A parameter is out of its own range.
    #[error("invalid guidance parameter `{name}`: {violation}")]
    InvalidParameter {
        /// The `GuidanceConfig` field.
        name: &'static str,
        /// What is wrong with it.
        violation: Violation,
    },
    /// Two parameters contradict each other.
    #[error("invalid guidance parameter `{name}`: {problem}")]
    Inconsistent {
        /// The `GuidanceConfig` field that is reported.
        name: &'static str,
        /// What is wrong.
        problem: &'static str,
    },
}

/// Tags a [`Violation`] with the parameter it belongs to.
pub(crate) fn param<T>(name: &'static str, r: Result<T, Violation>) -> Result<T, GuidanceError> {
    r.map_err(|violation| GuidanceError::InvalidParameter { name, violation })
}
