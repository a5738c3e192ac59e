//! A floor in the decision ([`Floor`]): a horizontal plane that no
//! candidate velocity may reach within a horizon, as TCAS inhibits
//! descents near the ground. For a UAV at NED z = p_z above a floor at
//! z_f (so z_f > p_z: NED z grows downwards), the straight path at v
//! reaches it within T when v_z·T > z_f − p_z. So its velocity
//! obstacle is the open half-space v_z > c with c = max(0, (z_f − p_z)/T):
//! convex, and below the floor every descent. On one plane's candidate
//! circle, with t = tan(α/2), the test is the sign of a quadratic in t
//! ([`FloorVo::exit`]).
//!
//! Conventions: n-frame (NED), m, m/s and s; t = tan(α/2). No allocation.

use crate::bernstein::first_root;
use crate::error::GeometryError;
use crate::plane::AvoidancePlane;
use glam::DVec3;

/// A floor the decision keeps every candidate above: its height as NED z
/// (m; the ground's z less the floor's height above it) and the horizon
/// T within which no candidate's straight path may reach it (s, > 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Floor {
    /// The floor's NED z, m (altitude is −z).
    pub z_n_m: f64,
    /// The horizon T, s.
    pub horizon_s: f64,
}

impl Floor {
    /// Checks it: z finite within [`crate::MAX_COORDINATE`], T finite and
    /// positive.
    pub fn validate(&self) -> Result<(), GeometryError> {
        if !self.z_n_m.is_finite() || self.z_n_m.abs() > crate::MAX_COORDINATE {
            return Err(GeometryError::InvalidArgument {
                name: "floor.z_n_m",
                problem: "must be finite and within the coordinate bound",
            });
        }
        if !(self.horizon_s.is_finite() && self.horizon_s > 0.0) {
            return Err(GeometryError::InvalidArgument {
                name: "floor.horizon_s",
                problem: "must be finite and positive",
            });
        }
        Ok(())
    }

    /// The fastest descent it allows a UAV at NED z `p_z_m`, m/s (≥ 0):
    /// max(0, (z_f − p_z)/T).
    #[must_use]
    pub fn max_descent_m_s(&self, p_z_m: f64) -> f64 {
        ((self.z_n_m - p_z_m) / self.horizon_s).max(0.0)
    }

    /// Its velocity obstacle for a UAV at NED z `p_z_m`.
    pub(crate) fn vo(&self, p_z_m: f64) -> FloorVo {
        FloorVo {
            max_down_m_s: self.max_descent_m_s(p_z_m),
            gap_m: self.z_n_m - p_z_m,
            horizon_s: self.horizon_s,
        }
    }
}

/// A [`Floor`]'s velocity obstacle for one UAV position: the velocities
/// whose downward component exceeds `max_down_m_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FloorVo {
    /// c, m/s (≥ 0).
    max_down_m_s: f64,
    /// z_f − p_z, m (negative: below the floor).
    gap_m: f64,
    horizon_s: f64,
}

impl FloorVo {
    /// Whether it holds `v` (n-frame, m/s).
    pub(crate) fn blocks(&self, v: DVec3) -> bool {
        v.z > self.max_down_m_s
    }

    /// When the straight path at `v` reaches the floor, s, where it
    /// holds `v` (0 below the floor); `None` where it does not.
    pub(crate) fn time_to_conflict(&self, v: DVec3) -> Option<f64> {
        self.blocks(v)
            .then(|| (self.gap_m / v.z).clamp(0.0, self.horizon_s))
    }

    /// The t at which its blocked piece holding `t0` ends, walking in
    /// direction `dir` (±1) on the candidate circle of `plane` at `speed`:
    /// the nearest sign change of q(t) = (1 + t²)(speed·u_z(t) − c), the
    /// quadratic speed((1 − t²)x_z + 2t·y_z) − c(1 + t²); `None` when it
    /// holds the circle up to |t| = `t_max`. A root may lie a rounding
    /// inside: the caller steps outside.
    pub(crate) fn exit(
        &self,
        plane: &AvoidancePlane,
        speed: f64,
        t0: f64,
        dir: f64,
        t_max: f64,
    ) -> Option<f64> {
        let (xz, yz, c) = (plane.x.z * speed, plane.y.z * speed, self.max_down_m_s);
        let q = [xz - c, 2.0 * yz, -xz - c];
        first_root(&q, t0, dir * t_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plane::SFrame;
    use crate::velocity::direction_t;

    /// The walk's end against a fine sweep of the half-space test along
    /// the circle, in planes from level to vertical, above and below the
    /// floor.
    #[test]
    fn the_exit_is_where_a_sweep_of_the_half_space_test_first_frees_the_circle() {
        let v = DVec3::new(40.0, 0.0, 8.0);
        let frame = SFrame::from_velocity(v).unwrap();
        let mut checked = 0;
        for p_z in [-300.0, -130.0, -100.5, -90.0] {
            let vo = Floor {
                z_n_m: -100.0,
                horizon_s: 25.0,
            }
            .vo(p_z);
            for delta in [0.0, 0.4, 1.2, core::f64::consts::FRAC_PI_2, -2.0, 3.0] {
                let plane = AvoidancePlane::new(&frame, delta);
                let held = |t: f64| vo.blocks(direction_t(&plane, t).0 * 40.0);
                for dir in [1.0, -1.0] {
                    if !held(0.0) {
                        continue;
                    }
                    let n = 200_000;
                    let sweep = (1..=n)
                        .map(|k| dir * f64::from(k) / f64::from(n))
                        .find(|&t| !held(t));
                    match (vo.exit(&plane, 40.0, 0.0, dir, 1.0), sweep) {
                        (Some(e), Some(s)) => {
                            assert!((e - s).abs() < 1e-5, "{p_z} {delta} {dir}: {e} {s}");
                            checked += 1;
                        }
                        (e, s) => assert_eq!(e.is_some(), s.is_some(), "{p_z} {delta}"),
                    }
                }
            }
        }
        assert!(checked >= 8, "{checked}");
    }
}
