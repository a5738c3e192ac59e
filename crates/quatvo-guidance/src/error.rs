//! The one error type of `quatvo-guidance`.

use quatvo_math::require::{Param, Violation};

/// A guidance configuration is invalid. Each parameter is named by its
/// [`crate::GuidanceConfig`] field and, beside it, by its scenario key
/// ([`Param`]), both written where the parameter is checked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GuidanceError {
    /// A parameter is out of its own range.
    #[error("invalid guidance parameter `{}`: {violation}", param.field)]
    InvalidParameter {
        /// The parameter.
        param: Param,
        /// What is wrong with it, in the field's unit.
        violation: Violation,
    },
    /// Two parameters contradict each other.
    #[error("invalid guidance parameter `{}`: {problem}", param.field)]
    Inconsistent {
        /// The parameter that is reported.
        param: Param,
        /// What is wrong.
        problem: &'static str,
    },
}

impl GuidanceError {
    /// The parameter named.
    #[must_use]
    pub fn param(&self) -> Param {
        match self {
            Self::InvalidParameter { param, .. } | Self::Inconsistent { param, .. } => *param,
        }
    }

    /// What is wrong, in the unit of the parameter's scenario key.
    #[must_use]
    pub fn problem_in_key_unit(&self) -> String {
        match self {
            Self::InvalidParameter { param, violation } => param.shown(*violation).to_string(),
            Self::Inconsistent { problem, .. } => (*problem).to_owned(),
        }
    }
}

/// Tags a [`Violation`] with the parameter it belongs to: its field and its
/// scenario key.
pub(crate) fn param<T>(
    field: &'static str,
    key: &'static str,
    r: Result<T, Violation>,
) -> Result<T, GuidanceError> {
    r.map_err(|violation| GuidanceError::InvalidParameter {
        param: Param::new(field, key),
        violation,
    })
}

/// The error of two parameters that contradict each other.
pub(crate) fn inconsistent(
    field: &'static str,
    key: &'static str,
    problem: &'static str,
) -> GuidanceError {
    GuidanceError::Inconsistent {
        param: Param::new(field, key),
        problem,
    }
}
