//! The one error type of `quatvo-geometry`.

/// Why a geometric query has no ordinary answer. These are typed outcomes
/// for degenerate or invalid input, never panics and never NaN.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum GeometryError {
    /// The UAV is already inside the protected sphere (`d_uo ≤ r_ps`): the
    /// VO cone does not exist (eq. 11's `asin(r_ps/d_uo)` is undefined).
    #[error(
        "already in conflict: separation {distance_m} m is not above the protected radius {radius_m} m"
    )]
    InConflict {
        /// Current separation d_uo, m.
        distance_m: f64,
        /// Protected radius r_ps, m.
        radius_m: f64,
    },
    /// The UAV's speed is zero, so it has no velocity direction, no s-frame
    /// and no avoidance planes.
    #[error("the UAV velocity is zero: no s-frame and no avoidance planes")]
    ZeroSpeed,
    /// More intruders than one decision takes (`MAX_INTRUDERS`).
    #[error("{given} intruders given; one decision takes at most {max}")]
    TooManyIntruders {
        /// How many were given.
        given: usize,
        /// The limit.
        max: usize,
    },
    /// An argument is NaN, infinite or out of range.
    #[error("invalid argument `{name}`: {problem}")]
    InvalidArgument {
        /// The argument.
        name: &'static str,
        /// What is wrong with it.
        problem: &'static str,
    },
}

/// The largest coordinate the geometry accepts, in m or m/s (10¹²): far
/// beyond any encounter, and small enough that every product the quartic
/// forms stays finite (near 1.3·10¹⁵⁴ m a squared distance overflows).
pub const MAX_COORDINATE: f64 = 1e12;

pub(crate) fn check_vec(name: &'static str, v: glam::DVec3) -> Result<(), GeometryError> {
    if !v.is_finite() {
        return Err(GeometryError::InvalidArgument {
            name,
            problem: "must be finite",
        });
    }
    if v.abs().max_element() > MAX_COORDINATE {
        return Err(GeometryError::InvalidArgument {
            name,
            problem: "must not exceed 1e12 (m or m/s) in any coordinate",
        });
    }
    Ok(())
}

/// `x` if it is positive and finite, else the typed error naming `name`.
pub(crate) fn check_positive(name: &'static str, x: f64) -> Result<f64, GeometryError> {
    quatvo_math::require::positive(x).map_err(|_| GeometryError::InvalidArgument {
        name,
        problem: "must be positive and finite",
    })
}
