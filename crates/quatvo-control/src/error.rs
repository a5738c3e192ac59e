//! The one error type of `quatvo-control`.

use quatvo_math::require::Violation;

/// A control law could not be built or could not produce a command.
/// Parameters are named as the law's constructor arguments (`k1`,
/// `kappa1`, …); the file layer maps them to file keys.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A gain or setting is out of range.
    #[error("invalid control parameter `{name}`: {violation}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// What is wrong with it.
        violation: Violation,
    },
    /// An input (state, target) is NaN or infinite.
    #[error("non-finite control input `{name}`")]
    NonFinite {
        /// Which input.
        name: &'static str,
    },
}

pub(crate) fn positive(name: &'static str, v: f64) -> Result<f64, ControlError> {
    quatvo_math::require::positive(v)
        .map_err(|violation| ControlError::InvalidParameter { name, violation })
}
