//! Property tests of the VO geometry (proptest, ≥ 1,000 cases each). The
//! reference for every property is either an independent computation with
//! parry3d-f64 (ray casts, a meshed cone cut by a plane) or a defining
//! identity of the construction (speed kept, in the plane, |α| ≤ α_max).

use glam::{DQuat, DVec3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::{IntersectResult, Ray, RayCast};
use parry3d_f64::shape::{Ball, Cone, TriMesh};
use proptest::prelude::*;
use quatvo_geometry::{
    AvoidanceCase, AvoidancePlane, ConicShape, GeometryError, PAPER_PLANES_RAD, PlaneSource,
    SFrame, VoCone, classify, select_avoidance, solve_plane,
};
use quatvo_math::shortest_arc;

const R_PS: f64 = 100.0;

fn unit() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-2)
        .prop_map(|(x, y, z)| DVec3::new(x, y, z).normalize())
}

fn vec_up_to(m: f64) -> impl Strategy<Value = DVec3> {
    (unit(), 0.0..m).prop_map(|(u, s)| u * s)
}

/// A UAV position, obstacle position at 1.05–20 r_ps and obstacle velocity.
fn encounter() -> impl Strategy<Value = (DVec3, DVec3, DVec3)> {
    (vec_up_to(2000.0), unit(), 1.05..20.0f64, vec_up_to(60.0))
        .prop_map(|(p, dir, k, v)| (p, p + dir * (k * R_PS), v))
}

/// An encounter plus a UAV velocity inside the VO (relative velocity at a
/// fraction `f` of the half-angle from the axis).
fn conflict() -> impl Strategy<Value = (VoCone, DVec3)> {
    (encounter(), unit(), 0.0..0.97f64, 5.0..80.0f64).prop_filter_map(
        "UAV velocity inside the VO with speed > 1 m/s",
        |((p, o, v_obs), perp, f, rel_speed)| {
            let cone = VoCone::new(p, o, v_obs, R_PS).ok()?;
            let side = (perp - cone.axis * perp.dot(cone.axis)).try_normalize()?;
            let ang = f * cone.half_angle_rad;
            let v_rel = (cone.axis * ang.cos() + side * ang.sin()) * rel_speed;
            let v = v_obs + v_rel;
            (cone.contains(v) && v.length() > 1.0).then_some((cone, v))
        },
    )
}

fn ray_hits(p_uav: DVec3, p_obs: DVec3, v_rel: DVec3, radius: f64) -> bool {
    let ball = Ball::new(radius);
    let pose = Pose::from_translation(p_obs);
    ball.cast_ray(&pose, &Ray::new(p_uav, v_rel), f64::MAX, true)
        .is_some()
}

/// An s-frame along `v` with a random roll about it.
fn frame_along(v: DVec3, roll: f64) -> SFrame {
    let q =
        DQuat::from_axis_angle(v.normalize(), roll) * shortest_arc(DVec3::X, v, DVec3::Z).unwrap();
    SFrame::from_quat(q)
}

/// Eq. 19's ellipse classification against parry3d: the truncated cone
/// meshed and cut by the plane gives a closed loop that never touches the
/// base exactly when the section is an ellipse. Cases within faceting error
/// of the ellipse/hyperbola boundary, the apex or the base are exempt.
fn check_section_against_parry(cone: &VoCone, plane: &AvoidancePlane) -> Result<(), TestCaseError> {
    let height = cone.truncation_m_s;
    let sec = classify(cone, plane);
    let boundary = core::f64::consts::FRAC_PI_2 - cone.half_angle_rad;
    prop_assume!((sec.zeta_rad() - boundary).abs() > 0.02);
    prop_assume!(sec.apex_offset_m_s.abs() > 1e-3 * height);
    // parry's cone: apex at +y, base at -y. Map it so the apex sits at O_vo
    // and -y runs along the VO axis, with axial length `height`.
    let radius = height * cone.half_angle_rad.tan();
    let (verts, idx) = Cone::new(0.5 * height, radius).to_trimesh(256);
    let rot = shortest_arc(-DVec3::Y, cone.axis, DVec3::Z).unwrap();
    let apex_local = DVec3::new(0.0, 0.5 * height, 0.0);
    let verts: Vec<DVec3> = verts
        .iter()
        .map(|x| cone.apex_m_s + rot * (*x - apex_local))
        .collect();
    let mesh = TriMesh::new(verts, idx).unwrap();
    let axial = |x: DVec3| (x - cone.apex_m_s).dot(cone.axis);
    match mesh.intersection_with_local_plane(plane.normal, 0.0, 1e-12) {
        IntersectResult::Intersect(line) => {
            let max_q = line
                .vertices()
                .iter()
                .map(|x| axial(*x))
                .fold(f64::MIN, f64::max);
            prop_assume!((max_q - height).abs() > 0.02 * height || max_q >= height * (1.0 - 1e-9));
            let closed_without_base = max_q < height * (1.0 - 1e-9);
            prop_assert_eq!(
                sec.shape == ConicShape::Ellipse,
                closed_without_base,
                "shape {:?}, max q {}",
                sec.shape,
                max_q
            );
        }
        _ => prop_assert!(
            sec.shape != ConicShape::Ellipse,
            "parry finds no section, we say {:?}",
            sec.shape
        ),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    /// Eq. 14 (normalised axis) agrees with eq. 10 computed by parry3d's
    /// ray cast against the protected sphere, away from tangency.
    #[test]
    fn membership_agrees_with_parry_ray_cast((p, o, v_obs) in encounter(), v in vec_up_to(100.0)) {
        let cone = VoCone::new(p, o, v_obs, R_PS).unwrap();
        prop_assume!(cone.angular_margin(v).abs() > 1e-9);
        let by_parry = ray_hits(p, o, v - v_obs, R_PS);
        prop_assert_eq!(cone.contains(v), by_parry);
    }

    /// The finite-horizon VO agrees with the closest approach over [0, T].
    #[test]
    fn finite_horizon_matches_closest_approach((p, o, v_obs) in encounter(), v in vec_up_to(100.0), horizon in 0.0..60.0f64) {
        let cone = VoCone::new(p, o, v_obs, R_PS).unwrap();
        let d = p - o;
        let w = v - v_obs;
        let t_star = if w.length_squared() > 0.0 { (-d.dot(w) / w.length_squared()).clamp(0.0, horizon) } else { 0.0 };
        let closest = (d + w * t_star).length();
        prop_assume!((closest - R_PS).abs() > 1e-6);
        prop_assert_eq!(cone.collides_within(v, horizon), closest < R_PS);
    }

    /// Eq. 19's ellipse classification against parry3d, for planes of any
    /// orientation (most miss the cone or cut it in a closed loop).
    #[test]
    fn ellipse_classification_agrees_with_parry_section(
        (p, o, v_obs) in encounter(), v_dir in unit(), roll in -3.0..3.0f64,
        delta in -1.6..1.6f64, height in 50.0..400.0f64,
    ) {
        let cone = VoCone::new(p, o, v_obs, R_PS).unwrap().with_truncation(height);
        check_section_against_parry(&cone, &AvoidancePlane::new(&frame_along(v_dir, roll), delta))?;
    }

    /// The same for avoidance planes of a UAV velocity inside the VO: every
    /// such plane cuts the cone (ellipses, hyperbolas and triangles).
    #[test]
    fn ellipse_classification_agrees_with_parry_in_conflict(
        (cone, v) in conflict(), roll in -3.0..3.0f64, delta in -1.6..1.6f64, height in 50.0..400.0f64,
    ) {
        let cone = cone.with_truncation(height);
        check_section_against_parry(&cone, &AvoidancePlane::new(&frame_along(v, roll), delta))?;
    }

    /// Avoidance velocities keep the speed, stay in their plane and within
    /// α_max; at a boundary crossing (Fig. 5a/b) the relative-velocity ray is
    /// tangent to the protected sphere (parry3d: hits r_ps + 1e-6, misses
    /// r_ps − 1e-6), and turning 1e-3 rad further away from the cone misses
    /// the sphere.
    #[test]
    fn avoidance_velocity_invariants((cone, v) in conflict(), roll in -3.0..3.0f64, delta in -1.6..1.6f64, alpha_max in 0.2..3.0f64) {
        let plane = AvoidancePlane::new(&frame_along(v, roll), delta);
        let s = solve_plane(&cone, &plane, v, alpha_max).unwrap();
        let speed = v.length();
        prop_assert!(s.velocity_n.is_finite() && s.alpha_rad.is_finite());
        prop_assert!((s.velocity_n.length() - speed).abs() <= 1e-9 * speed);
        prop_assert!(plane.normal.dot(s.velocity_n).abs() <= 1e-9 * speed);
        prop_assert!(s.alpha_rad.abs() <= alpha_max);
        prop_assert!(s.case != AvoidanceCase::Clear);
        let p_uav = -cone.relative_position_m;
        let o = DVec3::ZERO;
        if matches!(s.case, AvoidanceCase::OneIntersection | AvoidanceCase::TwoIntersections) {
            let w = s.velocity_n - cone.apex_m_s;
            prop_assert!(ray_hits(p_uav, o, w, R_PS + 1e-6), "misses r+1e-6");
            prop_assert!(!ray_hits(p_uav, o, w, R_PS - 1e-6), "hits r-1e-6");
            let further = plane.velocity(s.alpha_rad + 1e-3 * s.alpha_rad.signum(), speed);
            prop_assert!(!ray_hits(p_uav, o, further - cone.apex_m_s, R_PS), "turning further still collides");
        } else {
            prop_assert!((s.alpha_rad.abs() - alpha_max).abs() < 1e-15);
        }
    }

    /// The selected plane's |α| is minimal among the feasible configured
    /// planes. Oracle: a brute-force α sweep (steps of 0.01°, outward from
    /// α = 0 on both sides) per plane, with membership by parry3d's ray
    /// cast, never by the crate's own solver.
    #[test]
    fn selection_is_minimal_among_feasible_planes((cone, v) in conflict(), roll in -3.0..3.0f64, alpha_max in 0.2..3.0f64) {
        let frame = frame_along(v, roll);
        let sel = select_avoidance(&cone, &frame, v, &PAPER_PLANES_RAD, alpha_max).unwrap();
        prop_assert!(sel.solution.velocity_n.is_finite());
        prop_assert!(sel.solution.alpha_rad.abs() <= alpha_max);
        prop_assume!(sel.source == PlaneSource::Configured);
        prop_assert!(sel.solution.section.feasible());
        let p_uav = DVec3::ZERO;
        let p_obs = cone.relative_position_m;
        let step = 0.01f64.to_radians();
        let free = |plane: &AvoidancePlane, a: f64| {
            !ray_hits(p_uav, p_obs, plane.velocity(a, v.length()) - cone.apex_m_s, R_PS)
        };
        let mut best = f64::INFINITY;
        for d in PAPER_PLANES_RAD {
            let plane = AvoidancePlane::new(&frame, d);
            if !classify(&cone, &plane).feasible() {
                continue;
            }
            let mut k = 0.0;
            while k * step <= alpha_max && k * step < best {
                if free(&plane, k * step) || free(&plane, -k * step) {
                    best = best.min(k * step);
                    break;
                }
                k += 1.0;
            }
        }
        if best.is_finite() {
            prop_assert!(
                sel.solution.alpha_rad.abs() <= best + 1e-9,
                "selected |alpha| {} but the sweep found a free {} rad", sel.solution.alpha_rad.abs(), best
            );
        }
    }

    /// Degenerate inputs give typed results, never NaN and never a panic.
    #[test]
    fn degenerate_inputs_are_typed((p, o, v_obs) in encounter(), s in 1.0..80.0f64, inside in 0.0..1.0f64, alpha_max in 0.2..3.0f64) {
        let cone = VoCone::new(p, o, v_obs, R_PS).unwrap();
        // Zero relative velocity: not in the VO.
        if v_obs.length() > 0.0 {
            let f = SFrame::from_velocity(v_obs).unwrap();
            let sel = select_avoidance(&cone, &f, v_obs, &[], alpha_max).unwrap();
            prop_assert_eq!(sel.solution.case, AvoidanceCase::Clear);
        }
        // Relative velocity straight away from the obstacle: clear.
        let away = v_obs - cone.axis * s;
        if away.length() > 0.0 {
            let f = SFrame::from_velocity(away).unwrap();
            prop_assert_eq!(select_avoidance(&cone, &f, away, &[], alpha_max).unwrap().solution.case, AvoidanceCase::Clear);
        }
        // Relative velocity along the axis (head-on): a finite avoidance.
        let toward = v_obs + cone.axis * s;
        if toward.length() > 1e-6 {
            let f = SFrame::from_velocity(toward).unwrap();
            let sel = select_avoidance(&cone, &f, toward, &[], alpha_max).unwrap();
            prop_assert!(sel.solution.velocity_n.is_finite() && sel.solution.alpha_rad.is_finite());
            prop_assert!(sel.solution.case != AvoidanceCase::Clear);
        }
        // UAV inside the protected sphere: typed conflict.
        let q = o + (p - o).normalize() * (inside * R_PS);
        let in_conflict = matches!(VoCone::new(q, o, v_obs, R_PS), Err(GeometryError::InConflict { .. }));
        prop_assert!(in_conflict);
        // Non-finite input.
        let invalid = matches!(VoCone::new(p, o, DVec3::NAN, R_PS), Err(GeometryError::InvalidArgument { .. }));
        prop_assert!(invalid);
        let f = SFrame::from_velocity(DVec3::X).unwrap();
        prop_assert!(select_avoidance(&cone, &f, DVec3::new(f64::NAN, 0.0, 0.0), &[], alpha_max).is_err());
        prop_assert_eq!(select_avoidance(&cone, &f, DVec3::ZERO, &[], alpha_max), Err(GeometryError::ZeroSpeed));
    }
}
