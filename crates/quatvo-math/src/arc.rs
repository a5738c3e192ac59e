//! Shortest-arc quaternions (eqs. 27–28 and 35–36, and q_sb of §2.1).
//!
//! The paper builds each task quaternion from an angle `acos(â·b̂)` and an
//! axis `a × b / ‖a × b‖`. That axis is 0/0 for parallel vectors and
//! undefined for anti-parallel ones, and `acos` loses precision near 0 and π.
//! Here the angle comes from `atan2(‖a × b‖, a·b)` and the axis is
//! re-orthogonalised against `a`, which keeps the image of `a` on `b` to
//! rounding error even close to anti-parallel.

use glam::{DQuat, DVec3};

/// Why a shortest arc could not be formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArcError {
    /// One of the vectors has zero (or non-finite) length, so it has no
    /// direction.
    ZeroLength,
}

impl core::fmt::Display for ArcError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ArcError::ZeroLength => {
                f.write_str("vector of zero or non-finite length has no direction")
            }
        }
    }
}

impl std::error::Error for ArcError {}

/// The unit quaternion of smallest rotation angle that turns the direction
/// of `from` onto the direction of `to`: `q * from.normalize() == to.normalize()`.
///
/// Frame convention: both vectors are in the same frame; the result is an
/// active rotation in that frame. With `from = x̂` and `to = e^n` it is the
/// `q_ne` of eqs. 27–28 (e-frame coordinates into n-frame coordinates).
///
/// Degenerate cases:
/// - parallel vectors give the identity;
/// - anti-parallel vectors have no unique axis; the result is the half turn
///   about `fallback_axis` made orthogonal to `from` (or, if the fallback is
///   itself parallel to `from` or zero, about an arbitrary orthogonal axis);
/// - a zero-length or non-finite vector is [`ArcError::ZeroLength`].
pub fn shortest_arc(from: DVec3, to: DVec3, fallback_axis: DVec3) -> Result<DQuat, ArcError> {
    let a = from.try_normalize().ok_or(ArcError::ZeroLength)?;
    let b = to.try_normalize().ok_or(ArcError::ZeroLength)?;
    let c = a.cross(b);
    let s = c.length();
    let d = a.dot(b);
    let axis = if s > 1e-300 {
        // Remove rounding error along `a` so the axis is exactly orthogonal
        // to it; this keeps near-anti-parallel arcs accurate.
        (c - a * c.dot(a)).normalize()
    } else if d > 0.0 {
        return Ok(DQuat::IDENTITY);
    } else {
        let f = fallback_axis - a * fallback_axis.dot(a);
        f.try_normalize()
            .unwrap_or_else(|| a.any_orthonormal_vector())
    };
    let half = 0.5 * s.atan2(d);
    let (sh, ch) = half.sin_cos();
    Ok(DQuat::from_xyzw(axis.x * sh, axis.y * sh, axis.z * sh, ch))
}

/// [`shortest_arc`] from the frame's own x-axis to `to`: the quaternion of a
/// frame whose x-axis points along `to` (eqs. 26–28, 34–36; `q_bs` of §2.1).
///
/// The anti-parallel fallback is a half turn about z (a yaw reversal for the
/// NED-like frames this is used with).
pub fn shortest_arc_from_x(to: DVec3) -> Result<DQuat, ArcError> {
    shortest_arc(DVec3::X, to, DVec3::Z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_is_identity() {
        let q = shortest_arc(
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(2.0, 4.0, 6.0),
            DVec3::Z,
        )
        .unwrap();
        assert_eq!(q, DQuat::IDENTITY);
    }

    #[test]
    fn anti_parallel_uses_fallback_axis() {
        let q = shortest_arc(DVec3::X, -DVec3::X, DVec3::Z).unwrap();
        assert!((q * DVec3::X + DVec3::X).length() < 1e-15);
        // Half turn about z: y maps to -y, z stays.
        assert!((q * DVec3::Z - DVec3::Z).length() < 1e-15);
    }

    #[test]
    fn anti_parallel_with_useless_fallback_still_rotates() {
        let q = shortest_arc(DVec3::Z, -DVec3::Z, DVec3::Z).unwrap();
        assert!((q * DVec3::Z + DVec3::Z).length() < 1e-15);
    }

    #[test]
    fn zero_and_nan_are_errors() {
        assert_eq!(
            shortest_arc(DVec3::ZERO, DVec3::X, DVec3::Z),
            Err(ArcError::ZeroLength)
        );
        assert_eq!(
            shortest_arc(DVec3::X, DVec3::NAN, DVec3::Z),
            Err(ArcError::ZeroLength)
        );
    }

    #[test]
    fn near_anti_parallel_is_accurate() {
        let a = DVec3::new(1.0, 1e-9, 0.0);
        let b = -DVec3::X;
        let q = shortest_arc(a, b, DVec3::Z).unwrap();
        assert!((q * a.normalize() - b).length() < 1e-14);
    }
}
