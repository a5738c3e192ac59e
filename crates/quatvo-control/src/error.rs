//! The one error type of `quatvo-control`.

use quatvo_math::require::{Param, Violation};

/// A control law could not be built or could not produce a command.
/// Parameters are named by the law's constructor arguments (`k1`,
/// `kappa1`, …) and, beside them, by their scenario keys ([`Param`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A gain or setting is out of range.
    #[error("invalid control parameter `{}`: {violation}", param.field)]
    InvalidParameter {
        /// The parameter.
        param: Param,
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

/// The largest gain the laws accept (k₁, k₂, κ₁, κ₂, K_s): far above any
/// tuning, and small enough that the commands stay finite.
pub const MAX_GAIN: f64 = 1e6;

/// The largest desired speed the speed law accepts, m/s.
pub const MAX_SPEED_M_S: f64 = 3000.0;

/// `v` if it is positive, finite and at most `max`.
pub(crate) fn positive_at_most(param: Param, v: f64, max: f64) -> Result<f64, ControlError> {
    let check = quatvo_math::require::positive(v)
        .and_then(|v| quatvo_math::require::bounded(&[v], max).map(|()| v));
    check.map_err(|violation| ControlError::InvalidParameter { param, violation })
}

/// A gain: positive, finite and at most [`MAX_GAIN`].
pub(crate) fn gain(param: Param, v: f64) -> Result<f64, ControlError> {
    positive_at_most(param, v, MAX_GAIN)
}
