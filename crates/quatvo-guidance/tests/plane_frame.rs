//! `plane_frame` (docs/deviations.md D48): where the plane δ = 0 lies for a
//! UAV in a banked turn. The oracle is the geometry of the planes: in the
//! body's s-frame, a candidate rotated by α towards the wings' y axis,
//! rolled by φ, has a vertical component sin α · sin φ and a lateral one
//! sin α · cos φ; in the level s-frame, none.

mod common;

use glam::{DQuat, DVec3};
use quatvo_guidance::{
    Guidance, KinematicState, ObstacleState, PlaneFrame, PlanePolicy, Response, Responsibility,
};

/// The avoidance velocity of a UAV flying north at 40 m/s, rolled 45°
/// right, against a head-on intruder 400 m ahead and 20 m east, with the
/// one plane δ = 0 taken in `frame`.
fn v_avo(frame: PlaneFrame) -> DVec3 {
    let mut c = common::config(
        DVec3::new(3000.0, 0.0, 0.0),
        Responsibility::Full,
        0.0,
        Response::INSTANT,
    );
    c.plane_policy = PlanePolicy::Fixed { delta_rad: 0.0 };
    c.plane_frame = frame;
    let own = KinematicState {
        p_n: DVec3::ZERO,
        v_n: DVec3::new(40.0, 0.0, 0.0),
        q_nb: DQuat::from_rotation_x(core::f64::consts::FRAC_PI_4),
    };
    let intruder = ObstacleState {
        p_n: DVec3::new(400.0, 20.0, 0.0),
        v_n: DVec3::new(-40.0, 0.0, 0.0),
        cooperative: false,
        protected_radius_m: None,
        uncertainty_m: 0.0,
        turn_rate_rad_s: 0.0,
        climb_accel_m_s2: 0.0,
    };
    let mut g = Guidance::new(c).unwrap();
    let cmd = g.step(0.0, &own, &[intruder]);
    assert!(cmd.avoiding);
    cmd.v_avo_n.unwrap()
}

#[test]
fn level_planes_give_a_level_avoidance_velocity_in_a_bank() {
    let level = v_avo(PlaneFrame::Level);
    assert!(level.z.abs() < 1e-9, "{level}");
    assert!(level.y.abs() > 1.0, "it turns: {level}");
    assert!((level.length() - 40.0).abs() < 1e-9);
    // The body's planes, rolled 45°: as much down (or up) as sideways.
    let body = v_avo(PlaneFrame::Body);
    assert!(body.y.abs() > 1.0, "{body}");
    assert!((body.z.abs() - body.y.abs()).abs() < 1e-9 * 40.0, "{body}");
}
