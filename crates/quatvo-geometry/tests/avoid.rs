//! Property tests of `avoid`, the decision against several intruders
//! (proptest, 1,000 cases each). Oracles: parry3d-f64 ray casts per
//! intruder (membership and time of impact), and a brute-force α sweep at
//! 0.01° over the planes; never the crate's own solver.

use glam::DVec3;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::Ball;
use proptest::prelude::*;
use quatvo_geometry::{
    AvoidConfig, AvoidOutcome, AvoidancePlane, Intruder, Ownship, PAPER_PLANES_RAD, PlaneSource,
    avoid,
};

fn unit() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-2)
        .prop_map(|(x, y, z)| DVec3::new(x, y, z).normalize())
}

/// An intruder 1.2–30 protected radii away, at up to 60 m/s.
fn intruder() -> impl Strategy<Value = Intruder> {
    (unit(), 1.2..30.0f64, unit(), 0.0..60.0f64, 30.0..150.0f64).prop_map(|(d, k, u, s, r)| {
        Intruder {
            p_n: d * (k * r),
            v_n: u * s,
            protected_radius_m: r,
            volume: None,
        }
    })
}

/// The UAV at the origin at 20–80 m/s, one intruder on a collision course
/// (its sphere on the relative velocity's line, 5–60 s ahead) and 0–11
/// others anywhere.
fn scene() -> impl Strategy<Value = (DVec3, Vec<Intruder>)> {
    let threat = (
        unit(),
        0.0..60.0f64,
        5.0..60.0f64,
        unit(),
        0.0..0.9f64,
        30.0..150.0f64,
    );
    (
        unit(),
        20.0..80.0f64,
        threat,
        prop::collection::vec(intruder(), 0..11),
    )
        .prop_filter_map(
            "the threat must not start in conflict",
            |(u, s, (vu, vs, t, off, f, r), mut others)| {
                let v = u * s;
                let v_obs = vu * vs;
                let p = (v - v_obs) * t + off * (f * r);
                (p.length() > 1.2 * r).then(|| {
                    others.insert(
                        0,
                        Intruder {
                            p_n: p,
                            v_n: v_obs,
                            protected_radius_m: r,
                            volume: None,
                        },
                    );
                    (v, others)
                })
            },
        )
}

/// Time of impact with one intruder's sphere at velocity `v` (parry3d).
fn toi(i: &Intruder, v: DVec3) -> Option<f64> {
    let ray = Ray::new(-i.p_n, v - i.v_n);
    Ball::new(i.protected_radius_m).cast_ray(&Pose::IDENTITY, &ray, f64::MAX, true)
}

/// Whether `v` enters a sphere 1e-9 smaller than some intruder's (tangency
/// counts as outside).
fn enters_any(intruders: &[Intruder], v: DVec3) -> bool {
    intruders.iter().any(|i| {
        let ray = Ray::new(-i.p_n, v - i.v_n);
        Ball::new(i.protected_radius_m * (1.0 - 1e-9))
            .cast_ray(&Pose::IDENTITY, &ray, f64::MAX, true)
            .is_some()
    })
}

fn first_conflict(intruders: &[Intruder], v: DVec3) -> f64 {
    intruders
        .iter()
        .filter_map(|i| toi(i, v))
        .fold(f64::INFINITY, f64::min)
}

const STEP: f64 = 0.01 * core::f64::consts::PI / 180.0;

/// The smallest first free |α| over the paper's planes, both sides of each:
/// a 0.01° sweep for each side's first free step, refined by bisection
/// (50 halvings) between it and the blocked step before it; every test is
/// a parry3d ray cast ([`enters_any`]).
fn first_free_by_sweep(own: &Ownship, intruders: &[Intruder], alpha_max: f64) -> f64 {
    let speed = own.v_n.length();
    let mut best = f64::INFINITY;
    for d in PAPER_PLANES_RAD {
        let plane = AvoidancePlane::new(&own.frame, d);
        for dir in [1.0, -1.0] {
            let free = |x: f64| !enters_any(intruders, plane.velocity(dir * x, speed));
            let mut k = 0.0;
            while k * STEP <= alpha_max && k * STEP < best {
                if free(k * STEP) {
                    let (mut lo, mut hi) = (((k - 1.0) * STEP).max(0.0), k * STEP);
                    for _ in 0..50 {
                        if k == 0.0 {
                            break;
                        }
                        let m = 0.5 * (lo + hi);
                        if free(m) { hi = m } else { lo = m }
                    }
                    best = best.min(hi);
                    break;
                }
                k += 1.0;
            }
        }
    }
    best
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    /// A free or clear answer lies outside every intruder's VO; a
    /// configured-plane answer has, within 10⁻⁷ rad, the smallest first
    /// free |α| of a 0.01° sweep refined by bisection, over every
    /// half-plane (so no half-plane the search skipped could beat it).
    #[test]
    fn the_answer_is_outside_every_vo_and_minimal((v, intruders) in scene(), alpha_max in 0.3..3.0f64) {
        let own = Ownship::new(DVec3::ZERO, v).unwrap();
        let cfg = AvoidConfig { planes_rad: &PAPER_PLANES_RAD, alpha_max_rad: alpha_max, refine: true, floor: None };
        let a = avoid(&own, &intruders, &cfg).unwrap();
        prop_assert!(a.velocity_n.is_finite() && a.alpha_rad.abs() <= alpha_max);
        prop_assert!((a.velocity_n.length() - v.length()).abs() < 1e-9 * v.length());
        match a.outcome {
            AvoidOutcome::Clear => prop_assert!(!enters_any(&intruders, v)),
            AvoidOutcome::Free { source } => {
                prop_assert!(!enters_any(&intruders, a.velocity_n), "{a:?}");
                if source == PlaneSource::Configured {
                    let best = first_free_by_sweep(&own, &intruders, alpha_max);
                    prop_assert!(a.alpha_rad.abs() <= best + 1e-7, "{} > sweep {best}", a.alpha_rad.abs());
                }
            }
            AvoidOutcome::LeastBad { .. } => {}
        }
    }

    /// The order of the intruders does not change the result, bit for bit.
    #[test]
    fn the_order_of_the_intruders_does_not_matter((v, intruders) in scene(), seed in 0u64..1000) {
        let own = Ownship::new(DVec3::ZERO, v).unwrap();
        let cfg = AvoidConfig::default();
        let a = avoid(&own, &intruders, &cfg).unwrap();
        let mut shuffled = intruders.clone();
        let n = shuffled.len();
        for i in 0..n {
            let j = ((seed.wrapping_mul(6364136223846793005).wrapping_add(i as u64 * 1442695040888963407)) >> 33) as usize % n;
            shuffled.swap(i, j);
        }
        shuffled.reverse();
        prop_assert_eq!(a, avoid(&own, &shuffled, &cfg).unwrap());
    }

    /// Surrounded (a large intruder ahead blocks every α within α_max): the
    /// least-bad answer's time to the first conflict is at least the best
    /// of a brute-force 0.01° sweep over the planes, times from parry3d.
    #[test]
    fn the_least_bad_choice_beats_a_brute_force_sweep(
        (v, mut intruders) in scene(), k in 1.3..2.5f64, r in 80.0..150.0f64, alpha_max in 0.05..0.25f64,
    ) {
        intruders.truncate(3);
        intruders.push(Intruder { p_n: v.normalize() * (k * r), v_n: DVec3::ZERO, protected_radius_m: r , volume: None});
        let own = Ownship::new(DVec3::ZERO, v).unwrap();
        let cfg = AvoidConfig { planes_rad: &PAPER_PLANES_RAD, alpha_max_rad: alpha_max, refine: true, floor: None };
        let a = avoid(&own, &intruders, &cfg).unwrap();
        let AvoidOutcome::LeastBad { time_to_conflict_s } = a.outcome else {
            return Err(TestCaseError::fail(format!("expected least-bad, got {a:?}")));
        };
        let ours = first_conflict(&intruders, a.velocity_n);
        prop_assert!((ours - time_to_conflict_s).abs() <= 1e-6 * ours.max(1.0), "{ours} vs {time_to_conflict_s}");
        let mut brute: f64 = 0.0;
        for d in PAPER_PLANES_RAD {
            let plane = AvoidancePlane::new(&own.frame, d);
            let mut x = -alpha_max;
            while x <= alpha_max {
                brute = brute.max(first_conflict(&intruders, plane.velocity(x, v.length())));
                x += STEP;
            }
        }
        prop_assert!(ours >= brute - 1e-6 * brute.max(1.0), "ours {ours} < sweep {brute}");
    }
}

#[test]
fn more_than_64_intruders_is_a_typed_error() {
    let own = Ownship::new(DVec3::ZERO, DVec3::new(40.0, 0.0, 0.0)).unwrap();
    let far = Intruder {
        p_n: DVec3::new(5000.0, 0.0, 0.0),
        v_n: DVec3::ZERO,
        protected_radius_m: 100.0,
        volume: None,
    };
    assert!(avoid(&own, &[far; 64], &AvoidConfig::default()).is_ok());
    assert!(matches!(
        avoid(&own, &[far; 65], &AvoidConfig::default()),
        Err(quatvo_geometry::GeometryError::TooManyIntruders { given: 65, max: 64 })
    ));
}

#[test]
fn non_finite_input_is_a_typed_error_not_nan() {
    let mut own = Ownship::new(DVec3::ZERO, DVec3::new(40.0, 0.0, 0.0)).unwrap();
    let ok = Intruder {
        p_n: DVec3::new(500.0, 0.0, 0.0),
        v_n: DVec3::ZERO,
        protected_radius_m: 100.0,
        volume: None,
    };
    let bad = Intruder {
        v_n: DVec3::new(f64::NAN, 0.0, 0.0),
        ..ok
    };
    let cfg = AvoidConfig::default();
    assert!(avoid(&own, &[ok, bad], &cfg).is_err());
    let nan_plane = AvoidConfig {
        planes_rad: &[f64::NAN],
        ..AvoidConfig::default()
    };
    assert!(avoid(&own, &[ok], &nan_plane).is_err());
    own.frame.y = DVec3::splat(f64::NAN);
    assert!(avoid(&own, &[ok], &cfg).is_err());
    own = Ownship {
        p_n: DVec3::splat(f64::INFINITY),
        ..own
    };
    assert!(avoid(&own, &[], &cfg).is_err());
}
