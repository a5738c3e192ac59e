//! Rotation matrices and product matrices of §2.1 (eq. 1, M(q)) and the
//! cone-axis rotation of eq. 13.

use crate::skew::skew;
use glam::{DMat3, DMat4, DQuat, DVec3, DVec4};

/// Builds a quaternion from the paper's scalar-first layout `[q0 q1 q2 q3]`
/// (`q0` = η, the scalar part). The result is not normalised.
#[inline]
#[must_use]
pub fn quat_from_scalar_first(q: [f64; 4]) -> DQuat {
    DQuat::from_xyzw(q[1], q[2], q[3], q[0])
}

/// Writes a quaternion in the paper's scalar-first layout `[q0 q1 q2 q3]`.
#[inline]
#[must_use]
pub fn quat_to_scalar_first(q: DQuat) -> [f64; 4] {
    [q.w, q.x, q.y, q.z]
}

/// Eq. 1: `R = I + 2ηS(ε) + 2S²(ε)` for a unit quaternion `q = [η, ε]`.
///
/// For `q_xy` this is `R_y^x`, the matrix taking y-frame coordinates into
/// x-frame coordinates; it equals `DMat3::from_quat(q)`.
#[inline]
#[must_use]
pub fn rotation_matrix_eq1(q: DQuat) -> DMat3 {
    let eps = DVec3::new(q.x, q.y, q.z);
    let s = skew(eps);
    DMat3::IDENTITY + s * (2.0 * q.w) + (s * s) * 2.0
}

/// The Hamilton left-product matrix `L(q)` with `q ⊗ p = L(q) p`, both
/// quaternions as scalar-first 4-vectors `[q0 q1 q2 q3]`.
///
/// This is what §2.1 means by `q ⊗ p = M(q) p`. The matrix printed there is
/// its right-product sibling, see [`product_matrix_as_printed`] and
/// docs/deviations.md.
#[must_use]
pub fn product_matrix(q: DQuat) -> DMat4 {
    let (q0, q1, q2, q3) = (q.w, q.x, q.y, q.z);
    // Rows of L(q); glam takes columns, so build the transpose.
    DMat4::from_cols(
        DVec4::new(q0, -q1, -q2, -q3),
        DVec4::new(q1, q0, -q3, q2),
        DVec4::new(q2, q3, q0, -q1),
        DVec4::new(q3, -q2, q1, q0),
    )
    .transpose()
}

/// The matrix M(q) exactly as printed in §2.1 (scalar-first layout).
///
/// Under the Hamilton product used everywhere else (eq. 1, glam),
/// `M_printed(q) p = p ⊗ q`, not `q ⊗ p`. Kept so the difference is testable.
#[must_use]
pub fn product_matrix_as_printed(q: DQuat) -> DMat4 {
    let (q0, q1, q2, q3) = (q.w, q.x, q.y, q.z);
    DMat4::from_cols(
        DVec4::new(q0, -q1, -q2, -q3),
        DVec4::new(q1, q0, q3, -q2),
        DVec4::new(q2, -q3, q0, q1),
        DVec4::new(q3, q2, -q1, q0),
    )
    .transpose()
}

/// The rotation angle of a unit quaternion, in radians, in `[0, π]`.
///
/// `q` and `−q` give the same angle (the double cover is folded). This is the
/// "size of the composite rotation angle" of Theorem 1.
#[inline]
#[must_use]
pub fn rotation_angle(q: DQuat) -> f64 {
    let v = DVec3::new(q.x, q.y, q.z).length();
    2.0 * v.atan2(q.w.abs())
}

/// The rotation of eq. 13 that aligns a cone built along `x` with the axis
/// `k(ψ, θ) = [cosθ cosψ, cosθ sinψ, sinθ]` of eq. 11.
///
/// Returns `Rz(ψ) · Ry'(θ)`, with `Rz(ψ)` the standard right-handed rotation
/// about z and `Ry'(θ)` the middle matrix printed in eq. 13. The first
/// matrix printed in eq. 13 is the transpose of `Rz(ψ)` and would map the
/// axis to `[cθcψ, −cθsψ, sθ]`; see docs/deviations.md. Angles in radians,
/// ψ the azimuth and θ the elevation (positive along +z of the frame the
/// axis is written in).
#[must_use]
pub fn cone_frame(psi_rad: f64, theta_rad: f64) -> DMat3 {
    let (sp, cp) = psi_rad.sin_cos();
    let (st, ct) = theta_rad.sin_cos();
    let rz = DMat3::from_cols(DVec3::new(cp, sp, 0.0), DVec3::new(-sp, cp, 0.0), DVec3::Z);
    let ry = DMat3::from_cols(DVec3::new(ct, 0.0, st), DVec3::Y, DVec3::new(-st, 0.0, ct));
    rz * ry
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq1_matches_glam() {
        let q = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 1.2);
        let d = rotation_matrix_eq1(q) - DMat3::from_quat(q);
        assert!(d.to_cols_array().iter().all(|x| x.abs() < 1e-14));
    }

    #[test]
    fn cone_frame_maps_x_onto_eq11_axis() {
        let (psi, theta) = (0.7_f64, -0.3_f64);
        let k = cone_frame(psi, theta) * DVec3::X;
        let want = DVec3::new(
            theta.cos() * psi.cos(),
            theta.cos() * psi.sin(),
            theta.sin(),
        );
        assert!((k - want).length() < 1e-15);
    }

    #[test]
    fn rotation_angle_folds_double_cover() {
        let q = DQuat::from_axis_angle(DVec3::Z, 2.5);
        assert!((rotation_angle(q) - 2.5).abs() < 1e-14);
        assert!((rotation_angle(-q) - 2.5).abs() < 1e-14);
    }
}
