//! Obstacle motion: one function, [`ObstacleTrack::at`], used by the loop,
//! the metrics and the plots.

use glam::DVec3;
use quatvo_guidance::ObstacleState;

/// An obstacle's true motion: constant velocity from t = 0 (Assumption 2),
/// n-frame (NED).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleTrack {
    /// Position at t = 0, p_OBS^n, m.
    pub p0_n: DVec3,
    /// Velocity v_OBS^n, m/s.
    pub v_n: DVec3,
    /// Its own protected radius, m (`None`: the scenario's r_ps).
    pub protected_radius_m: Option<f64>,
}

impl ObstacleTrack {
    /// Position and velocity at `t_s` (s).
    #[inline]
    #[must_use]
    pub fn at(&self, t_s: f64) -> ObstacleState {
        ObstacleState {
            p_n: self.p0_n + self.v_n * t_s,
            v_n: self.v_n,
            cooperative: false,
            protected_radius_m: self.protected_radius_m,
        }
    }
}
