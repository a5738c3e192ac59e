//! `vertical_when_turning` (D59): while an intruder within its threat
//! range is seen turning, the decision searches the vertical plane alone.
//! Oracles: the vertical plane through the UAV's velocity keeps its
//! heading, so the avoidance velocity's horizontal part stays parallel to
//! the velocity's (a geometric identity, not the decision's code); its
//! straight path, sampled every millisecond against the intruder's straight
//! line, passes outside r_ps (a brute-force search); and where no intruder
//! in range turns, the command is the same bits with the key on or off.

mod common;

use common::{R_PS, own};
use glam::DVec3;
use quatvo_guidance::{
    Guidance, GuidanceCommand, ObstacleState, PlanePolicy, Response, Responsibility,
};

/// The four planes of the shipped bases, updated, with an instant response
/// and the range gate alone (d_safe = 500 m).
fn guidance(vertical_when_turning: bool) -> Guidance {
    let goal = DVec3::new(10_000.0, 0.0, 0.0);
    let mut c = common::config(goal, Responsibility::Full, 0.0, Response::INSTANT);
    c.plane_policy = PlanePolicy::Updated {
        planes_rad: [0.0, 45.0, -45.0, 90.0_f64]
            .iter()
            .map(|d| d.to_radians())
            .collect(),
    };
    c.vertical_when_turning = vertical_when_turning;
    Guidance::new(c).unwrap()
}

/// The command of a fresh guidance at the UAV's start (origin, 40 m/s
/// north) against `obstacles`.
fn decide(vertical_when_turning: bool, obstacles: &[ObstacleState]) -> GuidanceCommand {
    let v0 = DVec3::new(40.0, 0.0, 0.0);
    guidance(vertical_when_turning).step(0.0, &own(DVec3::ZERO, v0), obstacles)
}

/// The closest approach of the straight path from the origin at `v`
/// against `o`'s straight line, sampled every millisecond over 60 s, m.
fn straight_miss_m(v: DVec3, o: &ObstacleState) -> f64 {
    (0..=60_000)
        .map(|k| {
            let t = f64::from(k) * 1e-3;
            (o.p_n + o.v_n * t - v * t).length()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Nearly head-on, 30 m to the east and level, 400 m out.
fn head_on(turn_rate_rad_s: f64) -> ObstacleState {
    ObstacleState {
        turn_rate_rad_s,
        ..ObstacleState::exact(DVec3::new(400.0, 30.0, 0.0), DVec3::new(-40.0, 0.0, 0.0))
    }
}

#[test]
fn brute_force_a_turning_intruder_in_range_is_escaped_in_the_vertical_plane_keeping_the_heading() {
    let o = head_on(0.05);
    // The planes as configured turn: the escape's horizontal part leaves
    // the course.
    let planes = decide(false, &[o]);
    let v = planes.v_avo_n.expect("avoiding");
    assert!(planes.avoiding && v.y.abs() > 1.0, "{v}");
    // With the key: the course kept (the vertical plane through v0 = 40 m/s
    // north holds no east component), a climb or descent instead, and the
    // straight path clear of r_ps by the sampled closest approach.
    let vertical = decide(true, &[o]);
    let v = vertical.v_avo_n.expect("avoiding");
    assert!(vertical.avoiding, "{vertical:?}");
    assert!(v.y.abs() <= 1e-9 * v.length() && v.x > 0.0, "{v}");
    assert!(v.z.abs() > 1.0, "{v}");
    let miss = straight_miss_m(v, &o);
    assert!(miss >= R_PS - 1e-6, "{miss} m");
}

/// Nor where the one that turns is out of range, cooperative (its turn is
/// its own avoidance) or slower than intent takes as a turn.
#[test]
fn where_no_non_cooperative_intruder_in_range_turns_the_key_changes_no_bit_of_the_command() {
    // A turning one 5 km out: beyond its range at any closing speed here
    // (d_safe alone).
    let far = ObstacleState {
        turn_rate_rad_s: 0.05,
        ..ObstacleState::exact(DVec3::new(5_000.0, 0.0, 0.0), DVec3::new(-40.0, 0.0, 0.0))
    };
    let cooperative = ObstacleState {
        cooperative: true,
        ..head_on(0.05)
    };
    let slow = head_on(0.9 * quatvo_guidance::MIN_TURN_RATE_RAD_S);
    for obstacles in [
        vec![head_on(0.0)],
        vec![head_on(0.0), far],
        vec![cooperative],
        vec![slow],
    ] {
        let (off, on) = (decide(false, &obstacles), decide(true, &obstacles));
        let (a, b) = (
            off.v_avo_n.expect("avoiding"),
            on.v_avo_n.expect("avoiding"),
        );
        assert_eq!(
            a.to_array().map(f64::to_bits),
            b.to_array().map(f64::to_bits)
        );
        assert_eq!(off.plane, on.plane);
    }
}
