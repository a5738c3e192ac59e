//! The physical limit of an encounter: the largest separation any
//! manoeuvre within the aircraft's load-factor limit could keep from an
//! intruder flying straight on, from the moment of the warning
//! ([`best_miss_m`]).
//!
//! The manoeuvres searched: the UAV flies on for half its roll-in time (the
//! turn rate ramps up as it rolls), then turns at the level-turn rate of
//! n_max, ω = g√(n²−1)/V, at constant speed in one plane through its
//! velocity (every 5° of the plane's angle about the velocity), until its
//! heading has changed by β (every 5° from 0 to 180°), then flies straight.
//! The same lateral acceleration is taken in every plane (the level-turn
//! value: a pull-up has g less, a push-over g more). The separation is
//! sampled every 20 ms until the range has opened for good. The result is
//! the best of that family: a real manoeuvre that keeps it exists (under
//! the model), so `avoidable` is never claimed falsely for that family;
//! a finer or wider family (speed changes) could only do better.
//!
//! Frames: n (NED), m, m/s, s.

use glam::DVec3;
use quatvo_dynamics::ManoeuvreLimits;

/// Step of the searched plane angle and heading change, rad (5°).
pub const SEARCH_STEP_RAD: f64 = 5.0 * core::f64::consts::PI / 180.0;

/// Sampling interval of the separation, s.
pub const SAMPLE_S: f64 = 0.02;

/// The turns in one plane: the UAV flies on for `delay_s`, then turns at
/// `rate` towards `e_hat` (perpendicular to `v_hat`) at constant speed.
struct PlaneTurn {
    p: DVec3,
    v_hat: DVec3,
    e_hat: DVec3,
    speed: f64,
    delay_s: f64,
    rate: f64,
}

impl PlaneTurn {
    /// Position and velocity at `t` (s) while still turning (t ≤ delay +
    /// π/rate).
    fn state(&self, t: f64) -> (DVec3, DVec3) {
        let (v, d) = (self.speed, self.delay_s);
        if t <= d {
            return (self.p + self.v_hat * (v * t), self.v_hat * v);
        }
        let r = v / self.rate;
        let (sn, cs) = (self.rate * (t - d)).sin_cos();
        let p = self.p + self.v_hat * (v * d) + (self.v_hat * sn + self.e_hat * (1.0 - cs)) * r;
        (p, (self.v_hat * cs + self.e_hat * sn) * v)
    }

    /// The best miss over the turns of 5°, 10°, …, 180° in this plane, m:
    /// for the turn stopped at β, the smaller of the closest approach while
    /// turning (sampled every [`SAMPLE_S`], a running minimum shared by
    /// every β) and the closed-form closest approach of the straight flight
    /// after it.
    fn best_miss_m(&self, p_o: DVec3, v_o: DVec3) -> f64 {
        let n_turns = (core::f64::consts::PI / SEARCH_STEP_RAD).round() as usize;
        let gap = |t: f64| (self.state(t).0 - (p_o + v_o * t)).length();
        let (mut running, mut t, mut best) = (f64::INFINITY, 0.0, f64::NEG_INFINITY);
        for k in 1..=n_turns {
            let t_k = self.delay_s + k as f64 * SEARCH_STEP_RAD / self.rate;
            while t < t_k {
                running = running.min(gap(t));
                t += SAMPLE_S;
            }
            let (p_k, v_k) = self.state(t_k);
            let after = cpa_m(p_k, v_k, p_o + v_o * t_k, v_o);
            best = best.max(running.min(gap(t_k)).min(after));
        }
        best
    }
}

/// The largest separation from an intruder at `p_o`, `v_o` (straight on)
/// that the UAV at `p`, `v` can keep with the manoeuvres of the module
/// docs, m. `limits` are the aircraft's at its speed.
#[must_use]
pub fn best_miss_m(limits: &ManoeuvreLimits, p: DVec3, v: DVec3, p_o: DVec3, v_o: DVec3) -> f64 {
    let speed = v.length();
    let straight = cpa_m(p, v, p_o, v_o);
    let Some(v_hat) = v.try_normalize() else {
        return straight;
    };
    let side = v_hat.any_orthonormal_vector();
    let up = v_hat.cross(side);
    let n_planes = (2.0 * core::f64::consts::PI / SEARCH_STEP_RAD).round() as usize;
    (0..n_planes)
        .map(|i| {
            let (s, c) = (i as f64 * SEARCH_STEP_RAD).sin_cos();
            PlaneTurn {
                p,
                v_hat,
                e_hat: side * c + up * s,
                speed,
                delay_s: 0.5 * limits.roll_in_s,
                rate: limits.turn_rate_rad_s,
            }
            .best_miss_m(p_o, v_o)
        })
        .fold(straight, f64::max)
}

/// The closest approach of straight-line motion from now on, m.
#[must_use]
pub fn cpa_m(p: DVec3, v: DVec3, p_o: DVec3, v_o: DVec3) -> f64 {
    let r = p_o - p;
    let w = v_o - v;
    let ww = w.length_squared();
    let t = if ww > 0.0 {
        (-r.dot(w) / ww).max(0.0)
    } else {
        0.0
    };
    (r + w * t).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits(turn_rate: f64) -> ManoeuvreLimits {
        ManoeuvreLimits {
            speed_m_s: 40.0,
            c_lift_max: 1.2,
            load_factor: 3.8,
            lateral_accel_m_s2: 40.0 * turn_rate,
            turn_rate_rad_s: turn_rate,
            roll_rate_rad_s: 1.8,
            roll_in_s: 0.0,
        }
    }

    /// A stationary intruder dead ahead at distance D, no delay: the best
    /// turn keeps it at distance at least √(D² + R²) − R from the circle
    /// of radius R tangent to the path (the turning circle's nearest point;
    /// the law of the circle), up to the 5° and 20 ms grid.
    #[test]
    fn turning_circle_law_bounds_a_stationary_obstacle_ahead() {
        let (d, w) = (300.0, 0.4);
        let r = 40.0 / w;
        let got = best_miss_m(
            &limits(w),
            DVec3::ZERO,
            DVec3::new(40.0, 0.0, 0.0),
            DVec3::new(d, 0.0, 0.0),
            DVec3::ZERO,
        );
        let circle = (d * d + r * r).sqrt() - r;
        assert!(got >= circle - 1.0, "{got} vs {circle}");
        assert!(got <= d + 1e-9, "cannot do better than the start range");
    }

    /// A head-on intruder closing at 200 m/s from 300 m: 1.5 s is far too
    /// little to turn at 0.1 rad/s (lateral offset ≈ ½aT² = 4.5 m); the
    /// best is the crude bound ½·a·t² at the time of closest approach, and
    /// slower intruders leave more.
    #[test]
    fn kinematics_bound_the_head_on_miss_by_half_a_t_squared() {
        let got = best_miss_m(
            &limits(0.1),
            DVec3::ZERO,
            DVec3::new(40.0, 0.0, 0.0),
            DVec3::new(300.0, 0.0, 0.0),
            DVec3::new(-160.0, 0.0, 0.0),
        );
        let t = 300.0 / 200.0;
        let bound = 0.5 * 4.0 * t * t;
        assert!(got <= bound * 1.05 + 0.5, "{got} vs {bound}");
        assert!(got >= 0.8 * bound, "{got} vs {bound}");
    }
}
