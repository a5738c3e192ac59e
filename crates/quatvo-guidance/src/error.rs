//! The one error type of `quatvo-guidance`.

/// A guidance configuration is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GuidanceError {
    /// A parameter is out of range (named as in scenario files).
    #[error("invalid guidance parameter `{name}`: {problem}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// What is wrong with it.
        problem: String,
    },
}
