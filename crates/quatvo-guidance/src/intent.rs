//! Intent from the track: the velocity the decision takes for an intruder
//! whose track turns ([`Intent::Turn`], [`ObstacleState::turn_rate_rad_s`],
//! which the simulator's tracks estimate).
//!
//! A velocity obstacle takes the intruder on a straight line. One that
//! turns at ω is, after a time τ, at the end of an arc: the chord from
//! where it is now to there is the straight line that meets it at τ. The
//! decision takes that chord's velocity, `(q(τ) − q(0))/τ`, for τ the
//! time to the closest approach against the chord (a fixed point, a few
//! passes from the straight line's), at most the look-ahead and half a
//! circle. At τ the chord and the arc coincide, and before it the arc
//! bows out from the chord by at most its sagitta `R(1 − cos(ωτ/2))`,
//! R = V/ω: the prediction is exact at the closest approach and close
//! near it, where the collision is decided.
//!
//! Only non-cooperative intruders: a UAV running this guidance turns to
//! avoid and turns back, which a constant turn would mispredict. A turn
//! slower than [`MIN_TURN_RATE_RAD_S`] is taken as straight (the track's
//! estimate says so), so a straight intruder, seen exactly, keeps the
//! straight-line VO bit for bit.
//!
//! Frames: n (NED); the turn is about the n-frame z axis (a coordinated,
//! level turn at the intruder's present climb rate).

use crate::state::ObstacleState;
use glam::DVec3;

/// How the decision predicts an intruder's path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Intent {
    /// On a straight line at its present velocity (the paper's VO).
    #[default]
    Straight,
    /// Turning at the rate its track shows: the chord velocity to where
    /// the turn takes it at the closest approach.
    Turn,
}

/// The slowest turn taken as a turn, rad/s (0.5°/s, a sixth of a
/// standard-rate turn).
pub const MIN_TURN_RATE_RAD_S: f64 = 0.5 * core::f64::consts::PI / 180.0;

/// Where an intruder at `p` with velocity `v`, turning at `rate` about the
/// vertical, is after `t` (s), relative to `p`.
fn arc_offset(v: DVec3, rate: f64, t: f64) -> DVec3 {
    let (s, c) = (rate * t).sin_cos();
    // ∫₀ᵗ R(ωs)·v_h ds for the horizontal part; the climb goes on.
    let (a, b) = (s / rate, (1.0 - c) / rate);
    DVec3::new(a * v.x - b * v.y, b * v.x + a * v.y, v.z * t)
}

/// The straight-line time of the closest approach of the ownship (`p`,
/// `v`) and an intruder (`q`, `w`), s (≥ 0).
fn cpa_time_s(p: DVec3, v: DVec3, q: DVec3, w: DVec3) -> f64 {
    let (r, u) = (q - p, w - v);
    let uu = u.length_squared();
    if uu < 1e-12 {
        0.0
    } else {
        (-r.dot(u) / uu).max(0.0)
    }
}

/// The velocity the decision takes for an intruder `o` turning at `rate`,
/// seen from the ownship at `p` flying `v`, over at most `horizon_s`: the
/// chord velocity to its place at the closest approach (three passes of
/// the fixed point from the straight line's time; the time at most the
/// horizon and half a circle, and at least 1 s).
#[must_use]
pub fn chord_velocity(p: DVec3, v: DVec3, o: &ObstacleState, rate: f64, horizon_s: f64) -> DVec3 {
    if rate == 0.0 {
        return o.v_n;
    }
    let most = horizon_s.min(core::f64::consts::PI / rate.abs()).max(1.0);
    let mut w = o.v_n;
    for _ in 0..3 {
        let tau = cpa_time_s(p, v, o.p_n, w).clamp(1.0, most);
        w = arc_offset(o.v_n, rate, tau) / tau;
    }
    w
}

/// `obstacles` as the decision takes them under [`Intent::Turn`]: a
/// turning, non-cooperative one with its chord velocity
/// ([`chord_velocity`]), every other as it is. Writes into `out` (cleared
/// first).
pub(crate) fn predicted(
    (p, v): (DVec3, DVec3),
    obstacles: &[ObstacleState],
    horizon_s: f64,
    out: &mut Vec<ObstacleState>,
) {
    out.clear();
    out.extend(obstacles.iter().map(|o| {
        if !turning(o) {
            return *o;
        }
        ObstacleState {
            v_n: chord_velocity(p, v, o, o.turn_rate_rad_s, horizon_s),
            ..*o
        }
    }));
}

/// Whether [`Intent::Turn`] takes `o` off its straight line: a
/// non-cooperative intruder whose track turns at least
/// [`MIN_TURN_RATE_RAD_S`].
pub(crate) fn turning(o: &ObstacleState) -> bool {
    let rate = o.turn_rate_rad_s;
    !o.cooperative && rate.is_finite() && rate.abs() >= MIN_TURN_RATE_RAD_S
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obstacle(p_n: DVec3, v_n: DVec3) -> ObstacleState {
        ObstacleState::exact(p_n, v_n)
    }

    /// A quarter circle at ω = 0.1 rad/s and 40 m/s ends R = 400 m ahead
    /// and 400 m to the side (a circle's geometry), and the climb goes on
    /// linearly.
    #[test]
    fn a_quarter_circle_ends_one_radius_ahead_and_aside() {
        let v = DVec3::new(40.0, 0.0, -2.0);
        let t = core::f64::consts::FRAC_PI_2 / 0.1;
        let d = arc_offset(v, 0.1, t);
        assert!(
            (d - DVec3::new(400.0, 400.0, -2.0 * t)).length() < 1e-9,
            "{d}"
        );
    }

    /// The chord velocity brings a straight intruder to where the turning
    /// one is at the closest approach against the chord (the fixed
    /// point's own condition, checked on the arc itself).
    #[test]
    fn the_chord_meets_the_arc_at_the_closest_approach() {
        let (p, v) = (DVec3::ZERO, DVec3::new(40.0, 0.0, 0.0));
        let o = obstacle(
            DVec3::new(1200.0, -300.0, 0.0),
            DVec3::new(-30.0, 20.0, 0.0),
        );
        let rate = 0.04;
        let w = chord_velocity(p, v, &o, rate, 60.0);
        let tau = cpa_time_s(p, v, o.p_n, w);
        let on_arc = o.p_n + arc_offset(o.v_n, rate, tau);
        let on_chord = o.p_n + w * tau;
        assert!(
            on_arc.distance(on_chord) < 0.5,
            "{}",
            on_arc.distance(on_chord)
        );
    }
}
