//! The protected cylinder (`[avoidance] protect = "nmac"`): the guidance's
//! cone, that of the cylinder's bounding sphere, holds every relative
//! velocity whose straight line meets the cylinder, by parry3d's ray casts
//! against its `Cylinder` (1,000 seeded cases); and, flown end to end, an
//! intruder passing outside the sphere but inside the NMAC cylinder is
//! avoided with the cylinder protected and is an NMAC without it.

use crate::common::load_raw;
use glam::DVec3;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::Cylinder;
use proptest::prelude::*;
use quatvo_geometry::VoCone;
use quatvo_guidance::ProtectedCylinder;
use quatvo_io::LoadScenario as _;
use quatvo_io::scenario::ProtectKey;
use quatvo_sim::{SimConfig, run};

/// NED to parry's frame, whose cylinder axis is y: (n, e, d) → (n, d, e).
fn to_parry(v: DVec3) -> DVec3 {
    DVec3::new(v.x, v.z, v.y)
}

/// Whether the UAV at the origin, moving at `w` relative to an intruder at
/// `p`, meets the cylinder about it (parry3d; any time ahead).
fn meets(c: &ProtectedCylinder, p: DVec3, w: DVec3) -> bool {
    let shape = Cylinder::new(c.half_height_m, c.radius_m);
    let ray = Ray::new(to_parry(-p), to_parry(w));
    shape
        .cast_ray(&Pose::IDENTITY, &ray, f64::MAX, true)
        .is_some()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// Every relative velocity that meets the cylinder lies in the cone of
    /// its bounding sphere (the guidance's VO). The cylinders range from
    /// the NMAC volume's proportions (152.4 × 30.48 m) to tall ones.
    #[test]
    fn the_bounding_sphere_cone_holds_every_velocity_parry_says_meets_the_cylinder(
        radius in 20.0f64..300.0,
        half_height in 5.0f64..300.0,
        dir in prop::array::uniform3(-1.0f64..1.0),
        range_factor in 1.05f64..30.0,
        v_own in prop::array::uniform3(-80.0f64..80.0),
        v_obs in prop::array::uniform3(-80.0f64..80.0),
        aim in prop::array::uniform3(-1.0f64..1.0),
    ) {
        let c = ProtectedCylinder { radius_m: radius, half_height_m: half_height };
        let r = c.bounding_radius_m();
        let u = DVec3::from_array(dir).try_normalize().unwrap_or(DVec3::X);
        let p = u * r * range_factor;
        let v_obs = DVec3::from_array(v_obs);
        // Half the cases aim the relative velocity at a point of the
        // cylinder, so that both verdicts are common.
        let mut v = DVec3::from_array(v_own);
        if aim[0] > 0.0 {
            let target = p + DVec3::new(aim[1] * radius, aim[2] * radius, aim[0] * half_height);
            v = v_obs + target.normalize() * 60.0;
        }
        let cone = VoCone::new(DVec3::ZERO, p, v_obs, r).unwrap();
        if meets(&c, p, v - v_obs) {
            prop_assert!(cone.contains(v), "p {p}, v {v}, v_obs {v_obs}");
        }
    }
}

/// The cone is tight where it must be: a relative velocity along the
/// horizontal tangent of the cylinder's rim misses it by the bounding
/// sphere's excess alone, which the doc gives: 3.0 m across the axis for the
/// NMAC cylinder (155.42 − 152.4).
#[test]
fn the_nmac_cylinders_bounding_sphere_exceeds_it_by_3_0_m_horizontally_by_hand() {
    let c = ProtectedCylinder {
        radius_m: 152.4,
        half_height_m: 30.48,
    };
    assert!((c.bounding_radius_m() - 155.42).abs() < 0.005);
    assert!((c.bounding_radius_m() - c.radius_m - 3.02).abs() < 0.005);
}

/// A head-on intruder 130 m to the side at the same height: outside the
/// 100 m sphere, inside the NMAC cylinder (152.4 m). With `protect =
/// "sphere"` the VO sees no threat and the pass is an NMAC; with the
/// default, `"nmac"`, the UAV turns away and there is none.
#[test]
fn an_intruder_inside_the_nmac_cylinder_but_outside_the_sphere_is_avoided_only_with_it() {
    let mut raw = load_raw("examples/head-on.toml");
    assert_eq!(raw.avoidance.protect, ProtectKey::Nmac, "the default");
    let o = &mut raw.obstacles[0];
    let p = o.position_n_m.unwrap();
    o.position_n_m = Some([p[0], p[1] + 130.0, p[2]]);
    let fly = |raw: &quatvo_io::ScenarioFile| {
        let cfg = SimConfig::from_file(raw, "<test>", None).unwrap();
        run(&cfg).unwrap().summary
    };
    let with = fly(&raw);
    raw.avoidance.protect = ProtectKey::Sphere;
    let without = fly(&raw);
    assert!(without.nmac, "sphere: {:?}", without.min_separation_m);
    assert!(!without.conflict);
    assert!(!with.nmac, "nmac: {:?}", with.min_separation_m);
    assert!(with.min_separation_m.unwrap() > 155.4);
}

/// The example campaign's base with noisy sensing (10 m, 2 m/s, 0.5 s,
/// 0.2 s late, Kalman), the sphere alone and the straight-line VO (so the
/// buffer is the one thing that differs), the buffer at `sigmas`, in
/// `dir`; and the example's geometry with short warning (5–15 s to the
/// CPA).
fn noisy_short_warning(dir: &std::path::Path, sigmas: f64) -> quatvo_campaign::Campaign {
    let src = crate::common::scenario_path("campaigns");
    let base = std::fs::read_to_string(src.join("base-head-on.toml")).unwrap();
    let base = base.replacen(
        "[avoidance]\n",
        "[avoidance]\nprotect = \"sphere\"\nintent = \"straight\"\n",
        1,
    ) + &format!(
        "\n[sensing]\nposition_sigma_m = 10.0\nvelocity_sigma_m_s = 2.0\nrange_m = 3000.0\n\
             period_s = 0.5\nlatency_s = 0.2\nseed = 3\nfilter = \"kalman\"\nbuffer_sigmas = {sigmas}\n"
    );
    std::fs::write(dir.join("base-head-on.toml"), base).unwrap();
    let text = std::fs::read_to_string(src.join("example.toml"))
        .unwrap()
        .replacen(
            "time_to_cpa_s = [20.0, 40.0]",
            "time_to_cpa_s = [5.0, 15.0]",
            1,
        );
    quatvo_campaign::Campaign::from_toml_str(&text, "noisy.toml", Some(dir)).unwrap()
}

/// Under sensing noise the unbuffered VO grazes; the buffer of 3σ of the
/// track's position error keeps the sphere. Encounters 543 and 937 of the
/// noisy short-warning set (found among 1,000: the unbuffered quatvo lost
/// the 100 m sphere in 6, at 82.5–100.0 m; with the buffer in 1, encounter
/// 287, at 80.4 m with 5.8 s of warning).
#[test]
fn the_track_buffer_keeps_the_sphere_where_the_unbuffered_vo_grazes() {
    use quatvo_campaign::encounter::{Base, fly, place};
    for i in [543, 937] {
        let mut min = [0.0; 2];
        for (k, sigmas) in [0.0, 3.0].into_iter().enumerate() {
            let dir = tempfile::tempdir().unwrap();
            let c = noisy_short_warning(dir.path(), sigmas);
            let base = Base::from_path(&c.base_path).unwrap();
            let rows = quatvo_campaign::fly_range(&c, i..i + 1, &|| {}).unwrap();
            let d = rows[0].draw;
            let intruder = place(&base, &d).unwrap();
            min[k] = fly(&base, quatvo_campaign::Arm::Quatvo, &d, &intruder, true)
                .unwrap()
                .min_separation_m;
        }
        assert!(min[0] < 100.0, "encounter {i} unbuffered: {}", min[0]);
        assert!(min[1] > 100.0, "encounter {i} buffered: {}", min[1]);
    }
}
