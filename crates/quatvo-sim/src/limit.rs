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

/// The UAV's place on a turn at one time, in the parts that are the same
/// for every plane: before the turn, the place itself; while turning,
/// `v̂·sin θ` and `1 − cos θ` (θ = ω(t − delay)), so that the place is
/// `p + v̂·V·delay + (v̂·sin θ + ê·(1 − cos θ))·V/ω` for the plane's `ê`.
/// With the intruder's place `q_n` at that time.
#[derive(Clone, Copy)]
struct Point {
    turning: bool,
    along_n: DVec3,
    across: f64,
    q_n: DVec3,
}

/// A stop of the turn (after 5°, 10°, …): its time, place parts and
/// velocity parts (v̂·cos θ and sin θ while turning).
#[derive(Clone, Copy)]
struct Stop {
    t: f64,
    at: Point,
    v_along: DVec3,
    v_across: f64,
}

/// The turns of every plane, from one start: the sample times (every
/// [`SAMPLE_S`], accumulated from 0) and the stop times of each β, with
/// their plane-independent parts worked out once (and the samples only as
/// far as some plane needs them).
struct Turns {
    p: DVec3,
    v_hat: DVec3,
    speed: f64,
    delay_s: f64,
    rate: f64,
    p_o: DVec3,
    v_o: DVec3,
    /// p + v̂·V·delay, m.
    turn_start_n: DVec3,
    /// V/ω, m.
    radius_m: f64,
    stops: Vec<Stop>,
    samples: Vec<Point>,
    /// The time of the next sample to make, s.
    t_next: f64,
    /// For each stop made so far, the number of samples before it.
    ends: Vec<usize>,
}

impl Turns {
    fn new(
        p: DVec3,
        v_hat: DVec3,
        speed: f64,
        limits: &ManoeuvreLimits,
        p_o: DVec3,
        v_o: DVec3,
    ) -> Self {
        let (delay_s, rate) = (0.5 * limits.roll_in_s, limits.turn_rate_rad_s);
        let mut turns = Self {
            p,
            v_hat,
            speed,
            delay_s,
            rate,
            p_o,
            v_o,
            turn_start_n: p + v_hat * (speed * delay_s),
            radius_m: speed / rate,
            stops: Vec::new(),
            samples: Vec::new(),
            t_next: 0.0,
            ends: Vec::new(),
        };
        let n_turns = (core::f64::consts::PI / SEARCH_STEP_RAD).round() as usize;
        turns.stops = (1..=n_turns)
            .map(|k| turns.stop(delay_s + k as f64 * SEARCH_STEP_RAD / rate))
            .collect();
        turns
    }

    /// The parts at `t` (s), with (sin θ, cos θ) while turning.
    fn point(&self, t: f64) -> (Point, Option<(f64, f64)>) {
        let (v, d) = (self.speed, self.delay_s);
        let q_n = self.p_o + self.v_o * t;
        if t <= d {
            let along_n = self.p + self.v_hat * (v * t);
            let at = Point {
                turning: false,
                along_n,
                across: 0.0,
                q_n,
            };
            return (at, None);
        }
        let (sn, cs) = (self.rate * (t - d)).sin_cos();
        let at = Point {
            turning: true,
            along_n: self.v_hat * sn,
            across: 1.0 - cs,
            q_n,
        };
        (at, Some((sn, cs)))
    }

    fn stop(&self, t: f64) -> Stop {
        let (at, sc) = self.point(t);
        let (v_along, v_across) = sc.map_or((self.v_hat, 0.0), |(sn, cs)| (self.v_hat * cs, sn));
        Stop {
            t,
            at,
            v_along,
            v_across,
        }
    }

    /// The number of samples before stop `k` (making them, and those of the
    /// stops before, when first asked for).
    fn end(&mut self, k: usize) -> usize {
        while self.ends.len() <= k {
            let t_stop = self.stops[self.ends.len()].t;
            while self.t_next < t_stop {
                let at = self.point(self.t_next).0;
                self.samples.push(at);
                self.t_next += SAMPLE_S;
            }
            self.ends.push(self.samples.len());
        }
        self.ends[k]
    }

    /// The UAV's place on the plane's turn at `at`, m.
    #[inline]
    fn place_n(&self, at: &Point, e_hat: DVec3) -> DVec3 {
        if at.turning {
            self.turn_start_n + (at.along_n + e_hat * at.across) * self.radius_m
        } else {
            at.along_n
        }
    }

    /// The UAV's velocity on the plane's turn at stop `s`, m/s.
    fn velocity_n(&self, s: &Stop, e_hat: DVec3) -> DVec3 {
        if s.at.turning {
            (s.v_along + e_hat * s.v_across) * self.speed
        } else {
            s.v_along * self.speed
        }
    }

    /// The best miss over the turns of 5°, 10°, …, 180° in the plane of
    /// `e_hat` (perpendicular to v̂), m: for the turn stopped at β, the
    /// smaller of the closest approach while turning (sampled every
    /// [`SAMPLE_S`], a running minimum shared by every β) and the
    /// closed-form closest approach of the straight flight after it.
    ///
    /// Every later β's miss is at most the running minimum, so the search
    /// stops once that is at or below this plane's best so far (which is
    /// then its best), or below `floor` (m), a miss already reached by
    /// another manoeuvre (the plane's value returned may then be below its
    /// true best, but both are at most `floor`). The maximum over planes is
    /// therefore the same, bit for bit, as without stopping. Squared
    /// distances are compared: the square root is monotone, so the minimum
    /// and maximum commute with it exactly.
    fn best_miss_m(&mut self, e_hat: DVec3, floor: f64) -> f64 {
        // A small margin keeps the stop safe against the rounding of floor².
        let stop2 = floor * floor * (1.0 - 1e-12);
        let (mut running2, mut j, mut best2) = (f64::INFINITY, 0, f64::NEG_INFINITY);
        for k in 0..self.stops.len() {
            let end = self.end(k);
            for at in &self.samples[j..end] {
                running2 = running2.min((self.place_n(at, e_hat) - at.q_n).length_squared());
            }
            j = end;
            // Every later β's miss is at most the running minimum.
            if running2 <= stop2 || running2 <= best2 {
                break;
            }
            let stop = self.stops[k];
            let p_k = self.place_n(&stop.at, e_hat);
            let after2 = cpa2_m2(p_k, self.velocity_n(&stop, e_hat), stop.at.q_n, self.v_o);
            let at_stop2 = (p_k - stop.at.q_n).length_squared();
            best2 = best2.max(running2.min(at_stop2).min(after2));
        }
        if best2 < 0.0 { best2 } else { best2.sqrt() }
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
    let first = away_plane(v_hat, side, up, cpa_miss_n(p, v, p_o, v_o), n_planes);
    let mut turns = Turns::new(p, v_hat, speed, limits, p_o, v_o);
    // Every plane is searched (the maximum does not depend on the order);
    // starting with the plane that turns away from the intruder's place at
    // the straight closest approach raises the floor early.
    (0..n_planes)
        .map(|j| (first + j) % n_planes)
        .fold(straight, |best, i| {
            let (s, c) = (i as f64 * SEARCH_STEP_RAD).sin_cos();
            best.max(turns.best_miss_m(side * c + up * s, best))
        })
}

/// The index of the searched plane whose turn direction is nearest to
/// the opposite of `miss` (its part across `v_hat`); 0 when it has none.
fn away_plane(v_hat: DVec3, side: DVec3, up: DVec3, miss: DVec3, n_planes: usize) -> usize {
    let away = -(miss - v_hat * miss.dot(v_hat));
    let angle = away.dot(up).atan2(away.dot(side));
    if !angle.is_finite() || away.length_squared() == 0.0 {
        return 0;
    }
    let k = (angle.rem_euclid(2.0 * core::f64::consts::PI) / SEARCH_STEP_RAD).round();
    (k as usize) % n_planes
}

/// The intruder's place relative to the UAV at the straight closest
/// approach, m (n frame).
fn cpa_miss_n(p: DVec3, v: DVec3, p_o: DVec3, v_o: DVec3) -> DVec3 {
    let (r, w) = (p_o - p, v_o - v);
    let ww = w.length_squared();
    let t = if ww > 0.0 {
        (-r.dot(w) / ww).max(0.0)
    } else {
        0.0
    };
    r + w * t
}

/// The closest approach of straight-line motion from now on, m.
#[must_use]
pub fn cpa_m(p: DVec3, v: DVec3, p_o: DVec3, v_o: DVec3) -> f64 {
    cpa_miss_n(p, v, p_o, v_o).length()
}

/// The square of [`cpa_m`], m² (the same arithmetic without the root).
fn cpa2_m2(p: DVec3, v: DVec3, p_o: DVec3, v_o: DVec3) -> f64 {
    cpa_miss_n(p, v, p_o, v_o).length_squared()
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

    /// The family of the module docs searched by brute force: every plane
    /// in order, every β, every sample, with distances (no floor, no
    /// squares). The oracle of the stopped search below.
    fn brute_force_best_miss_m(
        l: &ManoeuvreLimits,
        p: DVec3,
        v: DVec3,
        p_o: DVec3,
        v_o: DVec3,
    ) -> f64 {
        let v_hat = v.normalize();
        let side = v_hat.any_orthonormal_vector();
        let up = v_hat.cross(side);
        let mut best = cpa_m(p, v, p_o, v_o);
        for i in 0..72 {
            let (s, c) = (i as f64 * SEARCH_STEP_RAD).sin_cos();
            let e_hat = side * c + up * s;
            let (speed, d, w) = (v.length(), 0.5 * l.roll_in_s, l.turn_rate_rad_s);
            // The module docs' manoeuvre: straight for d, then the turn.
            let state = |t: f64| {
                if t <= d {
                    return (p + v_hat * (speed * t), v_hat * speed);
                }
                let (sn, cs) = (w * (t - d)).sin_cos();
                let at = p + v_hat * (speed * d) + (v_hat * sn + e_hat * (1.0 - cs)) * (speed / w);
                (at, (v_hat * cs + e_hat * sn) * speed)
            };
            let gap = |t: f64| (state(t).0 - (p_o + v_o * t)).length();
            let (mut running, mut t) = (f64::INFINITY, 0.0);
            for k in 1..=36 {
                let t_k = d + k as f64 * SEARCH_STEP_RAD / w;
                while t < t_k {
                    running = running.min(gap(t));
                    t += SAMPLE_S;
                }
                let (p_k, v_k) = state(t_k);
                let after = cpa_m(p_k, v_k, p_o + v_o * t_k, v_o);
                best = best.max(running.min(gap(t_k)).min(after));
            }
        }
        best
    }

    /// Head-on, crossing and overtaking intruders at several ranges,
    /// angles, heights and speeds, two turn rates, with and without a
    /// roll-in delay: the
    /// stopped, reordered search gives the brute force's miss bit for bit.
    #[test]
    fn stopped_search_equals_the_brute_force_bit_for_bit() {
        let (p, v) = (DVec3::new(10.0, -20.0, -300.0), DVec3::new(39.0, 3.0, -2.0));
        let mut n = 0;
        for (rate, roll_in) in [(0.9, 0.0), (0.9, 0.6), (0.3, 0.6)] {
            let mut l = limits(rate);
            l.roll_in_s = roll_in;
            for range in [150.0, 400.0, 700.0] {
                for bearing_deg in (0..360).step_by(45) {
                    for dz in [-60.0, 0.0, 35.0] {
                        for speed in [0.0, 25.0, 80.0, 160.0] {
                            let b = f64::from(bearing_deg).to_radians();
                            let p_o = p + DVec3::new(b.cos(), b.sin(), 0.0) * range + DVec3::Z * dz;
                            // Aimed at where the UAV will be in range / 120 s.
                            let aim = p + v * (range / 120.0) - p_o;
                            let v_o = aim.normalize_or_zero() * speed;
                            let want = brute_force_best_miss_m(&l, p, v, p_o, v_o);
                            let got = best_miss_m(&l, p, v, p_o, v_o);
                            assert_eq!(got.to_bits(), want.to_bits(), "{got} vs {want}");
                            n += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(n, 864);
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
