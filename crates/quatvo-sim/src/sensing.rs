//! Sensing: what each UAV's guidance sees of the traffic. A sensor
//! measures every intruder within range every `period` with Gaussian noise
//! on position and velocity, delivers the measurement `latency` later, and
//! keeps one track per intruder: the latest measurement, or a
//! constant-velocity Kalman filter of them. At a guidance step the track is
//! extrapolated to the current time at constant velocity. The metrics never
//! see tracks, only the true states.
//!
//! Conventions: n-frame (NED), m, m/s, s. Each UAV's sensor has its own
//! random stream (seed, UAV index), so a run is reproducible bit for bit.

use glam::DVec3;
use quatvo_guidance::ObstacleState;
use quatvo_math::require::{Violation, bounded, in_range, non_negative, positive};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::collections::VecDeque;

/// How measurements become a track (in summary.json: `"filter":
/// "latest"`, or `"filter": "kalman"` with `accel_sigma_m_s2`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case", tag = "filter")]
pub enum TrackFilter {
    /// The latest measurement as it is.
    Latest,
    /// A constant-velocity Kalman filter per axis, its process noise a
    /// white acceleration of 1σ `accel_sigma_m_s2`.
    Kalman {
        /// 1σ of the intruder's unmodelled acceleration, m/s².
        accel_sigma_m_s2: f64,
    },
}

/// The sensing of every UAV, as given (and as summary.json's `sensing`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SensingSpec {
    /// 1σ per axis of the position noise, m.
    pub position_sigma_m: f64,
    /// 1σ per axis of the velocity noise, m/s.
    pub velocity_sigma_m_s: f64,
    /// Detection range, m (`None`: unlimited).
    pub range_m: Option<f64>,
    /// Track update period, s.
    pub period_s: f64,
    /// Delay from measurement to the guidance, s.
    pub latency_s: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// The track filter.
    #[serde(flatten)]
    pub filter: TrackFilter,
    /// The protected volume grows, against each track, by this many
    /// standard deviations of the track's position error (its largest
    /// axis, extrapolated to the guidance's time); 0: no buffer.
    pub buffer_sigmas: f64,
}

/// The longest latency, s.
pub const MAX_LATENCY_S: f64 = 60.0;

impl SensingSpec {
    /// Checks each value: `(key, violation)` for the first bad one, the
    /// parameter named by its scenario key (`sensing.latency_s`).
    pub fn validate(&self) -> Result<(), (&'static str, Violation)> {
        let at = |name: &'static str, r: Result<f64, Violation>| r.map_err(|v| (name, v));
        at(
            "sensing.position_sigma_m",
            non_negative(self.position_sigma_m),
        )?;
        at(
            "sensing.position_sigma_m",
            bounded(&[self.position_sigma_m], 1e5).map(|_| 0.0),
        )?;
        at(
            "sensing.velocity_sigma_m_s",
            non_negative(self.velocity_sigma_m_s),
        )?;
        at(
            "sensing.velocity_sigma_m_s",
            bounded(&[self.velocity_sigma_m_s], 1e3).map(|_| 0.0),
        )?;
        if let Some(r) = self.range_m {
            at("sensing.range_m", positive(r))?;
        }
        at("sensing.period_s", positive(self.period_s))?;
        at("sensing.latency_s", non_negative(self.latency_s))?;
        at(
            "sensing.latency_s",
            bounded(&[self.latency_s], MAX_LATENCY_S).map(|_| 0.0),
        )?;
        at(
            "sensing.buffer_sigmas",
            in_range(self.buffer_sigmas, 0.0, 10.0),
        )?;
        if let TrackFilter::Kalman { accel_sigma_m_s2 } = self.filter {
            at(
                "sensing.filter_accel_sigma_m_s2",
                positive(accel_sigma_m_s2),
            )?;
            at(
                "sensing.filter_accel_sigma_m_s2",
                bounded(&[accel_sigma_m_s2], 1e3).map(|_| 0.0),
            )?;
        }
        Ok(())
    }
}

/// One measurement of one intruder.
#[derive(Clone, Copy, Debug)]
struct Measurement {
    t_s: f64,
    p_n: DVec3,
    v_n: DVec3,
}

/// A constant-velocity estimate, one 2×2 covariance per axis
/// `[P_pp, P_pv, P_vv]`.
#[derive(Clone, Copy, Debug)]
struct Estimate {
    t_s: f64,
    p_n: DVec3,
    v_n: DVec3,
    cov: [[f64; 3]; 3],
}

#[derive(Clone, Debug, Default)]
struct Track {
    pending: VecDeque<Measurement>,
    estimate: Option<Estimate>,
}

/// The sensor of one UAV.
#[derive(Clone, Debug)]
pub struct Sensor {
    spec: SensingSpec,
    rng: ChaCha8Rng,
    tracks: Vec<Track>,
}

/// A track is dropped when no measurement has come for this many periods.
const COAST_PERIODS: f64 = 3.0;

impl Sensor {
    /// The sensor of UAV `stream` for `n` intruders.
    #[must_use]
    pub fn new(spec: SensingSpec, stream: u64, n: usize) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
        rng.set_stream(stream);
        Self {
            spec,
            rng,
            tracks: vec![Track::default(); n],
        }
    }

    /// Measures intruder `i` (true state `truth`) from `own_p_n` at `t_s`,
    /// if it is within range.
    pub fn measure(&mut self, t_s: f64, own_p_n: DVec3, i: usize, truth: &ObstacleState) {
        let in_range = self
            .spec
            .range_m
            .is_none_or(|r| (truth.p_n - own_p_n).length() <= r);
        if !in_range {
            return;
        }
        let mut noise = |sigma: f64| {
            let n: [f64; 3] = core::array::from_fn(|_| self.rng.sample(StandardNormal));
            DVec3::from_array(n) * sigma
        };
        let m = Measurement {
            t_s,
            p_n: truth.p_n + noise(self.spec.position_sigma_m),
            v_n: truth.v_n + noise(self.spec.velocity_sigma_m_s),
        };
        self.tracks[i].pending.push_back(m);
    }

    /// Intruder `i`'s track at `t_s` from the measurements delivered by
    /// then, extrapolated at constant velocity, with the buffer of its
    /// position error ([`SensingSpec::buffer_sigmas`] × the 1σ of the
    /// largest axis, m); `None` if it has none, or none for
    /// `COAST_PERIODS` periods.
    pub fn track(&mut self, t_s: f64, i: usize) -> Option<(DVec3, DVec3, f64)> {
        let spec = self.spec;
        let tr = &mut self.tracks[i];
        while let Some(m) = tr.pending.front().copied() {
            if m.t_s + spec.latency_s > t_s + 1e-9 {
                break;
            }
            tr.pending.pop_front();
            tr.estimate = Some(match (spec.filter, tr.estimate) {
                (TrackFilter::Kalman { accel_sigma_m_s2 }, Some(e)) => {
                    kalman(&e, &m, &spec, accel_sigma_m_s2)
                }
                _ => first_estimate(&m, &spec),
            });
        }
        let e = tr.estimate?;
        let age = t_s - e.t_s;
        if age > spec.latency_s + COAST_PERIODS * spec.period_s + 1e-9 {
            return None;
        }
        Some((e.p_n + e.v_n * age, e.v_n, self.buffer_m(&e, age)))
    }

    /// The 1σ of track `i`'s velocity error on its largest axis, m/s, from
    /// the filter's covariance; 0 for exact sensing or no track.
    #[must_use]
    pub fn velocity_sigma_m_s(&self, i: usize) -> f64 {
        let s = &self.spec;
        if s.position_sigma_m == 0.0 && s.velocity_sigma_m_s == 0.0 {
            return 0.0;
        }
        let Some(e) = self.tracks.get(i).and_then(|t| t.estimate) else {
            return 0.0;
        };
        e.cov
            .iter()
            .map(|c| c[2])
            .fold(0.0, f64::max)
            .max(0.0)
            .sqrt()
    }

    /// The buffer of estimate `e` extrapolated by `age`: `buffer_sigmas`
    /// times the 1σ of the largest axis, P_pp + 2·age·P_pv + age²·P_vv
    /// (no process noise over the extrapolation: the filter's own
    /// covariance, not a bound on manoeuvres). Exact sensing has none.
    fn buffer_m(&self, e: &Estimate, age: f64) -> f64 {
        let s = &self.spec;
        if s.buffer_sigmas == 0.0 || (s.position_sigma_m == 0.0 && s.velocity_sigma_m_s == 0.0) {
            return 0.0;
        }
        let var = e
            .cov
            .iter()
            .map(|[pp, pv, vv]| pp + 2.0 * age * pv + age * age * vv)
            .fold(0.0, f64::max);
        s.buffer_sigmas * var.max(0.0).sqrt()
    }
}

fn first_estimate(m: &Measurement, spec: &SensingSpec) -> Estimate {
    let (rp, rv) = noise_variances(spec);
    Estimate {
        t_s: m.t_s,
        p_n: m.p_n,
        v_n: m.v_n,
        cov: [[rp, 0.0, rv]; 3],
    }
}

/// The measurement variances, floored so that the filter never divides by
/// zero (1 mm and 1 mm/s: exact sensing then gives the measurement back).
fn noise_variances(spec: &SensingSpec) -> (f64, f64) {
    let p = spec.position_sigma_m.max(1e-3);
    let v = spec.velocity_sigma_m_s.max(1e-3);
    (p * p, v * v)
}

/// One predict-and-update step per axis: predict from the estimate's time
/// to the measurement's, then update with the measured position and
/// velocity.
fn kalman(e: &Estimate, m: &Measurement, spec: &SensingSpec, accel_sigma: f64) -> Estimate {
    let dt = m.t_s - e.t_s;
    let q = accel_sigma * accel_sigma;
    let (rp, rv) = noise_variances(spec);
    let (mut p, mut v) = ([0.0; 3], [0.0; 3]);
    let mut cov = [[0.0; 3]; 3];
    for k in 0..3 {
        let [ppp, ppv, pvv] = e.cov[k];
        // Predict: F = [[1, dt], [0, 1]], Q = q [[dt⁴/4, dt³/2], [dt³/2, dt²]].
        let xp = e.p_n[k] + dt * e.v_n[k];
        let xv = e.v_n[k];
        let a = ppp + 2.0 * dt * ppv + dt * dt * pvv + q * dt.powi(4) / 4.0;
        let b = ppv + dt * pvv + q * dt.powi(3) / 2.0;
        let c = pvv + q * dt * dt;
        // Update with z = [p, v], R = diag(rp, rv): K = P S⁻¹, S = P + R.
        let (s11, s12, s22) = (a + rp, b, c + rv);
        let det = s11 * s22 - s12 * s12;
        let (i11, i12, i22) = (s22 / det, -s12 / det, s11 / det);
        let k11 = a * i11 + b * i12;
        let k12 = a * i12 + b * i22;
        let k21 = b * i11 + c * i12;
        let k22 = b * i12 + c * i22;
        let (yp, yv) = (m.p_n[k] - xp, m.v_n[k] - xv);
        p[k] = xp + k11 * yp + k12 * yv;
        v[k] = xv + k21 * yp + k22 * yv;
        // P ← (I − K) P.
        cov[k] = [
            (1.0 - k11) * a - k12 * b,
            (1.0 - k11) * b - k12 * c,
            -k21 * b + (1.0 - k22) * c,
        ];
    }
    Estimate {
        t_s: m.t_s,
        p_n: DVec3::from_array(p),
        v_n: DVec3::from_array(v),
        cov,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(filter: TrackFilter) -> SensingSpec {
        SensingSpec {
            position_sigma_m: 10.0,
            velocity_sigma_m_s: 2.0,
            range_m: Some(3000.0),
            period_s: 0.5,
            latency_s: 0.2,
            seed: 3,
            filter,
            buffer_sigmas: 3.0,
        }
    }

    fn truth(t: f64) -> ObstacleState {
        ObstacleState {
            p_n: DVec3::new(1000.0 - 20.0 * t, 0.0, -100.0),
            v_n: DVec3::new(-20.0, 0.0, 0.0),
            cooperative: false,
            protected_radius_m: None,
            uncertainty_m: 0.0,
            turn_rate_rad_s: 0.0,
            climb_accel_m_s2: 0.0,
        }
    }

    /// The errors of the latest-measurement track over 2,000 updates
    /// have the given 1σ (the sample σ within 5 %: 6,000 draws), and the
    /// constant-velocity Kalman filter's, for a target at constant
    /// velocity, are several times smaller in velocity.
    #[test]
    fn gaussian_noise_has_its_sigma_and_the_kalman_filter_reduces_it() {
        let mut rms = Vec::new();
        for filter in [
            TrackFilter::Latest,
            TrackFilter::Kalman {
                accel_sigma_m_s2: 0.5,
            },
        ] {
            let unlimited = SensingSpec {
                range_m: None,
                ..spec(filter)
            };
            let mut s = Sensor::new(unlimited, 0, 1);
            let (mut ep, mut ev, mut n) = (0.0, 0.0, 0.0);
            for j in 0..2000 {
                let t = j as f64 * 0.5;
                s.measure(t, DVec3::ZERO, 0, &truth(t));
                if j >= 100 {
                    // Right after delivery: the error is the track's own.
                    let (p, v, _) = s.track(t + 0.2, 0).unwrap();
                    let tr = truth(t + 0.2);
                    ep += (p - tr.p_n).length_squared();
                    ev += (v - tr.v_n).length_squared();
                    n += 3.0;
                }
            }
            eprintln!(
                "{filter:?}: rms position {:.3} m, velocity {:.3} m/s",
                (ep / n).sqrt(),
                (ev / n).sqrt()
            );
            rms.push(((ep / n).sqrt(), (ev / n).sqrt()));
        }
        let (latest, kalman) = (rms[0], rms[1]);
        // Latest: position error = position noise + 0.2 s × velocity noise.
        let expected_p = (10.0f64.powi(2) + (0.2 * 2.0f64).powi(2)).sqrt();
        assert!((latest.0 / expected_p - 1.0).abs() < 0.05, "{latest:?}");
        assert!((latest.1 / 2.0 - 1.0).abs() < 0.05, "{latest:?}");
        assert!(kalman.1 < 0.5 * latest.1, "{kalman:?} vs {latest:?}");
        assert!(kalman.0 < latest.0, "{kalman:?} vs {latest:?}");
    }

    #[test]
    fn out_of_range_intruders_are_not_seen_and_stale_tracks_drop() {
        let mut s = Sensor::new(spec(TrackFilter::Latest), 0, 1);
        s.measure(0.0, DVec3::new(-5000.0, 0.0, 0.0), 0, &truth(0.0));
        assert!(s.track(1.0, 0).is_none(), "beyond range");
        s.measure(0.0, DVec3::ZERO, 0, &truth(0.0));
        assert!(s.track(0.1, 0).is_none(), "not yet delivered");
        assert!(s.track(0.2, 0).is_some(), "delivered after the latency");
        assert!(s.track(0.2 + 3.0 * 0.5 + 0.01, 0).is_none(), "stale");
    }

    /// The buffer holds the true position as often as the Gaussian law
    /// says: with the Kalman filter tracking a constant-velocity target
    /// (its model, so its covariance is the error's), a distance error of
    /// at most 3σ of the largest axis has probability at least
    /// P(χ₃ ≤ 3) = 0.971 (equal axes; more when they differ). Over 2,000
    /// updates read half a period after delivery, the share is within
    /// 1.5 points of that or above; with no noise there is no buffer.
    #[test]
    fn the_buffer_holds_the_true_position_at_the_chi_3_rate() {
        let mut s = Sensor::new(
            SensingSpec {
                range_m: None,
                ..spec(TrackFilter::Kalman {
                    accel_sigma_m_s2: 0.5,
                })
            },
            1,
            1,
        );
        let (mut inside, mut n) = (0, 0);
        for j in 0..2100 {
            let t = j as f64 * 0.5;
            s.measure(t, DVec3::ZERO, 0, &truth(t));
            if j >= 100 {
                let at = t + 0.45;
                let (p, _, buffer) = s.track(at, 0).unwrap();
                inside += usize::from((p - truth(at).p_n).length() <= buffer);
                n += 1;
            }
        }
        let share = inside as f64 / n as f64;
        assert!(share >= 0.971 - 0.015, "{share}");
        let mut exact = Sensor::new(
            SensingSpec {
                position_sigma_m: 0.0,
                velocity_sigma_m_s: 0.0,
                ..spec(TrackFilter::Latest)
            },
            0,
            1,
        );
        exact.measure(0.0, DVec3::ZERO, 0, &truth(0.0));
        assert_eq!(exact.track(0.3, 0).unwrap().2, 0.0);
    }
}
