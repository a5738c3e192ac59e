//! Quaternion kinematics and the attitude-error matrix D_q of eqs. 47–52.
//!
//! The paper uses D_q without defining it. quatvo's definition, derived from
//! the Lyapunov function `V₃ = ½κ₂ q*ᵀq* + …` of eq. 49 so that eq. 49 holds
//! as printed:
//!
//! - kinematics of the error quaternion: `q̇_ds = ½ q_ds ⊗ [0, ω_ds^s]
//!   = G(q_ds) ω_ds^s` with `G(q) = ½ [−εᵀ; ηI + S(ε)]` (4×3, scalar row first);
//! - the virtual error `q* = [1, 0ᵀ]ᵀ − q_ds` has `q̇* = −G ω`, so
//!   `V̇ = κ₂ q*ᵀ D_q ω` holds with **`D_q := −G(q_ds) = ½ [εᵀ; −(ηI + S(ε))]`**;
//! - then `D_qᵀ q* = ε/2`, and for `η ≥ 0`, `‖D_qᵀ q*‖² = ‖ε‖²/4 ≥ ‖q*‖²/8`,
//!   which is the bound of eq. 52. The bound needs `η ≥ 0`: callers pick the
//!   hemisphere of `q_ds` (the double cover, see docs/deviations.md).

use crate::skew::skew;
use glam::{DQuat, DVec3, DVec4};

/// A 4×3 matrix stored as four rows, the first row acting on the scalar
/// part. Used for `D_q`, which maps a 3-vector rate to a scalar-first
/// quaternion rate.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Mat4x3 {
    /// Rows, scalar row first.
    pub rows: [DVec3; 4],
}

impl Mat4x3 {
    /// `M w`, a scalar-first 4-vector.
    #[inline]
    #[must_use]
    pub fn mul_vec3(&self, w: DVec3) -> DVec4 {
        DVec4::new(
            self.rows[0].dot(w),
            self.rows[1].dot(w),
            self.rows[2].dot(w),
            self.rows[3].dot(w),
        )
    }

    /// `Mᵀ x` for a scalar-first 4-vector `x`.
    #[inline]
    #[must_use]
    pub fn transpose_mul_vec4(&self, x: DVec4) -> DVec3 {
        self.rows[0] * x.x + self.rows[1] * x.y + self.rows[2] * x.z + self.rows[3] * x.w
    }
}

/// Quaternion kinematics `q̇ = ½ q ⊗ [0, ω]`.
///
/// For `q = q_nb`, `omega` is `ω_nb^b`, the rate of b relative to n written in
/// b, in rad/s. The result is the time derivative of `q` (not a unit
/// quaternion), in 1/s.
#[inline]
#[must_use]
pub fn quat_derivative(q: DQuat, omega: DVec3) -> DQuat {
    (q * DQuat::from_xyzw(omega.x, omega.y, omega.z, 0.0)) * 0.5
}

/// The virtual error `q* = [1, 0ᵀ]ᵀ − q` of §5.2, scalar first.
#[inline]
#[must_use]
pub fn attitude_error(q: DQuat) -> DVec4 {
    DVec4::new(1.0 - q.w, -q.x, -q.y, -q.z)
}

/// The matrix `D_q = ½ [εᵀ; −(ηI + S(ε))]` of eqs. 47–52 (see the module
/// documentation for the derivation), for `q = q_ds = [η, ε]`.
#[must_use]
pub fn attitude_error_matrix(q: DQuat) -> Mat4x3 {
    let eps = DVec3::new(q.x, q.y, q.z);
    let b = skew(eps);
    // Rows of −(ηI + S(ε)).
    let r = |i: usize| -(DVec3::AXES[i] * q.w + b.row(i));
    Mat4x3 {
        rows: [eps * 0.5, r(0) * 0.5, r(1) * 0.5, r(2) * 0.5],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dq_transpose_qstar_is_half_epsilon() {
        let q = DQuat::from_axis_angle(DVec3::new(0.3, -1.0, 0.2).normalize(), 0.9);
        let got = attitude_error_matrix(q).transpose_mul_vec4(attitude_error(q));
        let want = DVec3::new(q.x, q.y, q.z) * 0.5;
        assert!((got - want).length() < 1e-15);
    }

    #[test]
    fn error_rate_matches_kinematics() {
        // q̇* = −q̇ = D_q ω, compared with the quaternion product.
        let q = DQuat::from_axis_angle(DVec3::new(1.0, 0.5, -0.2).normalize(), 1.3);
        let w = DVec3::new(0.4, -0.7, 0.25);
        let qd = quat_derivative(q, w);
        let got = attitude_error_matrix(q).mul_vec3(w);
        let want = -DVec4::new(qd.w, qd.x, qd.y, qd.z);
        assert!((got - want).length() < 1e-15);
    }
}
