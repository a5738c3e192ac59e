//! The VO cone of eqs. 10–11 and 13, membership (eq. 14) and its ray-cast
//! definition (eq. 10), plus the finite-horizon variant of Definition 1.

use crate::error::{GeometryError, check_vec};
use glam::DVec3;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::Ball;

/// The velocity obstacle of one obstacle, as a cone in velocity space
/// (n-frame, m/s).
///
/// Conventions:
/// - the VO is the single-nappe cone with apex `O_vo = v_OBS` (eq. 11),
///   unit axis `k̂` from the UAV towards the obstacle, and half-angle
///   `η = asin(r_ps/d_uo)`; `v_UAV` is inside iff the relative velocity
///   `v_UAV − v_OBS` points into the protected sphere (eq. 10);
/// - eq. 11's `k_vo` has length d_vo; here `axis` is the unit vector and
///   `d_vo_m` is kept separately (eq. 14 is evaluated with the unit axis);
/// - `truncation_m_s` is eq. 12's `q ∈ [0, d_vo]`, the cone's axial extent in
///   velocity space. It only affects the shape classification (a section cut
///   by it is a "triangle"); membership uses the infinite cone.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VoCone {
    /// Apex `O_vo = v_OBS`, n-frame, m/s.
    pub apex_m_s: DVec3,
    /// Unit axis `k̂ = (p_OBS − p_UAV)/d_uo`, n-frame.
    pub axis: DVec3,
    /// Half-angle η_vo, rad, in (0, π/2).
    pub half_angle_rad: f64,
    /// sin η_vo = r_ps/d_uo.
    pub sin_half_angle: f64,
    /// cos η_vo = d_ai/d_uo.
    pub cos_half_angle: f64,
    /// UAV-to-obstacle distance d_uo, m.
    pub distance_m: f64,
    /// Protected radius r_ps, m.
    pub protected_radius_m: f64,
    /// Tangent length `d_ai = √(d_uo² − r_ps²)`, m (eq. 11).
    pub d_ai_m: f64,
    /// `d_vo = d_ai²/d_uo`, m (eq. 11).
    pub d_vo_m: f64,
    /// `r_vo = r_ps·d_ai/d_uo`, m (eq. 11).
    pub r_vo_m: f64,
    /// Obstacle position relative to the UAV, `p_OBS − p_UAV`, n-frame, m.
    pub relative_position_m: DVec3,
    /// Axial extent of the truncated cone in velocity space (eq. 12), m/s.
    pub truncation_m_s: f64,
}

impl VoCone {
    /// Builds the cone from the UAV position, the obstacle position and
    /// velocity (n-frame, m and m/s) and the protected radius `r_ps` (m,
    /// `r_UAV + r_OBS` of eq. 10). The truncation is eq. 12's d_vo.
    ///
    /// `d_uo ≤ r_ps` is [`GeometryError::InConflict`].
    #[inline]
    pub fn new(
        p_uav_n: DVec3,
        p_obs_n: DVec3,
        v_obs_n: DVec3,
        protected_radius_m: f64,
    ) -> Result<Self, GeometryError> {
        check_vec("p_uav_n", p_uav_n)?;
        check_vec("p_obs_n", p_obs_n)?;
        check_vec("v_obs_n", v_obs_n)?;
        crate::error::check_positive("protected_radius_m", protected_radius_m)?;
        check_vec("protected_radius_m", DVec3::splat(protected_radius_m))?;
        let rel = p_obs_n - p_uav_n;
        let d = rel.length();
        if !(d > protected_radius_m) {
            return Err(GeometryError::InConflict {
                distance_m: d,
                radius_m: protected_radius_m,
            });
        }
        let axis = rel / d;
        let r = protected_radius_m;
        let d_ai = ((d - r) * (d + r)).sqrt();
        let sin_eta = r / d;
        let d_vo = d_ai * d_ai / d;
        Ok(Self {
            apex_m_s: v_obs_n,
            axis,
            half_angle_rad: sin_eta.asin(),
            sin_half_angle: sin_eta,
            cos_half_angle: d_ai / d,
            distance_m: d,
            protected_radius_m: r,
            d_ai_m: d_ai,
            d_vo_m: d_vo,
            r_vo_m: r * d_ai / d,
            relative_position_m: rel,
            truncation_m_s: d_vo,
        })
    }

    /// Azimuth ψ_uo of the axis, rad (eq. 11's spherical coordinates).
    #[must_use]
    pub fn psi_uo_rad(&self) -> f64 {
        self.axis.y.atan2(self.axis.x)
    }

    /// Elevation θ_uo of the axis, rad, positive along +z (down, NED), so
    /// that `k̂ = [cos θ cos ψ, cos θ sin ψ, sin θ]` (eq. 11).
    #[must_use]
    pub fn theta_uo_rad(&self) -> f64 {
        self.axis.z.clamp(-1.0, 1.0).asin()
    }

    /// The same cone with another axial truncation (m/s; must be positive,
    /// `f64::INFINITY` for an untruncated cone).
    #[must_use]
    pub fn with_truncation(mut self, truncation_m_s: f64) -> Self {
        if truncation_m_s > 0.0 {
            self.truncation_m_s = truncation_m_s;
        }
        self
    }

    /// Signed membership margin `‖v − O‖·sin(η − θ)` (m/s), θ the angle
    /// between `v − O` and the axis: positive strictly inside the VO, zero on
    /// its boundary, negative outside (eq. 14's inequality, in its sine
    /// form). Computed as `along·sin η − across·cos η`, which keeps its
    /// precision for a thin cone: eq. 14's cosine form,
    /// `(v − O)·k̂ − cos η ‖v − O‖`, loses the angle to √ε ≈ 10⁻⁸ rad there
    /// (`cargo xtask fuzz` found a cone of 4.5·10⁻⁴ rad whose answer sat
    /// that far inside).
    #[inline]
    #[must_use]
    pub fn margin(&self, v_uav_n: DVec3) -> f64 {
        let w = v_uav_n - self.apex_m_s;
        let along = w.dot(self.axis);
        let across = (w - self.axis * along).length();
        along * self.sin_half_angle - across * self.cos_half_angle
    }

    /// Angular margin: the angle between `v − O` and the axis minus η, rad.
    /// Negative inside, positive outside; `π/2 − η` ... `π − η` behind. For
    /// `v = O` (zero relative velocity) it is `π − η`, far outside.
    #[must_use]
    pub fn angular_margin(&self, v_uav_n: DVec3) -> f64 {
        let w = v_uav_n - self.apex_m_s;
        let along = w.dot(self.axis);
        let across = (w - self.axis * along).length();
        if along == 0.0 && across == 0.0 {
            return core::f64::consts::PI - self.half_angle_rad;
        }
        across.atan2(along) - self.half_angle_rad
    }

    /// Eq. 14 (normalised): is `v_uav_n` inside the VO? The boundary counts
    /// as outside, and so does a zero relative velocity.
    #[inline]
    #[must_use]
    pub fn contains(&self, v_uav_n: DVec3) -> bool {
        self.margin(v_uav_n) > 0.0
    }

    /// Eq. 10 computed literally with parry3d-f64: does the ray from the UAV
    /// along the relative velocity hit the protected sphere `D(p_OBS, r_ps)`?
    /// Must agree with [`Self::contains`] away from tangency.
    #[must_use]
    pub fn contains_by_ray_cast(&self, v_uav_n: DVec3) -> bool {
        self.hit_time_s(v_uav_n, f64::MAX).is_some()
    }

    /// Finite-horizon VO (Definition 1): does the UAV, at the relative
    /// velocity `v_uav_n − v_OBS`, enter the protected sphere within
    /// `horizon_s` seconds? Uses parry3d-f64's ray cast, whose time of impact
    /// is in seconds because the ray direction is the relative velocity.
    #[must_use]
    pub fn collides_within(&self, v_uav_n: DVec3, horizon_s: f64) -> bool {
        horizon_s >= 0.0 && self.hit_time_s(v_uav_n, horizon_s).is_some()
    }

    /// Time until the UAV would first touch the protected sphere at constant
    /// velocities, s, if within `max_s`.
    #[must_use]
    pub fn hit_time_s(&self, v_uav_n: DVec3, max_s: f64) -> Option<f64> {
        let v_rel = v_uav_n - self.apex_m_s;
        if v_rel == DVec3::ZERO || !v_rel.is_finite() {
            return None;
        }
        // The sphere sits at the obstacle; the ray starts at the UAV.
        let ball = Ball::new(self.protected_radius_m);
        let ray = Ray::new(-self.relative_position_m, v_rel);
        ball.cast_ray(&Pose::IDENTITY, &ray, max_s, true)
    }
}
