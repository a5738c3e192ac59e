//! Conic sections of the VO cone by an avoidance plane (eqs. 12, 17–19).

use crate::cone::VoCone;
use crate::plane::AvoidancePlane;
use glam::DVec3;
use quatvo_math::cone_frame;

/// Shape of the section `S^δ ∩ VO` (the paper's ellipse / hyperbola /
/// triangle, plus the two degenerate outcomes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ConicShape {
    /// A closed bounded ellipse inside the truncated cone: eq. 19 holds.
    Ellipse,
    /// An open branch (the plane is steeper than the cone's side; parabolas,
    /// the measure-zero boundary case, are counted here).
    Hyperbola,
    /// Through (or within tolerance of) the apex with eq. 19 false: two
    /// generator lines closed by the truncation; or an ellipse that the
    /// truncation of eq. 12 cuts.
    Triangle,
    /// Through the apex with eq. 19 true: only the apex.
    Point,
    /// The plane misses the cone's nappe.
    Empty,
}

/// A classified section.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ConicSection {
    /// The shape.
    pub shape: ConicShape,
    /// `cos ζ_δ = |k̂·n̂_δ|` (eq. 18; the absolute value makes the normal's
    /// sign moot).
    pub cos_zeta: f64,
    /// Eq. 19: `ζ_δ < π/2 − η_vo`, evaluated as `cos ζ_δ > sin η_vo`.
    pub eq19: bool,
    /// Signed distance of the apex from the plane along `n̂_δ`, m/s.
    pub apex_offset_m_s: f64,
}

impl ConicSection {
    /// ζ_δ of eq. 18, rad in `[0, π/2]`: the angle between the cone axis and
    /// the plane's normal line.
    #[must_use]
    pub fn zeta_rad(&self) -> f64 {
        self.cos_zeta.min(1.0).acos()
    }

    /// Algorithm 1's `feasibleSection(δ)`: the section is an ellipse.
    #[inline]
    #[must_use]
    pub fn feasible(&self) -> bool {
        self.shape == ConicShape::Ellipse
    }
}

/// Relative tolerance for "through the apex".
const APEX_TOL: f64 = 1e-9;

/// Classifies the section of `cone` (truncated at `cone.truncation_m_s`) by
/// `plane` (eqs. 18–19 plus the nappe side and the truncation).
#[must_use]
pub fn classify(cone: &VoCone, plane: &AvoidancePlane) -> ConicSection {
    let n = plane.normal;
    let n_k = n.dot(cone.axis);
    let cos_zeta = n_k.abs().min(1.0);
    // ζ < π/2 − η  ⇔  cos ζ > cos(π/2 − η) = sin η  (both angles in [0, π/2]).
    let eq19 = cos_zeta > cone.sin_half_angle;
    let h = n.dot(cone.apex_m_s);
    let shape = if h.abs() <= APEX_TOL * (1.0 + cone.apex_m_s.length()) {
        if eq19 {
            ConicShape::Point
        } else {
            ConicShape::Triangle
        }
    } else if !eq19 {
        ConicShape::Hyperbola
    } else if h * n_k >= 0.0 {
        // The nappe opens away from the plane.
        ConicShape::Empty
    } else if max_axial_extent(cone, n, h, n_k) > cone.truncation_m_s {
        ConicShape::Triangle
    } else {
        ConicShape::Ellipse
    };
    ConicSection {
        shape,
        cos_zeta,
        eq19,
        apex_offset_m_s: h,
    }
}

/// For an elliptic section: the largest axial coordinate q (eq. 12) of the
/// ellipse, reached on one of the two generators in the plane of the axis
/// and the normal.
fn max_axial_extent(cone: &VoCone, n: DVec3, h: f64, n_k: f64) -> f64 {
    let k = cone.axis;
    let m = (n - k * n_k)
        .try_normalize()
        .unwrap_or_else(|| k.any_orthonormal_vector());
    let (s, c) = (cone.sin_half_angle, cone.cos_half_angle);
    let t_plus = -h / n.dot(k * c + m * s);
    let t_minus = -h / n.dot(k * c - m * s);
    t_plus.max(t_minus) * c
}

/// Eq. 17, rederived: the point where the cone's generator at azimuth φ
/// (eq. 12's parametrisation in the eq. 13 frame) meets the plane `z^δ = 0`.
///
/// With the generator `O + q (k̂ + tan η (cos φ ê₁ + sin φ ê₂))`, where ê₁, ê₂
/// are the y and z columns of eq. 13's rotation,
/// `q(φ) = −(n̂·O) / (n̂·(k̂ + tan η (cos φ ê₁ + sin φ ê₂)))`. The printed
/// eq. 17 keeps only an `O_z cos δ` numerator (docs/deviations.md).
/// Returns `None` when that generator does not meet the plane within
/// `q ∈ (0, truncation]`. n-frame, m/s.
#[must_use]
pub fn section_point(cone: &VoCone, plane: &AvoidancePlane, phi_rad: f64) -> Option<DVec3> {
    let r = cone_frame(cone.psi_uo_rad(), cone.theta_uo_rad());
    let tan_eta = cone.half_angle_rad.tan();
    let (s, c) = phi_rad.sin_cos();
    let g = cone.axis + (r.y_axis * c + r.z_axis * s) * tan_eta;
    let denom = plane.normal.dot(g);
    if denom == 0.0 {
        return None;
    }
    let q = -plane.normal.dot(cone.apex_m_s) / denom;
    (q > 0.0 && q <= cone.truncation_m_s && q.is_finite()).then(|| cone.apex_m_s + g * q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plane::SFrame;

    #[test]
    fn eq13_frame_x_column_is_the_cone_axis() {
        let cone = VoCone::new(
            DVec3::ZERO,
            DVec3::new(300.0, 400.0, -100.0),
            DVec3::new(0.0, -40.0, 0.0),
            100.0,
        )
        .unwrap();
        let r = cone_frame(cone.psi_uo_rad(), cone.theta_uo_rad());
        assert!((r.x_axis - cone.axis).length() < 1e-14);
    }

    #[test]
    fn section_points_lie_on_the_plane_and_the_cone_boundary() {
        let cone = VoCone::new(
            DVec3::ZERO,
            DVec3::new(500.0, 100.0, 50.0),
            DVec3::new(0.0, -40.0, 5.0),
            100.0,
        )
        .unwrap()
        .with_truncation(f64::INFINITY);
        let f = SFrame::from_velocity(DVec3::new(40.0, 0.0, 0.0)).unwrap();
        let p = AvoidancePlane::new(&f, 0.3);
        let mut hits = 0;
        for i in 0..64 {
            if let Some(x) = section_point(&cone, &p, i as f64 * 0.1) {
                hits += 1;
                assert!(p.normal.dot(x).abs() < 1e-9);
                assert!(cone.margin(x).abs() < 1e-9);
            }
        }
        assert!(hits > 0);
    }
}
