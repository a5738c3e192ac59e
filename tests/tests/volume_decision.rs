//! `avoid` with protected cylinders, against a brute-force search with
//! parry3d: one to three intruders, each keeping a sphere and a vertical
//! cylinder (1,000 seeded cases). The chosen velocity meets neither shape
//! of any intruder, shrunk by 10⁻⁵, by parry3d (its ray cast for the
//! sphere, its intersection test of the relative path for the cylinder),
//! and along every configured plane no sampled α of smaller |α| is free by
//! the same queries (away from grazing paths and the tie rule's 10⁻⁹ rad). When the configured planes
//! have no free α, no sample of theirs is free. The same with a floor in
//! the decision, judged by sampling the straight path (1,000 cases).

use crate::common::{parry_path_meets_cylinder, to_parry};
use glam::DVec3;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::Ball;
use proptest::prelude::*;
use quatvo_geometry::{
    AvoidConfig, AvoidOutcome, Avoidance, AvoidancePlane, Floor, Intruder, Ownship,
    PAPER_PLANES_RAD, PlaneSource, ProtectedCylinder, SFrame, TIE_RAD, VolumeVo, avoid,
};

/// Whether the UAV at the origin, moving at `w` relative to an intruder
/// at `p`, meets the cylinder scaled by `k`, or the sphere scaled by `k`.
fn meets(i: &Intruder, w: DVec3, k: f64) -> bool {
    let c = i.volume.unwrap();
    let ray = Ray::new(to_parry(-i.p_n), to_parry(w));
    let ball = Ball::new(i.protected_radius_m * k);
    parry_path_meets_cylinder(c.radius_m * k, c.half_height_m * k, i.p_n, w)
        || ball
            .cast_ray(&Pose::IDENTITY, &ray, f64::MAX, true)
            .is_some()
}

/// `Some(free)` for velocity `v` against every intruder by parry3d;
/// `None` when a shape grown or shrunk by 10⁻⁷ would decide otherwise.
fn parry_free(intruders: &[Intruder], v: DVec3) -> Option<bool> {
    let mut free = true;
    for i in intruders {
        let w = v - i.v_n;
        let (grown, shrunk) = (meets(i, w, 1.0 + 1e-7), meets(i, w, 1.0 - 1e-7));
        if grown != shrunk {
            return None;
        }
        free &= !grown;
    }
    Some(free)
}

/// One intruder from the drawn numbers: a sphere and a cylinder, flying
/// `v_obs`. When `x[9] > −0.6` (four cases in five) the UAV's relative
/// path at `v_uav` would pass through the point of the cylinder given by
/// x[3..6] (fractions of R, R and H) after x[6] s; otherwise the
/// intruder lies x[6]/10 bounding radii away along x[3..6]. Either way it
/// starts at least 5 % outside both of its shapes.
fn intruder(x: &[f64; 10], v_uav: DVec3) -> Intruder {
    let cyl = ProtectedCylinder::new(x[0], x[1]);
    let sphere = x[2];
    let v_obs = DVec3::new(x[7], x[8], 0.1 * x[7]);
    let reach = cyl.bounding_radius_m().max(sphere) * 1.05;
    let q = DVec3::new(x[3] * x[0], x[4] * x[0], x[5] * x[1]);
    let w = v_uav - v_obs;
    let p = if x[9] > -0.6 {
        // Later along the same path until outside: d = T·w − q.
        let mut t = x[6];
        while (w * t - q).length() < reach {
            t += 1.0;
        }
        w * t - q
    } else {
        q.try_normalize().unwrap_or(DVec3::X) * reach * (1.0 + 0.1 * x[6])
    };
    Intruder {
        volume: Some(cyl),
        ..Intruder::sphere(p, v_obs, sphere)
    }
}

fn intruder_numbers() -> impl Strategy<Value = [f64; 10]> {
    (
        (20.0f64..400.0, 5.0f64..120.0, 5.0f64..200.0),
        prop::array::uniform3(-0.7f64..0.7),
        3.0f64..60.0,
        (-60.0f64..60.0, -60.0f64..60.0),
        -1.0f64..1.0,
    )
        .prop_map(|((r, h, s), q, t, (vx, vy), aim)| [r, h, s, q[0], q[1], q[2], t, vx, vy, aim])
}

/// Samples per half of each plane's candidate circle.
const SAMPLES: usize = 240;

/// The first sampled turn of |α| below `bound` in a configured plane
/// (SAMPLES per half-plane, at the UAV's speed) that `free` calls free,
/// as (δ, α); `None` if there is none.
fn smaller_free_turn(
    v_uav: DVec3,
    bound: f64,
    free: impl Fn(DVec3) -> Option<bool>,
) -> Option<(f64, f64)> {
    let frame = SFrame::from_velocity(v_uav).unwrap();
    let speed = v_uav.length();
    for delta in PAPER_PLANES_RAD {
        let plane = AvoidancePlane::new(&frame, delta);
        for k in 0..SAMPLES {
            let mag = bound * (k as f64 + 0.5) / SAMPLES as f64;
            for alpha in [mag, -mag] {
                if free(plane.velocity(alpha, speed)) == Some(true) {
                    return Some((delta, alpha));
                }
            }
        }
    }
    None
}

/// The velocity of heading `heading` and climb angle `climb` (rad, up)
/// at `speed` (m/s), NED.
fn velocity_n(heading: f64, climb: f64, speed: f64) -> DVec3 {
    DVec3::new(
        heading.cos() * climb.cos(),
        heading.sin() * climb.cos(),
        -climb.sin(),
    ) * speed
}

/// The |α| below which no sampled turn may be free, for the choice `a`
/// (`inside`: it meets a shape shrunk by 10⁻⁵, which a clear or free
/// choice must not); `None` for a clear choice, which has nothing below.
fn search_bound(a: &Avoidance, inside: bool, alpha_max: f64) -> Result<Option<f64>, TestCaseError> {
    match a.outcome {
        AvoidOutcome::Clear => {
            prop_assert!(!inside, "kept a blocked velocity");
            Ok(None)
        }
        AvoidOutcome::Free { source } => {
            prop_assert!(!inside, "chose a blocked velocity ({:?})", source);
            Ok(Some(match source {
                PlaneSource::Configured => a.alpha_rad.abs() - TIE_RAD - 1e-9,
                _ => alpha_max,
            }))
        }
        AvoidOutcome::LeastBad { .. } => Ok(Some(alpha_max)),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn the_cylinder_decision_is_the_smallest_free_turn_of_a_parry3d_brute_force_search(
        drawn in prop::collection::vec(intruder_numbers(), 1..=3),
        heading in -std::f64::consts::PI..std::f64::consts::PI,
        climb in -0.3f64..0.3,
        speed in 15.0f64..60.0,
    ) {
        let v_uav = velocity_n(heading, climb, speed);
        let intruders: Vec<Intruder> = drawn.iter().map(|x| intruder(x, v_uav)).collect();
        let own = Ownship::new(DVec3::ZERO, v_uav).unwrap();
        let cfg = AvoidConfig::default();
        let Ok(a) = avoid(&own, &intruders, &cfg) else {
            // Only a UAV inside a shape is refused; the draw keeps it out.
            return Err(TestCaseError::fail("avoid refused a UAV outside every shape"));
        };
        // The chosen velocity lies on a VO's boundary by design, where
        // parry3d's own tolerance decides: it must miss every shape shrunk
        // by 10⁻⁵ (relative).
        let inside = intruders.iter().any(|i| meets(i, a.velocity_n - i.v_n, 1.0 - 1e-5));
        let Some(bound) = search_bound(&a, inside, cfg.alpha_max_rad)? else {
            return Ok(());
        };
        let found = smaller_free_turn(v_uav, bound, |v| parry_free(&intruders, v));
        prop_assert!(found.is_none(), "(δ, α) {:?} is free but {:?} was chosen", found, a);
    }
}

/// `Some(free)` for velocity `v` against intruders that keep a
/// well-clear-like volume (τ_mod > 0): the volume by [`VolumeVo`]'s
/// membership, itself DAIDALUS's `WCV_TAUMOD` sampled in time
/// (`protected_volume.rs`), the sphere by parry3d; `None` when a volume
/// or sphere 10⁻⁷ larger or smaller would decide otherwise.
fn well_clear_free(intruders: &[Intruder], v: DVec3) -> Option<bool> {
    let mut free = true;
    for i in intruders {
        let c = i.volume.unwrap();
        let held = |k: f64| {
            let scaled = ProtectedCylinder {
                radius_m: c.radius_m * k,
                half_height_m: c.half_height_m * k,
                tau_mod_s: c.tau_mod_s * k,
            };
            let vo = VolumeVo::new(DVec3::ZERO, i.p_n, i.v_n, scaled).unwrap();
            let ray = Ray::new(to_parry(-i.p_n), to_parry(v - i.v_n));
            let ball = Ball::new(i.protected_radius_m * k);
            vo.first_violation_s(v).is_some()
                || ball
                    .cast_ray(&Pose::IDENTITY, &ray, f64::MAX, true)
                    .is_some()
        };
        let (grown, shrunk) = (held(1.0 + 1e-7), held(1.0 - 1e-7));
        if grown != shrunk {
            return None;
        }
        free &= !grown;
    }
    Some(free)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// As above, for one or two intruders that keep a sphere and a
    /// well-clear-like cylinder with a τ_mod term (R 300–1,500 m, H
    /// 50–200 m, TTHR 5–40 s): the pruning of [`crate`]'s decision (which
    /// shows a half-plane beaten with the cylinder's VO without τ_mod, a
    /// convex cone inside the whole VO) must never skip a smaller free
    /// turn of a brute-force search.
    #[test]
    fn the_well_clear_decision_is_the_smallest_free_turn_of_a_brute_force_search(
        drawn in prop::collection::vec(intruder_numbers(), 1..=2),
        sizes in prop::collection::vec((300.0f64..1500.0, 50.0f64..200.0, 5.0f64..40.0), 2),
        heading in -std::f64::consts::PI..std::f64::consts::PI,
        speed in 15.0f64..60.0,
    ) {
        let v_uav = DVec3::new(heading.cos(), heading.sin(), 0.0) * speed;
        let intruders: Vec<Intruder> = drawn
            .iter()
            .zip(&sizes)
            .map(|(x, &(r, h, tau))| {
                let mut x = *x;
                (x[0], x[1], x[6]) = (r, h, 10.0 + x[6]);
                let i = intruder(&x, v_uav);
                let volume = ProtectedCylinder { tau_mod_s: tau, ..i.volume.unwrap() };
                Intruder { volume: Some(volume), ..i }
            })
            .collect();
        let own = Ownship::new(DVec3::ZERO, v_uav).unwrap();
        let cfg = AvoidConfig::default();
        let a = avoid(&own, &intruders, &cfg)
            .map_err(|e| TestCaseError::fail(format!("avoid refused: {e}")))?;
        let chosen = well_clear_free(&intruders, a.velocity_n);
        let bound = match a.outcome {
            AvoidOutcome::Clear => return Ok(()),
            AvoidOutcome::Free { source } => {
                prop_assert_ne!(chosen, Some(false), "chose a blocked velocity: {:?}", a);
                match source {
                    PlaneSource::Configured => a.alpha_rad.abs() - TIE_RAD - 1e-9,
                    _ => cfg.alpha_max_rad,
                }
            }
            AvoidOutcome::LeastBad { .. } => cfg.alpha_max_rad,
        };
        let found = smaller_free_turn(v_uav, bound, |v| well_clear_free(&intruders, v));
        prop_assert!(found.is_none(), "(δ, α) {:?} is free but {:?} was chosen", found, a);
    }
}

/// Whether the straight path of a UAV at the origin at velocity `v` goes
/// lower within `horizon_s` than a floor at NED z `floor_z` (or, below
/// that floor, lower than it starts), on 1,000 samples of the path: the
/// floor's definition (docs/deviations.md D58), independent of the
/// half-space it is derived into.
fn path_sinks_past(floor_z: f64, horizon_s: f64, v: DVec3) -> bool {
    let deepest = floor_z.max(0.0);
    (1..=1000).any(|k| v.z * horizon_s * f64::from(k) / 1000.0 > deepest)
}

/// [`parry_free`] with a floor too: `None` when a floor 10⁻⁷ of its
/// horizon nearer or farther would decide otherwise.
fn floor_free(intruders: &[Intruder], floor: Floor, v: DVec3) -> Option<bool> {
    let held = |k: f64| path_sinks_past(floor.z_n_m, floor.horizon_s * k, v);
    if held(1.0 + 1e-7) != held(1.0 - 1e-7) {
        return None;
    }
    parry_free(intruders, v).map(|free| free && !held(1.0))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// As the first, with a floor in the decision (D58): 30 m above the
    /// UAV to 300 m below it, with a horizon of 5–40 s, for a UAV that
    /// descends at up to 30° or climbs at up to 15°. The floor's
    /// half-space joins the walk and the pruning; the brute force judges
    /// it by sampling the straight path.
    #[test]
    fn the_decision_with_a_floor_is_the_smallest_free_turn_of_a_brute_force_search_of_the_path(
        drawn in prop::collection::vec(intruder_numbers(), 1..=2),
        (gap, horizon) in (-30.0f64..300.0, 5.0f64..40.0),
        heading in -std::f64::consts::PI..std::f64::consts::PI,
        climb in -0.52f64..0.26,
        speed in 15.0f64..60.0,
    ) {
        let v_uav = velocity_n(heading, climb, speed);
        let intruders: Vec<Intruder> = drawn.iter().map(|x| intruder(x, v_uav)).collect();
        let own = Ownship::new(DVec3::ZERO, v_uav).unwrap();
        let floor = Floor { z_n_m: gap, horizon_s: horizon };
        let cfg = AvoidConfig { floor: Some(floor), ..AvoidConfig::default() };
        let a = avoid(&own, &intruders, &cfg)
            .map_err(|e| TestCaseError::fail(format!("avoid refused: {e}")))?;
        let inside = intruders.iter().any(|i| meets(i, a.velocity_n - i.v_n, 1.0 - 1e-5))
            || path_sinks_past(floor.z_n_m, floor.horizon_s * (1.0 - 1e-5), a.velocity_n);
        let Some(bound) = search_bound(&a, inside, cfg.alpha_max_rad)? else {
            return Ok(());
        };
        if matches!(a.outcome, AvoidOutcome::LeastBad { .. }) {
            // The floor is hard: the least bad keeps it if any sample does.
            let keeps = |v: DVec3| Some(!path_sinks_past(floor.z_n_m, floor.horizon_s, v));
            let kept = smaller_free_turn(v_uav, cfg.alpha_max_rad, keeps);
            let sinks = path_sinks_past(floor.z_n_m, floor.horizon_s * (1.0 - 1e-5), a.velocity_n);
            prop_assert!(kept.is_none() || !sinks, "least bad {:?} sinks, {:?} keeps the floor", a, kept);
        }
        let found = smaller_free_turn(v_uav, bound, |v| floor_free(&intruders, floor, v));
        prop_assert!(found.is_none(), "(δ, α) {:?} is free but {:?} was chosen", found, a);
    }
}

/// The tie rule, against symmetry and parry3d: a head-on encounter in the
/// UAV's level plane is mirror-symmetric across both its horizontal and
/// its vertical plane, so the four half-planes of δ = ±45° (each other's
/// mirror images) share one value. The rule (the smallest |α|, ties to
/// the earliest plane and in it to +α) must then pick the first listed
/// plane's +α side, whichever is listed first; which half-planes tie is
/// decided by parry3d (free just past the chosen |α|).
#[test]
fn a_mirror_symmetric_tie_goes_to_the_first_plane_and_positive_alpha_by_symmetry_and_parry3d() {
    let v_uav = DVec3::new(40.0, 0.0, 0.0);
    let intruder = Intruder {
        volume: Some(ProtectedCylinder::new(152.4, 30.48)),
        ..Intruder::sphere(
            DVec3::new(700.0, 0.0, 0.0),
            DVec3::new(-30.0, 0.0, 0.0),
            100.0,
        )
    };
    let own = Ownship::new(DVec3::ZERO, v_uav).unwrap();
    let frame = SFrame::from_velocity(v_uav).unwrap();
    let quarter = std::f64::consts::FRAC_PI_4;
    for planes in [[quarter, -quarter], [-quarter, quarter]] {
        let cfg = AvoidConfig {
            planes_rad: &planes,
            ..AvoidConfig::default()
        };
        let a = avoid(&own, &[intruder], &cfg).unwrap();
        assert!(matches!(a.outcome, AvoidOutcome::Free { .. }), "{a:?}");
        let m = a.alpha_rad.abs() + 1e-7;
        // Every half-plane free just past |α| ties with the choice (none
        // is free below it: the brute-force test above).
        let mut tied = Vec::new();
        for &d in &planes {
            let plane = AvoidancePlane::new(&frame, d);
            for sign in [1.0, -1.0] {
                let v = plane.velocity(sign * m, 40.0);
                if parry_free(&[intruder], v) == Some(true) {
                    tied.push((d, sign));
                }
            }
        }
        assert_eq!(tied.len(), 4, "the mirror images must tie: {tied:?}");
        assert_eq!(
            (a.delta_rad, a.alpha_rad.signum()),
            tied[0],
            "{planes:?}: {a:?}"
        );
    }
}
