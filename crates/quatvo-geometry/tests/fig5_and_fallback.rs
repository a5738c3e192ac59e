//! The three situations of Fig. 5 and the plane-selection fallback, on
//! encounters whose answers follow from the cone's geometry: with a
//! stationary obstacle the VO's apex is the origin, so in the plane that
//! holds the axis the blocked arc is `[ε − η, ε + η]`, ε being the axis'
//! angle from the UAV velocity and η = asin(r_ps/d_uo).

use glam::DVec3;
use quatvo_geometry::{
    AvoidanceCase, AvoidancePlane, PAPER_PLANES_RAD, PlaneSource, REFINED_PLANES_RAD, SFrame,
    VoCone, select_avoidance, solve_plane,
};

const D: f64 = 500.0;
const R: f64 = 100.0;
const EPS: f64 = 0.1;

/// UAV at the origin flying north at 40 m/s, obstacle 500 m away, EPS rad to
/// the right (east), standing still.
fn setup() -> (VoCone, AvoidancePlane, DVec3) {
    let p_obs = DVec3::new(EPS.cos(), EPS.sin(), 0.0) * D;
    let cone = VoCone::new(DVec3::ZERO, p_obs, DVec3::ZERO, R).unwrap();
    let v = DVec3::new(40.0, 0.0, 0.0);
    let plane = AvoidancePlane::new(&SFrame::from_velocity(v).unwrap(), 0.0);
    (cone, plane, v)
}

fn eta() -> f64 {
    (R / D).asin()
}

#[test]
fn fig5a_one_intersection_in_range() {
    let (cone, plane, v) = setup();
    // Arc [-0.1014, 0.3014]; with alpha_max = 0.2 only the lower end is reachable.
    let s = solve_plane(&cone, &plane, v, 0.2).unwrap();
    assert_eq!(s.case, AvoidanceCase::OneIntersection);
    assert!(
        (s.alpha_rad - (EPS - eta())).abs() < 1e-9,
        "alpha {}",
        s.alpha_rad
    );
}

#[test]
fn fig5b_two_intersections_take_the_smaller_turn() {
    let (cone, plane, v) = setup();
    let s = solve_plane(&cone, &plane, v, 1.0).unwrap();
    assert_eq!(s.case, AvoidanceCase::TwoIntersections);
    assert!(
        (s.alpha_rad - (EPS - eta())).abs() < 1e-9,
        "alpha {}",
        s.alpha_rad
    );
    // Turning left (negative alpha, away from an obstacle on the right).
    assert!(s.velocity_n.y < 0.0);
}

#[test]
fn fig5c_no_intersection_turns_alpha_max_towards_the_nearer_exit() {
    let (cone, plane, v) = setup();
    let s = solve_plane(&cone, &plane, v, 0.05).unwrap();
    assert_eq!(s.case, AvoidanceCase::NoIntersection);
    assert_eq!(s.alpha_rad, -0.05);
}

#[test]
fn head_on_has_no_elliptic_plane_and_falls_back_to_the_least_bad() {
    // Axis along the velocity: every avoidance plane contains the axis, so
    // zeta = 90 deg and eq. 19 fails in every plane (configured or refined).
    let cone = VoCone::new(DVec3::ZERO, DVec3::new(D, 0.0, 0.0), DVec3::ZERO, R).unwrap();
    let v = DVec3::new(40.0, 0.0, 0.0);
    let frame = SFrame::from_velocity(v).unwrap();
    let sel = select_avoidance(
        &cone,
        &frame,
        v,
        &PAPER_PLANES_RAD,
        core::f64::consts::FRAC_PI_2,
    )
    .unwrap();
    assert_eq!(sel.source, PlaneSource::LeastBad);
    assert_eq!(sel.feasible_configured, 0);
    assert_eq!(sel.solution.case, AvoidanceCase::TwoIntersections);
    assert!((sel.solution.alpha_rad.abs() - eta()).abs() < 1e-9);
}

#[test]
fn refined_planes_are_used_when_no_configured_plane_is_feasible() {
    // Scan obstacles around the UAV with the single configured plane
    // delta = 0 and count the encounters rescued by the refined set.
    let v = DVec3::new(40.0, 0.0, 0.0);
    let frame = SFrame::from_velocity(v).unwrap();
    let mut refined = 0;
    for i in 0..40 {
        for j in 0..20 {
            let az = -0.5 + 1.0 * f64::from(i) / 39.0;
            let el = -0.5 + 1.0 * f64::from(j) / 19.0;
            let dir = DVec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            let cone = VoCone::new(DVec3::ZERO, dir * D, DVec3::new(0.0, -20.0, 0.0), R).unwrap();
            if !cone.contains(v) {
                continue;
            }
            let sel = select_avoidance(&cone, &frame, v, &[0.0], 1.5).unwrap();
            if sel.source == PlaneSource::Refined {
                refined += 1;
                assert!(sel.solution.section.feasible());
                assert!(REFINED_PLANES_RAD.contains(&sel.solution.delta_rad));
            }
        }
    }
    assert!(refined > 0, "no encounter needed the refined set");
}

/// Issue 8's fuzz repro: near-zero relative speed (1.9e-2 m/s), where a
/// One/TwoIntersections answer used to lie inside the VO by up to
/// 0.085 rad. The oracle is parry3d's ray cast (eq. 10 computed literally):
/// the chosen velocity's relative ray must miss the protected sphere.
#[test]
fn regress_near_zero_relative_speed_answer_leaves_the_vo() {
    let p_uav = DVec3::ZERO;
    let p_obs = DVec3::new(73.97284483225357, -494.87260602830906, -907.0095563752794);
    let v_obs = DVec3::new(-83.23916406631427, -5.512644339513224, -18.655228046313443);
    let r_ps = 40.284228090745415;
    let v_uav = DVec3::new(-83.23737768430658, -5.522009563364187, -18.6723383213829);
    let cone = VoCone::new(p_uav, p_obs, v_obs, r_ps).unwrap();
    let frame = SFrame::from_velocity(v_uav).unwrap();
    let sel = select_avoidance(&cone, &frame, v_uav, &PAPER_PLANES_RAD, 2.937372008973571).unwrap();
    let s = sel.solution;
    if matches!(
        s.case,
        AvoidanceCase::OneIntersection | AvoidanceCase::TwoIntersections
    ) {
        // A ball 1e-9 smaller than r_ps: tangency counts as outside.
        use parry3d_f64::query::{Ray, RayCast};
        let ball = parry3d_f64::shape::Ball::new(r_ps * (1.0 - 1e-9));
        let ray = Ray::new(p_uav - p_obs, s.velocity_n - v_obs);
        let hit = ball.cast_ray(&parry3d_f64::math::Pose::IDENTITY, &ray, f64::MAX, true);
        assert!(
            hit.is_none(),
            "{:?} at alpha {} is inside the VO (margin {})",
            s.case,
            s.alpha_rad,
            cone.angular_margin(s.velocity_n)
        );
    }
}

#[test]
fn coordinates_beyond_the_domain_are_typed_errors_not_nan() {
    // 1.3e154 m: the squared distance overflows; 1e153 m/s likewise.
    let far = VoCone::new(DVec3::ZERO, DVec3::splat(1.3e154), DVec3::ZERO, 100.0);
    assert!(matches!(
        far,
        Err(quatvo_geometry::GeometryError::InvalidArgument { .. })
    ));
    let cone = VoCone::new(DVec3::ZERO, DVec3::new(500.0, 0.0, 0.0), DVec3::ZERO, 100.0).unwrap();
    let fast = DVec3::new(1e153, 0.0, 0.0);
    let frame = SFrame::from_velocity(DVec3::X).unwrap();
    assert!(select_avoidance(&cone, &frame, fast, &PAPER_PLANES_RAD, 1.5).is_err());
}
