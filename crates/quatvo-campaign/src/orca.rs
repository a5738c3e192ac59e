//! The `orca` arm: dodgy_3d's ORCA (the first-order, holonomic velocity
//! obstacle of RVO2-3D) chooses the avoidance velocity, which goes into the
//! same guidance, control and plant as quatvo's. dodgy_3d works in f32 with
//! its own glam (0.29); the conversion is at this edge only.
//!
//! Two settings. The fair one ([`Orca::fair`], the `orca` arm) gets what
//! quatvo's own VO gets: its preferred velocity points at the goal, its
//! agent has the full r_ps (the intruders are points), and the intruders
//! are taken where they will be, relative to the UAV, once its response
//! delay has passed (the kinodynamic VO's δ, half the roll-in). The plain
//! one ([`Orca::plain`], `orca-plain`) is how ORCA was first fed here:
//! spheres of r_ps/2 each, the current velocity preferred, no delay. In
//! both the intruders take no responsibility (they do not avoid; with
//! reciprocal responsibility an intruder that is another UAV avoiding too
//! takes half, 1:1) and the time horizon is the guidance's look-ahead (at least 10 s). ORCA may slow
//! down; a fixed-wing aircraft may not, so the direction of ORCA's velocity
//! is flown at the UAV's speed.
//!
//! When quatvo resolves by heading alone (`plane_frame = "level"` and the
//! one fixed plane δ = 0, as the airspace base flies), the fair ORCA does
//! too: it solves on the horizontal projection (every position and
//! velocity with z = 0, so ORCA's planes are vertical and its velocity
//! level) and its velocity is flown level.

use glam::DVec3;
use quatvo_guidance::{KinematicState, ObstacleState, VelocitySource};
use std::borrow::Cow;

/// dodgy_3d's ORCA as a [`VelocitySource`].
#[derive(Clone, Copy, Debug)]
pub struct Orca {
    /// ORCA's time horizon, s.
    pub time_horizon_s: f64,
    /// The guidance period, s (ORCA's time step).
    pub time_step_s: f64,
    /// The goal its preferred velocity points at (`None`: the current
    /// velocity is preferred).
    pub goal_n: Option<DVec3>,
    /// The UAV's agent has the whole protected radius (else half, and the
    /// intruders the other half).
    pub full_radius: bool,
    /// The UAV's response (the kinodynamic VO's: δ(α) = delay + the time
    /// to turn by α); the intruders' relative positions are advanced by
    /// δ of the turn ORCA asks for (`Response::INSTANT`: not at all).
    pub response: quatvo_guidance::Response,
    /// Solve on the horizontal projection and fly level (see the module's
    /// doc).
    pub horizontal: bool,
    /// A cooperative intruder (another UAV, avoiding too) takes half:
    /// ORCA's responsibility 1:1, as the guidance's
    /// `Responsibility::Reciprocal` asks. Otherwise the UAV takes all of
    /// it (the intruder's responsibility 0).
    pub reciprocal: bool,
}

/// Whether `g` resolves by heading alone: level planes, the one plane
/// δ = 0.
fn heading_only(g: &quatvo_guidance::GuidanceConfig) -> bool {
    g.plane_frame == quatvo_guidance::PlaneFrame::Level
        && matches!(g.plane_policy, quatvo_guidance::PlanePolicy::Fixed { delta_rad } if delta_rad == 0.0)
}

/// The passes of the fixed point δ → ORCA's velocity → its turn α → δ(α).
const DELAY_PASSES: usize = 3;

impl Orca {
    /// The fair setting for a UAV flying with guidance `g`.
    #[must_use]
    pub fn fair(g: &quatvo_guidance::GuidanceConfig, time_horizon_s: f64) -> Self {
        Self {
            time_horizon_s,
            time_step_s: g.period_s,
            goal_n: Some(g.goal_n),
            full_radius: true,
            response: g.response,
            horizontal: heading_only(g),
            reciprocal: g.responsibility == quatvo_guidance::Responsibility::Reciprocal,
        }
    }

    /// The plain setting.
    #[must_use]
    pub fn plain(time_horizon_s: f64, time_step_s: f64) -> Self {
        Self {
            time_horizon_s,
            time_step_s,
            goal_n: None,
            full_radius: false,
            response: quatvo_guidance::Response::INSTANT,
            horizontal: false,
            reciprocal: false,
        }
    }
}

fn f32v(v: DVec3) -> dodgy_3d::Vec3 {
    dodgy_3d::Vec3::new(v.x as f32, v.y as f32, v.z as f32)
}

impl VelocitySource for Orca {
    fn name(&self) -> &'static str {
        if self.full_radius {
            "orca"
        } else {
            "orca-plain"
        }
    }

    fn velocity(
        &mut self,
        state: &KinematicState,
        intruders: &[(ObstacleState, f64)],
    ) -> Option<DVec3> {
        let speed = state.v_n.length();
        if intruders.is_empty() || !(speed > 0.0) {
            return None;
        }
        // The same allowance for the turn as the kinodynamic VO: the
        // intruders where they will be once the turn asked for is flown.
        let mut v = self.solve(state, intruders, self.response.delay_s)?;
        for _ in 1..DELAY_PASSES {
            let alpha = state.v_n.angle_between(v);
            v = self.solve(state, intruders, self.response.delay_for_s(alpha))?;
        }
        Some(v)
    }
}

impl Orca {
    /// ORCA's velocity at the UAV's speed with the intruders' relative
    /// positions advanced by `delay_s`.
    fn solve(
        &self,
        state: &KinematicState,
        intruders: &[(ObstacleState, f64)],
        delay_s: f64,
    ) -> Option<DVec3> {
        let speed = state.v_n.length();
        let flat = |v: DVec3| {
            if self.horizontal {
                DVec3::new(v.x, v.y, 0.0)
            } else {
                v
            }
        };
        // Positions relative to the UAV keep f32's digits.
        let r_ps = intruders[0].1;
        let own_r = if self.full_radius { r_ps } else { 0.5 * r_ps };
        let me = dodgy_3d::Agent {
            position: dodgy_3d::Vec3::ZERO,
            velocity: f32v(flat(state.v_n)),
            radius: own_r as f32,
            avoidance_responsibility: 1.0,
        };
        let others: Vec<Cow<'_, dodgy_3d::Agent>> = intruders
            .iter()
            .map(|(o, r)| {
                let ahead = (o.v_n - state.v_n) * delay_s;
                Cow::Owned(dodgy_3d::Agent {
                    position: f32v(flat(o.p_n - state.p_n + ahead)),
                    velocity: f32v(flat(o.v_n)),
                    radius: (r - own_r).max(0.0) as f32,
                    avoidance_responsibility: if o.cooperative && self.reciprocal {
                        1.0
                    } else {
                        0.0
                    },
                })
            })
            .collect();
        let preferred = self
            .goal_n
            .and_then(|g| flat(g - state.p_n).try_normalize())
            .map_or(flat(state.v_n), |u| u * speed);
        let opts = dodgy_3d::AvoidanceOptions {
            time_horizon: self.time_horizon_s as f32,
        };
        let v = me.compute_avoiding_velocity(
            &others,
            f32v(preferred),
            speed as f32,
            self.time_step_s as f32,
            &opts,
        );
        let v = flat(DVec3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z)));
        v.try_normalize().map(|u| u * speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    /// The UAV north at 40 m/s from the origin; an intruder 1 km ahead,
    /// `offset_m` east of the line, coming south at 40 m/s; ORCA's answer.
    fn head_on(offset_m: f64) -> (KinematicState, ObstacleState, DVec3) {
        let state = KinematicState {
            p_n: DVec3::ZERO,
            v_n: DVec3::new(40.0, 0.0, 0.0),
            q_nb: DQuat::IDENTITY,
        };
        let o = ObstacleState {
            p_n: DVec3::new(1000.0, offset_m, 0.0),
            v_n: DVec3::new(-40.0, 0.0, 0.0),
            cooperative: false,
            protected_radius_m: None,
            uncertainty_m: 0.0,
            turn_rate_rad_s: 0.0,
            climb_accel_m_s2: 0.0,
        };
        let mut orca = Orca::plain(25.0, 0.5);
        let v = orca.velocity(&state, &[(o, 100.0)]).unwrap();
        (state, o, v)
    }

    /// Head-on at 80 m/s of closing speed, 20 m off the line: ORCA turns
    /// the velocity off the collision line (an oracle: the straight-line
    /// closest approach of the new velocity is above r_ps), at the UAV's
    /// speed.
    #[test]
    fn orca_turns_off_a_head_on_collision_course() {
        let (state, o, v) = head_on(20.0);
        assert!((v.length() - 40.0).abs() < 1e-9);
        let w = v - o.v_n;
        let r = o.p_n - state.p_n;
        let t = (r.dot(w) / w.length_squared()).max(0.0);
        let miss = (r - w * t).length();
        assert!(miss >= 99.0, "miss {miss} m with v = {v}");
    }

    /// As measured: 1 m off the collision line at 1 km, dodgy_3d 0.5.2
    /// returns the velocity unchanged (its shadow-cone normal collapses in
    /// f32 for an almost exactly head-on geometry). quatvo's own decision
    /// turns there. A baseline's behaviour, recorded, not corrected.
    #[test]
    fn regress_dodgy_3d_orca_keeps_course_when_almost_exactly_head_on() {
        let (state, _, v) = head_on(1.0);
        assert!((v - state.v_n).length() < 1e-3, "{v}");
    }

    /// With an intruder that is no threat (far behind, opening), the fair
    /// setting flies towards the goal (east here) at the UAV's speed, and
    /// the plain one keeps the current velocity (north): the preferred
    /// velocities by construction.
    #[test]
    fn the_fair_setting_prefers_the_goal_and_the_plain_one_the_current_velocity() {
        let state = KinematicState {
            p_n: DVec3::ZERO,
            v_n: DVec3::new(40.0, 0.0, 0.0),
            q_nb: DQuat::IDENTITY,
        };
        let behind = ObstacleState {
            p_n: DVec3::new(-3000.0, 0.0, 0.0),
            v_n: DVec3::new(-40.0, 0.0, 0.0),
            cooperative: false,
            protected_radius_m: None,
            uncertainty_m: 0.0,
            turn_rate_rad_s: 0.0,
            climb_accel_m_s2: 0.0,
        };
        let mut fair = Orca {
            goal_n: Some(DVec3::new(0.0, 5000.0, 0.0)),
            full_radius: true,
            response: quatvo_guidance::Response {
                delay_s: 0.36,
                turn_rate_rad_s: 0.245,
            },
            ..Orca::plain(25.0, 0.5)
        };
        let v = fair.velocity(&state, &[(behind, 100.0)]).unwrap();
        assert!((v - DVec3::new(0.0, 40.0, 0.0)).length() < 1e-3, "{v}");
        let mut plain = Orca::plain(25.0, 0.5);
        let v = plain.velocity(&state, &[(behind, 100.0)]).unwrap();
        assert!((v - state.v_n).length() < 1e-3, "{v}");
    }

    /// Horizontal ORCA against a head-on intruder 20 m off the line and
    /// 10 m below: its velocity is level, at the UAV's speed, and its
    /// straight-line closest approach in the horizontal projection (the
    /// oracle) clears r_ps.
    #[test]
    fn horizontal_orca_turns_level_and_clears_in_the_horizontal() {
        let (state, mut o, _) = head_on(20.0);
        o.p_n.z = 10.0;
        let mut orca = Orca {
            horizontal: true,
            ..Orca::plain(25.0, 0.5)
        };
        let v = orca.velocity(&state, &[(o, 100.0)]).unwrap();
        assert_eq!(v.z, 0.0);
        assert!((v.length() - 40.0).abs() < 1e-9);
        let w = (v - o.v_n).truncate();
        let r = (o.p_n - state.p_n).truncate();
        let t = (r.dot(w) / w.length_squared()).max(0.0);
        let miss = (r - w * t).length();
        assert!(miss >= 99.0, "miss {miss} m with v = {v}");
    }

    /// The straight-line closest approach of two points at `p_a`, `p_b`
    /// with velocities `v_a`, `v_b` (the oracle), m.
    fn miss(p_a: DVec3, v_a: DVec3, p_b: DVec3, v_b: DVec3) -> f64 {
        let (r, w) = (p_b - p_a, v_b - v_a);
        let t = (-r.dot(w) / w.length_squared()).max(0.0);
        (r + w * t).length()
    }

    /// Two UAVs head-on, 20 m off the line, each with ORCA and the other
    /// cooperative. Reciprocal (1:1, van den Berg et al.'s split): the
    /// pair's closest approach clears r_ps when both take their velocity,
    /// and not when only one does. Full: one alone clears it.
    #[test]
    fn reciprocal_orca_clears_together_and_not_alone_and_full_clears_alone() {
        let (a, mut b, _) = head_on(20.0);
        b.cooperative = true;
        let b_state = KinematicState {
            p_n: b.p_n,
            v_n: b.v_n,
            q_nb: DQuat::from_rotation_z(std::f64::consts::PI),
        };
        let a_seen = ObstacleState {
            p_n: a.p_n,
            v_n: a.v_n,
            cooperative: true,
            ..b
        };
        let with = |reciprocal: bool| Orca {
            reciprocal,
            ..Orca::plain(25.0, 0.5)
        };
        let v_a = with(true).velocity(&a, &[(b, 100.0)]).unwrap();
        let v_b = with(true).velocity(&b_state, &[(a_seen, 100.0)]).unwrap();
        assert!(miss(a.p_n, v_a, b.p_n, v_b) >= 99.0);
        assert!(miss(a.p_n, v_a, b.p_n, b.v_n) < 90.0);
        let v_full = with(false).velocity(&a, &[(b, 100.0)]).unwrap();
        assert!(miss(a.p_n, v_full, b.p_n, b.v_n) >= 99.0);
    }
}
