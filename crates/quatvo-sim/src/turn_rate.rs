//! Each intruder's turn rate and climb-rate change, from its track: the
//! course change and the climb-rate change of the velocity the guidance
//! sees, over the oldest of the velocities kept that is at least
//! [`TURN_BASELINE_S`] old, divided by the time between them. With exact
//! sensing a constant-rate turn gives its rate exactly, and a constant
//! climb-rate change its rate; a straight, steady track gives 0 for both.
//! A noisy track's rate counts only when it stands out of its own noise:
//! above [`TURN_GATE_SIGMAS`] times the 1σ a straight track's would have,
//! √2·σ_v/(V_h·Δt) for the turn and √2·σ_v/Δt for the climb, for the
//! filter's velocity error σ_v per axis (each velocity's course is off by
//! about σ_v/V_h). Under `avoidance.intent = "turn"` the guidance takes a
//! manoeuvring track's chord velocity (`quatvo_guidance::Intent`).
//!
//! Tracks are keyed by the intruder's place in the traffic (obstacles,
//! then UAVs), so an intruder that leaves the sensor's range and comes back
//! keeps its own history. Frames: n (NED); positive turns are clockwise
//! seen from above (to the right).

use glam::DVec3;
use quatvo_guidance::ObstacleState;

/// The span over which the turn rate is measured, s.
pub const TURN_BASELINE_S: f64 = 1.0;

/// How many of its own noise's 1σ a noisy track's turn rate must exceed
/// to count.
pub const TURN_GATE_SIGMAS: f64 = 3.0;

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
    /// `t_s`, and sets each one's `turn_rate_rad_s` and
    /// `climb_accel_m_s2`; `sigma_v(k)` is the 1σ
    /// of intruder `k`'s velocity error, m/s (0 when exact).
    pub fn update(
        &mut self,
        t_s: f64,
        states: &mut [ObstacleState],
        index: &[usize],
        sigma_v: impl Fn(usize) -> f64,
    ) {
        for (o, &k) in states.iter_mut().zip(index) {
            if self.seen.len() <= k {
                self.seen.resize_with(k + 1, Vec::new);
            }
            let h = &mut self.seen[k];
            if h.len() == KEPT {
                h.remove(0);
            }
            h.push((t_s, o.v_n));
            let (rate, accel) = baseline(h).map_or((0.0, 0.0), |(v0, v1, dt)| {
                let sigma = sigma_v(k);
                (
                    rate_rad_s(v0, v1, dt, sigma),
                    climb_accel_m_s2(v0, v1, dt, sigma),
                )
            });
            o.turn_rate_rad_s = rate;
            o.climb_accel_m_s2 = accel;
        }
    }
}

/// The velocities of `h` (newest last) the rates are taken over: the
/// oldest at least [`TURN_BASELINE_S`] before the newest (or the oldest
/// kept), the newest, and the time between them, s; `None` without two
/// of them apart in time.
fn baseline(h: &[(f64, DVec3)]) -> Option<(DVec3, DVec3, f64)> {
    let &(t1, v1) = h.last()?;
    let from = h
        .iter()
        .rev()
        .find(|(t, _)| t1 - t >= TURN_BASELINE_S - 1e-9);
    let &(t0, v0) = from.or(h.first())?;
    let dt = t1 - t0;
    (dt > 0.0).then_some((v0, v1, dt))
}

/// `rate` if it is finite and stands above [`TURN_GATE_SIGMAS`] times
/// `noise`, its 1σ on a straight, steady track; 0 otherwise.
fn gated(rate: f64, noise: f64) -> f64 {
    if rate.is_finite() && rate.abs() > TURN_GATE_SIGMAS * noise {
        rate
    } else {
        0.0
    }
}

/// The turn rate from velocity `v0` to `v1`, `dt` (s) later, rad/s; 0
/// below 1 m/s horizontally, or within [`TURN_GATE_SIGMAS`] of the noise
/// of velocities `sigma_v` (m/s) off.
fn rate_rad_s(v0: DVec3, v1: DVec3, dt: f64, sigma_v: f64) -> f64 {
    if v0.x.hypot(v0.y) < 1.0 || v1.x.hypot(v1.y) < 1.0 {
        return 0.0;
    }
    let turned = (v0.x * v1.y - v0.y * v1.x).atan2(v0.x * v1.x + v0.y * v1.y);
    let speed = v0.x.hypot(v0.y).min(v1.x.hypot(v1.y));
    gated(
        turned / dt,
        core::f64::consts::SQRT_2 * sigma_v / (speed * dt),
    )
}

/// The climb-rate change from velocity `v0` to `v1`, `dt` (s) later,
/// m/s² (positive: the climb rate grows); 0 within [`TURN_GATE_SIGMAS`] of
/// the noise of velocities `sigma_v` (m/s) off.
fn climb_accel_m_s2(v0: DVec3, v1: DVec3, dt: f64, sigma_v: f64) -> f64 {
    // n is NED: the climb rate is −v_z.
    gated((v0.z - v1.z) / dt, core::f64::consts::SQRT_2 * sigma_v / dt)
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
            climb_accel_m_s2: 0.0,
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
                t.update(s, &mut last, &[3, 0], |_| 0.0);
            }
            assert!((last[0].turn_rate_rad_s - rate).abs() < 1e-12, "{rate}");
            assert_eq!(last[1].turn_rate_rad_s, 0.0);
        }
    }

    /// The share of 1,998 guidance steps (every 0.5 s, the first two left
    /// out) at which `read` of a track of `velocity(t)` plus independent
    /// seeded Gaussian noise of σ = 0.3 m/s on `axes` is right: 0 when
    /// `moving` is false, nonzero when it is true.
    fn share_right(
        rng: &mut rand_chacha::ChaCha8Rng,
        velocity: impl Fn(f64) -> DVec3,
        axes: DVec3,
        read: fn(&ObstacleState) -> f64,
        moving: bool,
    ) -> f64 {
        use rand_distr::{Distribution, Normal};
        let noise = Normal::new(0.0, 0.3).unwrap();
        let mut t = TurnRates::default();
        let mut hits = 0;
        for k in 0..2000 {
            let s = 0.5 * f64::from(k);
            let e = DVec3::new(noise.sample(rng), noise.sample(rng), noise.sample(rng));
            let mut one = [seen(velocity(s) + e * axes)];
            t.update(s, &mut one, &[0], |_| 0.3);
            let got = read(&one[0]);
            hits += usize::from(k >= 2 && (got != 0.0) == moving);
        }
        hits as f64 / 1998.0
    }

    /// Under velocity noise of σ = 0.3 m/s at 40 m/s, sampled every 0.5 s
    /// (seeded Gaussian noise, independent per sample: harsher than a
    /// filter's, whose errors are correlated), a straight track's rate
    /// stays 0 in at least 99 % of 2,000 steps (a 3σ gate passes 0.27 % of
    /// Gaussian noise), and a 6°/s turn is still seen in at least 95 %.
    #[test]
    fn noise_is_gated_and_a_real_turn_still_seen() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for (rate, want) in [(0.0_f64, 0.99), (6.0_f64.to_radians(), 0.95)] {
            let circle = |s: f64| {
                let (sn, cs) = (rate * s).sin_cos();
                DVec3::new(40.0 * cs, 40.0 * sn, 0.0)
            };
            let horizontal = DVec3::new(1.0, 1.0, 0.0);
            let read = |o: &ObstacleState| o.turn_rate_rad_s;
            let share = share_right(&mut rng, circle, horizontal, read, rate != 0.0);
            assert!(share >= want, "rate {rate}: {share}");
        }
    }

    /// Velocities sampled every 0.5 s from a constant climb-rate change
    /// (the climb rate c₀ + a·t, NED's v_z = −(c₀ + a·t)) give a back;
    /// a steady climb gives 0, and so does a turn at a steady climb.
    #[test]
    fn the_climb_rate_change_of_a_sampled_track_is_its_rate() {
        for a in [0.4, -0.25, 2.0] {
            let mut t = TurnRates::default();
            let mut last = [seen(DVec3::X), seen(DVec3::X)];
            for k in 0..6 {
                let s = 0.5 * f64::from(k);
                let (sn, cs) = (0.05 * s).sin_cos();
                last = [
                    seen(DVec3::new(30.0, 0.0, -(-3.0 + a * s))),
                    seen(DVec3::new(30.0 * cs, 30.0 * sn, -2.0)),
                ];
                t.update(s, &mut last, &[1, 0], |_| 0.0);
            }
            assert!((last[0].climb_accel_m_s2 - a).abs() < 1e-12, "{a}");
            assert_eq!(last[0].turn_rate_rad_s, 0.0);
            assert_eq!(last[1].climb_accel_m_s2, 0.0);
        }
    }

    /// Under vertical velocity noise of σ = 0.3 m/s, sampled every 0.5 s
    /// (seeded, independent per sample), a steady climb's change stays 0
    /// in at least 99 % of 2,000 steps, and a change of 2.5 m/s² (above the
    /// gate's 3·√2·0.3 = 1.27 m/s² over the 1 s baseline) is still seen in
    /// at least 95 %. (The estimate is a difference of two velocities, so
    /// the climb rate's size does not enter it.)
    #[test]
    fn vertical_noise_is_gated_and_a_real_climb_change_still_seen() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for (a, want) in [(0.0_f64, 0.99), (2.5, 0.95)] {
            let climbing = |s: f64| DVec3::new(40.0, 0.0, -(a * s));
            let read = |o: &ObstacleState| o.climb_accel_m_s2;
            let share = share_right(&mut rng, climbing, DVec3::Z, read, a != 0.0);
            assert!(share >= want, "a {a}: {share}");
        }
    }
}
