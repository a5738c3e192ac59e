//! Obstacle motion: one function, [`ObstacleTrack::at`], used by the loop,
//! the metrics and the plots. An obstacle flies at constant velocity
//! (Assumption 2), or along a path: timed waypoints flown piecewise
//! linearly, optionally with fly-by coordinated turns, or a recorded track
//! interpolated linearly. n-frame (NED), m, s.

use glam::{DQuat, DVec3};
use quatvo_guidance::{MAX_POSITION_M, ObstacleState};
use std::sync::Arc;

/// The most samples of one path (waypoints or a recorded track).
pub const MAX_PATH_SAMPLES: usize = 1_000_000;

/// The largest speed of anything that moves in a scenario, m/s: an
/// obstacle, a point of a path, a UAV's initial velocity.
pub const MAX_SPEED_M_S: f64 = 3000.0;

/// The largest speed along a path, m/s.
const MAX_PATH_SPEED_M_S: f64 = MAX_SPEED_M_S;

/// Why a path cannot be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// Fewer than two samples, or more than [`MAX_PATH_SAMPLES`].
    #[error("needs from 2 to {MAX_PATH_SAMPLES} samples [t, n, e, d], got {0}")]
    Count(usize),
    /// A sample is not finite or out of range.
    #[error("sample {index}: {problem}")]
    Sample {
        /// Which sample (from 0).
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// The turn rate is not a positive finite number.
    #[error("must be a positive finite number of degrees per second, got {0}")]
    TurnRate(f64),
    /// A turn at this rate does not fit between its two legs.
    #[error(
        "a turn at this rate needs {lead_m:.1} m of each leg at waypoint {index}, \
         but a leg there is only {leg_m:.1} m long (raise the turn rate or space the waypoints)"
    )]
    TurnTooWide {
        /// Which waypoint.
        index: usize,
        /// The lead distance the turn needs, m.
        lead_m: f64,
        /// The shorter of the two legs' halves, m.
        leg_m: f64,
    },
}

/// One piece of a path from time `t0_s`: a straight line, or a circular
/// arc (a coordinated turn at a constant rate).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Piece {
    /// p(t) = p0 + v (t − t0).
    Line { t0_s: f64, p0_n: DVec3, v_n: DVec3 },
    /// p(t) = c + R(ω (t − t0)) r0, with ω along `w_n`.
    Arc {
        t0_s: f64,
        centre_n: DVec3,
        r0_n: DVec3,
        /// Angular velocity, rad/s, n-frame.
        w_n: DVec3,
    },
}

impl Piece {
    fn t0(&self) -> f64 {
        match *self {
            Piece::Line { t0_s, .. } | Piece::Arc { t0_s, .. } => t0_s,
        }
    }

    fn at(&self, t_s: f64) -> (DVec3, DVec3) {
        match *self {
            Piece::Line { t0_s, p0_n, v_n } => (p0_n + v_n * (t_s - t0_s), v_n),
            Piece::Arc {
                t0_s,
                centre_n,
                r0_n,
                w_n,
            } => {
                let angle = w_n.length() * (t_s - t0_s);
                let r = DQuat::from_axis_angle(w_n.normalize(), angle) * r0_n;
                (centre_n + r, w_n.cross(r))
            }
        }
    }
}

/// How an obstacle moves, as given (the samples are `[t_s, n_m, e_m, d_m]`).
#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    /// Constant velocity from t = 0 (Assumption 2).
    Constant {
        /// Position at t = 0, m.
        p0_n: DVec3,
        /// Velocity, m/s.
        v_n: DVec3,
    },
    /// Timed waypoints, flown piecewise linearly, or with fly-by turns at
    /// `turn_rate_rad_s` (the times are kept on the straight legs up to the
    /// first turn; each turn, shorter than the corner it cuts, brings the
    /// rest of the path forward by the time it saves).
    Waypoints {
        /// The waypoints.
        samples: Vec<[f64; 4]>,
        /// The turn rate, rad/s (`None`: sharp corners).
        turn_rate_rad_s: Option<f64>,
    },
    /// A recorded track, interpolated linearly between samples.
    Recorded {
        /// The samples.
        samples: Vec<[f64; 4]>,
    },
}

/// An obstacle's true motion. Before a path's first sample and after its
/// last, the obstacle flies on at its first and last leg's velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleTrack {
    motion: Motion,
    pieces: Arc<[Piece]>,
    /// Its own protected radius, m (`None`: the scenario's r_ps).
    pub protected_radius_m: Option<f64>,
}

impl ObstacleTrack {
    /// A constant-velocity obstacle (its values are checked when the
    /// configuration is built).
    #[must_use]
    pub fn constant(p0_n: DVec3, v_n: DVec3, protected_radius_m: Option<f64>) -> Self {
        Self {
            motion: Motion::Constant { p0_n, v_n },
            pieces: Arc::new([Piece::Line {
                t0_s: 0.0,
                p0_n,
                v_n,
            }]),
            protected_radius_m,
        }
    }

    /// An obstacle on a path (waypoints or a recorded track): times
    /// strictly increasing, positions within [`MAX_POSITION_M`], speeds
    /// within [`crate::MAX_SPEED_M_S`], turns that fit their legs.
    pub fn on_path(motion: Motion, protected_radius_m: Option<f64>) -> Result<Self, TrackError> {
        let pieces = match &motion {
            Motion::Constant { p0_n, v_n } => {
                return Ok(Self::constant(*p0_n, *v_n, protected_radius_m));
            }
            Motion::Recorded { samples } => lines(samples)?,
            Motion::Waypoints {
                samples,
                turn_rate_rad_s: None,
            } => lines(samples)?,
            Motion::Waypoints {
                samples,
                turn_rate_rad_s: Some(w),
            } => turns(samples, *w)?,
        };
        Ok(Self {
            motion,
            pieces: pieces.into(),
            protected_radius_m,
        })
    }

    /// The motion as given.
    #[must_use]
    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// Whether it flies at constant velocity.
    #[must_use]
    pub fn is_constant(&self) -> bool {
        matches!(self.motion, Motion::Constant { .. })
    }

    /// From when on it flies straight for good, s: the start of its last
    /// piece (−∞ at constant velocity).
    #[must_use]
    pub fn straight_from_s(&self) -> f64 {
        match self.pieces.last() {
            Some(p) if self.pieces.len() > 1 => p.t0(),
            _ => f64::NEG_INFINITY,
        }
    }

    /// Position and velocity at `t_s` (s). Allocation-free, O(log n).
    #[inline]
    #[must_use]
    pub fn at(&self, t_s: f64) -> ObstacleState {
        let k = self.pieces.partition_point(|p| p.t0() <= t_s);
        let (p_n, v_n) = self.pieces[k.saturating_sub(1)].at(t_s);
        ObstacleState {
            p_n,
            v_n,
            cooperative: false,
            protected_radius_m: self.protected_radius_m,
            uncertainty_m: 0.0,
            turn_rate_rad_s: 0.0,
            climb_accel_m_s2: 0.0,
        }
    }
}

/// Checks the samples: their count, finiteness, range, increasing times.
fn check_samples(s: &[[f64; 4]]) -> Result<(), TrackError> {
    if s.len() < 2 || s.len() > MAX_PATH_SAMPLES {
        return Err(TrackError::Count(s.len()));
    }
    let bad = |index, problem: String| Err(TrackError::Sample { index, problem });
    for (i, x) in s.iter().enumerate() {
        if x.iter().any(|v| !v.is_finite()) {
            return bad(i, "must be four finite numbers [t, n, e, d]".into());
        }
        if x[1..].iter().any(|v| v.abs() > MAX_POSITION_M) {
            return bad(i, format!("position beyond ±{MAX_POSITION_M:.0e} m"));
        }
        if x[0].abs() > 1e7 {
            return bad(i, "time beyond ±1e7 s".into());
        }
        if i > 0 {
            let dt = x[0] - s[i - 1][0];
            if !(dt > 0.0) {
                return bad(i, "time must be later than the sample before".into());
            }
            let v = (pos(x) - pos(&s[i - 1])).length() / dt;
            if v > MAX_PATH_SPEED_M_S {
                return bad(
                    i,
                    format!("reached at {v:.0} m/s, beyond {MAX_PATH_SPEED_M_S:.0} m/s"),
                );
            }
        }
    }
    Ok(())
}

fn pos(x: &[f64; 4]) -> DVec3 {
    DVec3::new(x[1], x[2], x[3])
}

/// Straight legs between the samples.
fn lines(s: &[[f64; 4]]) -> Result<Vec<Piece>, TrackError> {
    check_samples(s)?;
    Ok(s.windows(2)
        .map(|w| Piece::Line {
            t0_s: w[0][0],
            p0_n: pos(&w[0]),
            v_n: (pos(&w[1]) - pos(&w[0])) / (w[1][0] - w[0][0]),
        })
        .collect())
}

/// Straight legs joined by fly-by arcs at `rate` rad/s, each flown at its
/// incoming leg's speed (radius v/ω) and tangent to both legs.
fn turns(s: &[[f64; 4]], rate: f64) -> Result<Vec<Piece>, TrackError> {
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(TrackError::TurnRate(rate.to_degrees()));
    }
    let legs = lines(s)?;
    let mut out = Vec::with_capacity(2 * legs.len());
    // The start of the current leg: its time and point (after a turn, the
    // arc's end).
    let (mut t_start, mut p_start) = (s[0][0], pos(&s[0]));
    for i in 0..legs.len() {
        let Piece::Line { v_n: v_in, .. } = legs[i] else {
            unreachable!("lines() makes lines")
        };
        let arc = legs.get(i + 1).and_then(|next| {
            let Piece::Line { v_n: v_out, .. } = *next else {
                return None;
            };
            fly_by(s, i + 1, v_in, v_out, rate).transpose()
        });
        let arc = arc.transpose()?;
        out.push(Piece::Line {
            t0_s: t_start,
            p0_n: p_start,
            v_n: v_in,
        });
        if let Some(a) = arc {
            let t_arc = t_start + (a.start_n - p_start).length() / v_in.length();
            out.push(Piece::Arc {
                t0_s: t_arc,
                centre_n: a.centre_n,
                r0_n: a.start_n - a.centre_n,
                w_n: a.w_n,
            });
            t_start = t_arc + a.duration_s;
            p_start = a.end_n;
        }
    }
    Ok(out)
}

/// A fly-by arc at waypoint `k`.
struct FlyBy {
    start_n: DVec3,
    end_n: DVec3,
    centre_n: DVec3,
    w_n: DVec3,
    duration_s: f64,
}

/// The arc tangent to the legs into and out of waypoint `k` (velocities
/// `v_in`, `v_out`), or `None` for legs in line (or a leg at rest).
fn fly_by(
    s: &[[f64; 4]],
    k: usize,
    v_in: DVec3,
    v_out: DVec3,
    rate: f64,
) -> Result<Option<FlyBy>, TrackError> {
    let (Some(u1), Some(u2)) = (v_in.try_normalize(), v_out.try_normalize()) else {
        return Ok(None);
    };
    let theta = u1.dot(u2).clamp(-1.0, 1.0).acos();
    let axis = u1.cross(u2);
    if theta < 1e-9 {
        return Ok(None);
    }
    let radius = v_in.length() / rate;
    // A reversal has no turn plane and would need a lead of tan(90°).
    let lead = if axis.length() < 1e-12 {
        f64::INFINITY
    } else {
        radius * (0.5 * theta).tan()
    };
    let w = pos(&s[k]);
    let leg = 0.5
        * (w - pos(&s[k - 1]))
            .length()
            .min((pos(&s[k + 1]) - w).length());
    if !(lead <= leg) {
        return Err(TrackError::TurnTooWide {
            index: k,
            lead_m: lead,
            leg_m: leg,
        });
    }
    let axis = axis.normalize();
    let start_n = w - u1 * lead;
    // Towards the turn's inside, perpendicular to the incoming leg.
    let centre_n = start_n + axis.cross(u1) * radius;
    Ok(Some(FlyBy {
        start_n,
        end_n: w + u2 * lead,
        centre_n,
        w_n: axis * rate,
        duration_s: theta / rate,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wp(samples: Vec<[f64; 4]>, rate_deg_s: Option<f64>) -> ObstacleTrack {
        ObstacleTrack::on_path(
            Motion::Waypoints {
                samples,
                turn_rate_rad_s: rate_deg_s.map(f64::to_radians),
            },
            None,
        )
        .unwrap()
    }

    #[test]
    fn linear_interpolation_passes_through_every_waypoint_on_time() {
        let t = wp(
            vec![
                [0.0, 0.0, 0.0, -100.0],
                [10.0, 400.0, 0.0, -100.0],
                [30.0, 400.0, 600.0, -200.0],
            ],
            None,
        );
        for (time, p) in [(0.0, [0.0, 0.0, -100.0]), (10.0, [400.0, 0.0, -100.0])] {
            assert!((t.at(time).p_n - DVec3::from_array(p)).length() < 1e-9);
        }
        let mid = t.at(20.0);
        assert!((mid.p_n - DVec3::new(400.0, 300.0, -150.0)).length() < 1e-9);
        assert!((mid.v_n - DVec3::new(0.0, 30.0, -5.0)).length() < 1e-12);
        // After the last sample it flies on at the last leg's velocity.
        assert!((t.at(40.0).p_n - DVec3::new(400.0, 900.0, -250.0)).length() < 1e-9);
    }

    /// A coordinated turn at rate ω and speed v: radius v/ω, the speed
    /// kept, the heading turned by exactly the legs' angle.
    #[test]
    fn coordinated_turn_keeps_speed_and_radius_v_over_omega() {
        let t = wp(
            vec![
                [0.0, 0.0, 0.0, -100.0],
                [50.0, 2000.0, 0.0, -100.0],
                [100.0, 2000.0, 2000.0, -100.0],
            ],
            Some(6.0),
        );
        let (v, w) = (40.0, 6f64.to_radians());
        let r = v / w;
        let lead = r; // tan(45°) for a 90° turn
        let t_arc = (2000.0 - lead) / v;
        let centre = DVec3::new(2000.0 - lead, r, -100.0);
        for k in 0..=10 {
            let time = t_arc + k as f64 * 0.1 * (0.5 * std::f64::consts::PI / w);
            let s = t.at(time);
            assert!(((s.p_n - centre).length() - r).abs() < 1e-6, "radius");
            assert!((s.v_n.length() - v).abs() < 1e-9, "speed");
        }
        let after = t.at(t_arc + 0.5 * std::f64::consts::PI / w + 1.0);
        assert!((after.v_n - DVec3::new(0.0, v, 0.0)).length() < 1e-9);
        // Continuous where the pieces meet.
        let eps = 1e-7;
        for time in [t_arc, t_arc + 0.5 * std::f64::consts::PI / w] {
            assert!((t.at(time - eps).p_n - t.at(time + eps).p_n).length() < 1e-4);
        }
    }

    #[test]
    fn bad_paths_are_typed_errors() {
        let m = |samples, r| Motion::Waypoints {
            samples,
            turn_rate_rad_s: r,
        };
        let e = |motion| ObstacleTrack::on_path(motion, None).unwrap_err();
        assert_eq!(e(m(vec![[0.0; 4]], None)), TrackError::Count(1));
        let back = vec![[1.0, 0.0, 0.0, 0.0], [1.0, 5.0, 0.0, 0.0]];
        assert!(matches!(
            e(m(back, None)),
            TrackError::Sample { index: 1, .. }
        ));
        let nan = vec![[0.0, 0.0, 0.0, 0.0], [1.0, f64::NAN, 0.0, 0.0]];
        assert!(matches!(e(m(nan, None)), TrackError::Sample { .. }));
        let sharp = vec![
            [0.0, 0.0, 0.0, 0.0],
            [10.0, 100.0, 0.0, 0.0],
            [20.0, 100.0, 100.0, 0.0],
        ];
        assert!(matches!(
            e(m(sharp.clone(), Some(0.01))),
            TrackError::TurnTooWide { index: 1, .. }
        ));
        assert!(matches!(e(m(sharp, Some(-1.0))), TrackError::TurnRate(_)));
    }
}
