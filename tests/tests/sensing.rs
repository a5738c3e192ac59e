//! Sensing in the closed loop: exact sensing is the truth (bit for bit),
//! noise is reproducible by seed, the metrics use the true states whatever
//! the guidance saw, and a short detection range delays the avoidance until
//! the intruder is within it.

use crate::common::load_raw;
use quatvo_io::LoadScenario as _;
use quatvo_io::scenario::{FilterKey, SensingSection};
use quatvo_sim::{RunResult, SimConfig, run};

fn crossing(sensing: Option<SensingSection>) -> SimConfig {
    let mut raw = load_raw("examples/crossing.toml");
    raw.time.duration_s = 40.0;
    raw.sensing = sensing;
    SimConfig::from_file(&raw, "crossing", None).unwrap()
}

fn noisy(seed: u64) -> SensingSection {
    SensingSection {
        position_sigma_m: 10.0,
        velocity_sigma_m_s: 2.0,
        range_m: Some(3000.0),
        period_s: Some(0.5),
        latency_s: 0.2,
        seed,
        filter: FilterKey::Kalman,
        filter_accel_sigma_m_s2: 2.0,
        buffer_sigmas: 3.0,
    }
}

/// A sensor without noise or latency, updated every guidance period,
/// reporting its latest measurement, hands the guidance the true states:
/// the run is the run without a sensor, bit for bit.
#[test]
fn regress_exact_sensing_is_the_truth() {
    let exact = SensingSection {
        position_sigma_m: 0.0,
        velocity_sigma_m_s: 0.0,
        range_m: None,
        period_s: None,
        latency_s: 0.0,
        seed: 9,
        filter: FilterKey::Latest,
        filter_accel_sigma_m_s2: 2.0,
        buffer_sigmas: 3.0,
    };
    let truth = run(&crossing(None)).unwrap();
    let sensed = run(&crossing(Some(exact))).unwrap();
    assert_eq!(truth.records, sensed.records);
}

/// The summary's separation is over the true states: recomputed here from
/// the recorded true positions and the obstacle's true motion, it is the
/// same, although the guidance flew on noisy tracks.
#[test]
fn metrics_use_the_true_states_and_noise_repeats_by_seed() {
    let cfg = crossing(Some(noisy(3)));
    let a = run(&cfg).unwrap();
    let b = run(&crossing(Some(noisy(3)))).unwrap();
    let c = run(&crossing(Some(noisy(4)))).unwrap();
    assert_eq!(a.records, b.records);
    assert_ne!(a.records, c.records);
    let o = &cfg.obstacles()[0];
    let recomputed = a
        .records
        .iter()
        .map(|r| (r.p_n - o.at(r.t_s).p_n).length())
        .fold(f64::INFINITY, f64::min);
    let reported = a.summary.min_separation_m.unwrap();
    // The summary sees every plant step, the records every 0.05 s: the
    // summary's minimum is at most the sampled one, and within the
    // distance closed in one record interval (80 m/s × 0.05 s).
    assert!(reported <= recomputed + 1e-9, "{reported} vs {recomputed}");
    assert!(recomputed - reported < 4.0, "{reported} vs {recomputed}");
}

/// With a 600 m detection range, the avoidance starts only once the
/// intruder is within 600 m (at the first guidance step after the first
/// measurement inside it), where the sensor-less run starts at once.
#[test]
fn avoidance_starts_only_inside_the_detection_range() {
    let short = SensingSection {
        range_m: Some(600.0),
        ..noisy(3)
    };
    let first_avoiding = |r: &RunResult| {
        r.guidance
            .iter()
            .find(|g| g.avoiding)
            .map(|g| (g.t_s, g.distance_m))
    };
    let truth = run(&crossing(None)).unwrap();
    let sensed = run(&crossing(Some(short))).unwrap();
    let (t0, _) = first_avoiding(&truth).unwrap();
    let (t1, d1) = first_avoiding(&sensed).unwrap();
    assert!(t0 < 1.0, "the sensor-less run avoids at once: {t0}");
    let d1 = d1.unwrap();
    // Within range, up to the position noise (3σ of 10 m per axis).
    assert!(d1 <= 600.0 + 60.0, "entered at {d1} m (t = {t1} s)");
    assert!(t1 > 5.0, "t = {t1} s");
}
