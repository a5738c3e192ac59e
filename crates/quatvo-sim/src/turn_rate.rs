//! Each intruder's turn rate, from its track: the course change of the
//! velocity the guidance sees, over the oldest of the velocities kept that
//! is at least [`TURN_BASELINE_S`] old, divided by the time between them.
//! With exact sensing a constant-rate turn gives its rate exactly; a
//! straight track gives 0. Under `avoidance.intent = "turn"` the guidance
//! takes a turning track's chord velocity (`quatvo_guidance::Intent`).
//!
//! Tracks are keyed by the intruder's place in the traffic (obstacles,
//! then UAVs), so an intruder that leaves the sensor's range and comes back
//! keeps its own history. Frames: n (NED); positive turns are clockwise
//! seen from above (to the right).

use glam::DVec3;
use quatvo_guidance::ObstacleState;

/// The span over which the turn rate is measured, s.
pub const TURN_BASELINE_S: f64 = 1.0;

/// How many past velocities are kept per intruder.
const KEPT: usize = 8;

/// The velocities seen of each intruder at the last guidance steps.
#[derive(Clone, Debug, Default)]
pub struct TurnRates {
    /// (t, v) of the last [`KEPT`] steps, newest last, by traffic index.
    seen: Vec<Vec<(f64, DVec3)>>,
}

impl TurnRates {
    /// Records the intruders `states` (traffic indices `index`) seen at
    /// `t_s`, and sets each one's `turn_rate_rad_s`.
    pub fn update(&mut self, t_s: f64, states: &mut [ObstacleState], index: &[usize]) {
        for (o, &k) in states.iter_mut().zip(index) {
            if self.seen.len() <= k {
                self.seen.resize_with(k + 1, Vec::new);
            }
            let h = &mut self.seen[k];
            if h.len() == KEPT {
                h.remove(0);
            }
            h.push((t_s, o.v_n));
            o.turn_rate_rad_s = rate_rad_s(h);
        }
    }
}

/// The turn rate of the velocities `h` (newest last), rad/s; 0 without two
/// of them or below 1 m/s horizontally.
fn rate_rad_s(h: &[(f64, DVec3)]) -> f64 {
    let Some(&(t1, v1)) = h.last() else {
        return 0.0;
    };
    let from = h
        .iter()
        .rev()
        .find(|(t, _)| t1 - t >= TURN_BASELINE_S - 1e-9);
    let Some(&(t0, v0)) = from.or(h.first()) else {
        return 0.0;
    };
    let dt = t1 - t0;
    if !(dt > 0.0) || v0.x.hypot(v0.y) < 1.0 || v1.x.hypot(v1.y) < 1.0 {
        return 0.0;
    }
    let turned = (v0.x * v1.y - v0.y * v1.x).atan2(v0.x * v1.x + v0.y * v1.y);
    let rate = turned / dt;
    if rate.is_finite() { rate } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seen(v_n: DVec3) -> ObstacleState {
        ObstacleState {
            p_n: DVec3::ZERO,
            v_n,
            cooperative: false,
            protected_radius_m: None,
            uncertainty_m: 0.0,
            turn_rate_rad_s: 0.0,
        }
    }

    /// Velocities sampled every 0.5 s from a constant-rate turn give that
    /// rate back (the course is ω·t by construction); a straight track
    /// gives 0; another intruder's history is its own.
    #[test]
    fn the_rate_of_a_sampled_turn_is_its_rate() {
        for rate in [0.05, -0.03, 0.2] {
            let mut t = TurnRates::default();
            let mut last = [seen(DVec3::X), seen(DVec3::X)];
            for k in 0..6 {
                let s = 0.5 * f64::from(k);
                let (sn, cs) = (rate * s).sin_cos();
                last = [
                    seen(DVec3::new(30.0 * cs, 30.0 * sn, 0.0)),
                    seen(DVec3::new(0.0, 25.0, 1.0)),
                ];
                t.update(s, &mut last, &[3, 0]);
            }
            assert!((last[0].turn_rate_rad_s - rate).abs() < 1e-12, "{rate}");
            assert_eq!(last[1].turn_rate_rad_s, 0.0);
        }
    }
}
