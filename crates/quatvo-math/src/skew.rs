//! The skew-symmetric matrix S(v) of eq. 1 and its Moore–Penrose
//! pseudo-inverse S†(v), used by eqs. 32–33 and 38.

use glam::{DMat3, DVec3};

/// The skew-symmetric (cross-product) matrix of eq. 1: `S(a) b = a × b`.
///
/// Frame-agnostic: the result is expressed in whatever frame `v` is.
#[inline]
#[must_use]
pub fn skew(v: DVec3) -> DMat3 {
    // glam matrices are built from columns.
    DMat3::from_cols(
        DVec3::new(0.0, v.z, -v.y),
        DVec3::new(-v.z, 0.0, v.x),
        DVec3::new(v.y, -v.x, 0.0),
    )
}

/// Moore–Penrose pseudo-inverse of the skew matrix, `S†(v) = −S(v)/‖v‖²`.
///
/// `S†(a) S(a) b` is the part of `b` orthogonal to `a`. For the zero vector
/// the pseudo-inverse is the zero matrix (the Moore–Penrose inverse of the
/// zero matrix), so the result is always finite.
///
/// This is the closed form behind eq. 33: `ω = S†(e) v` gives
/// `ω = (e × v)/‖e‖²`, the smallest rate with `S(e) ω = v` (for `v ⊥ e`).
#[inline]
#[must_use]
pub fn skew_pinv(v: DVec3) -> DMat3 {
    let n2 = v.length_squared();
    if n2 > 0.0 && n2.is_finite() {
        skew(v) * (-1.0 / n2)
    } else {
        DMat3::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skew_is_cross_product() {
        let a = DVec3::new(1.0, -2.0, 3.5);
        let b = DVec3::new(-0.3, 4.0, 2.0);
        assert!((skew(a) * b - a.cross(b)).length() < 1e-14);
    }

    #[test]
    fn skew_matches_printed_matrix_rows() {
        // Eq. 1: S(v) = [[0, -v3, v2], [v3, 0, -v1], [-v2, v1, 0]].
        let s = skew(DVec3::new(1.0, 2.0, 3.0));
        assert_eq!(s.row(0), DVec3::new(0.0, -3.0, 2.0));
        assert_eq!(s.row(1), DVec3::new(3.0, 0.0, -1.0));
        assert_eq!(s.row(2), DVec3::new(-2.0, 1.0, 0.0));
    }

    #[test]
    fn pinv_of_zero_is_zero() {
        assert_eq!(skew_pinv(DVec3::ZERO), DMat3::ZERO);
    }
}
