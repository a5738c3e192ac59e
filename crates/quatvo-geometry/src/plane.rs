//! The s-frame and the avoidance planes S^δ of eq. 16.
//!
//! Convention (eq. 16, not eq. 18): the rotation-plane coordinates are
//! `[x^δ, y^δ, z^δ] = R_s^δ [x^s, y^s, z^s]` with
//! `R_s^δ = [[1, 0, 0], [0, cos δ, sin δ], [0, −sin δ, cos δ]]`, and S^δ is
//! the plane `z^δ = 0`. Hence, in s-coordinates,
//! - the in-plane axes are `x̂_s` and `ŷ_δ = (0, cos δ, sin δ)`,
//! - the plane normal is `n̂_δ = (0, −sin δ, cos δ)`,
//!
//! which is the s-frame's x-y plane rotated by +δ about `x_s` (right hand):
//! δ = 0 is the x_s-y_s plane, δ = 90° the x_s-z_s plane. Eq. 18 prints the
//! normal as `(0, sin δ, cos δ)`, the plane rotated by −δ; eq. 19 here uses
//! `|k̂·n̂_δ|` so that the sign of the normal does not matter, but the plane
//! itself is eq. 16's. Positive α (eq. 22) rotates `x̂_s` towards `ŷ_δ`.

use crate::error::{GeometryError, check_vec};
use glam::{DQuat, DVec3};

/// The refined plane set of plane selection's step 1 (`select.rs`), rad:
/// every 15° in (−90°, 90°].
pub const REFINED_PLANES_RAD: [f64; 12] = {
    let mut d = [0.0; 12];
    let mut i = 0;
    while i < 12 {
        d[i] = (-75.0 + 15.0 * i as f64) * core::f64::consts::PI / 180.0;
        i += 1;
    }
    d
};

/// The paper's plane set 𝒜𝒢 = [0, ±π/4, π/2] (Algorithm 1, line 1), rad.
pub const PAPER_PLANES_RAD: [f64; 4] = [
    0.0,
    core::f64::consts::FRAC_PI_4,
    -core::f64::consts::FRAC_PI_4,
    core::f64::consts::FRAC_PI_2,
];

/// The velocity frame s expressed in n: `x` along the UAV velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SFrame {
    /// x_s in n-frame coordinates (unit, along v_UAV).
    pub x: DVec3,
    /// y_s in n-frame coordinates (unit).
    pub y: DVec3,
    /// z_s in n-frame coordinates (unit), `x × y`.
    pub z: DVec3,
}

impl SFrame {
    /// The s-frame of an attitude `q_ns` (s-frame coordinates into n), as the
    /// guidance layer has it (`q_ns = q_nb ⊗ q_bs`, §2.1).
    #[must_use]
    pub fn from_quat(q_ns: DQuat) -> Self {
        Self {
            x: q_ns * DVec3::X,
            y: q_ns * DVec3::Y,
            z: q_ns * DVec3::Z,
        }
    }

    /// A wings-level s-frame for a bare velocity (n-frame, NED): `x` along
    /// `v_n`, `y` horizontal to the right, `z = x × y` (downwards for level
    /// flight). For a vertical velocity, `y` is east. For users of the
    /// geometry alone; the guidance uses [`Self::from_quat`].
    pub fn from_velocity(v_n: DVec3) -> Result<Self, GeometryError> {
        check_vec("v_n", v_n)?;
        let x = v_n.try_normalize().ok_or(GeometryError::ZeroSpeed)?;
        let y = DVec3::Z.cross(x).try_normalize().unwrap_or(DVec3::Y);
        Ok(Self {
            x,
            y,
            z: x.cross(y),
        })
    }
}

/// One avoidance plane S^δ through the origin of velocity space, containing
/// v_UAV (n-frame vectors; see the module docs for the convention).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AvoidancePlane {
    /// Rotation angle δ about x_s, rad.
    pub delta_rad: f64,
    /// First in-plane axis, `x̂_s` (n-frame, unit).
    pub x: DVec3,
    /// Second in-plane axis, `ŷ_δ = cos δ ŷ_s + sin δ ẑ_s` (n-frame, unit).
    pub y: DVec3,
    /// Plane normal `n̂_δ = −sin δ ŷ_s + cos δ ẑ_s` (n-frame, unit).
    pub normal: DVec3,
}

impl AvoidancePlane {
    /// The plane S^δ of the s-frame `frame`, δ in rad.
    #[inline]
    #[must_use]
    pub fn new(frame: &SFrame, delta_rad: f64) -> Self {
        let (s, c) = sin_cos(delta_rad);
        Self {
            delta_rad,
            x: frame.x,
            y: frame.y * c + frame.z * s,
            normal: frame.z * c - frame.y * s,
        }
    }

    /// The candidate velocity of eq. 22, `K(α) v_UAV^δ`: speed `speed_m_s`,
    /// rotated by `alpha_rad` from `x̂_s` towards `ŷ_δ`, n-frame, m/s.
    #[inline]
    #[must_use]
    pub fn velocity(&self, alpha_rad: f64, speed_m_s: f64) -> DVec3 {
        let (s, c) = alpha_rad.sin_cos();
        (self.x * c + self.y * s) * speed_m_s
    }
}

/// `delta_rad.sin_cos()`, from a table made once for the paper's and the
/// refined planes (the same bits: the table is made by `sin_cos` itself),
/// which every avoidance decision builds.
#[inline(never)]
fn sin_cos(delta_rad: f64) -> (f64, f64) {
    const N: usize = PAPER_PLANES_RAD.len() + REFINED_PLANES_RAD.len();
    static TABLE: std::sync::OnceLock<[(u64, f64, f64); N]> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| {
        let mut t = [(0, 0.0, 0.0); N];
        for (e, &d) in t
            .iter_mut()
            .zip(PAPER_PLANES_RAD.iter().chain(&REFINED_PLANES_RAD))
        {
            let (s, c) = d.sin_cos();
            *e = (d.to_bits(), s, c);
        }
        t
    });
    let bits = delta_rad.to_bits();
    match table.iter().find(|e| e.0 == bits) {
        Some(&(_, s, c)) => (s, c),
        None => delta_rad.sin_cos(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_contains_velocity_and_rotates_positively_about_x_s() {
        let f = SFrame::from_velocity(DVec3::new(30.0, 10.0, -5.0)).unwrap();
        let d = 0.6_f64;
        let p = AvoidancePlane::new(&f, d);
        assert!(p.normal.dot(f.x).abs() < 1e-15);
        // Rotating the delta = 0 plane's y axis by +delta about x_s gives y_delta.
        let q = DQuat::from_axis_angle(f.x, d);
        assert!((q * f.y - p.y).length() < 1e-15);
        assert!((q * f.z - p.normal).length() < 1e-15);
        // In s-coordinates the normal is (0, -sin d, cos d), eq. 16.
        let n_s = DVec3::new(p.normal.dot(f.x), p.normal.dot(f.y), p.normal.dot(f.z));
        assert!((n_s - DVec3::new(0.0, -d.sin(), d.cos())).length() < 1e-15);
    }

    #[test]
    fn level_velocity_gives_frd_like_frame() {
        let f = SFrame::from_velocity(DVec3::new(40.0, 0.0, 0.0)).unwrap();
        assert_eq!((f.x, f.y, f.z), (DVec3::X, DVec3::Y, DVec3::Z));
        assert_eq!(
            SFrame::from_velocity(DVec3::ZERO),
            Err(GeometryError::ZeroSpeed)
        );
    }
}
