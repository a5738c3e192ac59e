//! The climb-rate change under `intent = "turn"` (D60): an intruder whose
//! track's climb rate changes is taken on the chord to where a constant
//! change brings it, a change towards level stopping at level. Oracles:
//! the intruder's own path flown by millisecond steps of its kinematics
//! (the climb rate moving towards level at a, then held), against which
//! the avoidance velocity's straight path is sampled every millisecond (a
//! brute-force search); and a steady intruder, or a cooperative one, gets
//! the same bits as the straight line.

mod common;

use common::{R_PS, own};
use glam::DVec3;
use quatvo_guidance::{
    Guidance, GuidanceCommand, Intent, ObstacleState, PlanePolicy, Response, Responsibility,
};

/// The vertical plane alone, updated, with an instant response, the range
/// gate alone (d_safe = 500 m) and `intent`.
fn decide(intent: Intent, obstacles: &[ObstacleState]) -> GuidanceCommand {
    let goal = DVec3::new(10_000.0, 0.0, 0.0);
    let mut c = common::config(goal, Responsibility::Full, 0.0, Response::INSTANT);
    c.plane_policy = PlanePolicy::Updated {
        planes_rad: vec![90.0_f64.to_radians()],
    };
    c.intent = intent;
    let v0 = DVec3::new(40.0, 0.0, 0.0);
    Guidance::new(c)
        .unwrap()
        .step(0.0, &own(DVec3::ZERO, v0), obstacles)
}

/// The closest approach over 60 s of the straight path from the origin at
/// `v` to `o` flown by 1 ms steps, its climb rate (up) moving at
/// `o.climb_accel_m_s2` towards level and then held there, m.
fn miss_against_flown_m(v: DVec3, o: &ObstacleState) -> f64 {
    let (mut q, mut w, dt) = (o.p_n, o.v_n, 1e-3);
    let a = o.climb_accel_m_s2;
    let mut best = o.p_n.length();
    for k in 1..=60_000 {
        let climb = -w.z;
        let next = climb + a * dt;
        // Towards level: stop there.
        w.z = -(if climb * next <= 0.0 && climb != 0.0 {
            0.0
        } else {
            next
        });
        q += w * dt;
        best = best.min((q - v * (f64::from(k) * dt)).length());
    }
    best
}

/// Head-on 480 m out (6 s at 80 m/s), 40 m to the east, 30 m above and
/// descending at 8 m/s: with its descent slowing at 2 m/s² it is level
/// after 4 s and passes 14 m above the UAV's height (30 − 32 + 16); on its
/// straight line it would pass 18 m below.
fn levelling_off(climb_accel_m_s2: f64) -> ObstacleState {
    ObstacleState {
        climb_accel_m_s2,
        ..ObstacleState::exact(DVec3::new(480.0, 40.0, -30.0), DVec3::new(-40.0, 0.0, 8.0))
    }
}

#[test]
fn brute_force_the_escape_from_a_levelling_off_intruder_keeps_r_ps_from_its_flown_path() {
    let o = levelling_off(2.0);
    // Taken on its straight line, the escape keeps r_ps from that line but
    // not from the path the intruder flies.
    let straight = decide(Intent::Turn, &[levelling_off(0.0)]);
    let v = straight.v_avo_n.expect("avoiding");
    let miss = miss_against_flown_m(v, &o);
    assert!(miss < R_PS - 1.0, "{miss} m");
    // With its climb change, the escape keeps r_ps from the flown path.
    let changing = decide(Intent::Turn, &[o]);
    let v = changing.v_avo_n.expect("avoiding");
    assert!(changing.avoiding, "{changing:?}");
    let miss = miss_against_flown_m(v, &o);
    assert!(miss >= R_PS - 0.5, "{miss} m");
}

/// Whether two commands avoid with the same velocity, to the bit.
fn same_velocity_bits(a: &GuidanceCommand, b: &GuidanceCommand) -> bool {
    let bits = |c: &GuidanceCommand| c.v_avo_n.map(|v| v.to_array().map(f64::to_bits));
    a.avoiding && b.avoiding && bits(a) == bits(b)
}

/// A change below the gate, a cooperative intruder's, or the straight
/// intent: the command is the straight line's, to the bit.
#[test]
fn a_small_change_a_cooperative_one_or_the_straight_intent_changes_no_bit_of_the_command() {
    let base = decide(Intent::Turn, &[levelling_off(0.0)]);
    let small = levelling_off(0.9 * quatvo_guidance::MIN_CLIMB_ACCEL_M_S2);
    assert!(same_velocity_bits(&base, &decide(Intent::Turn, &[small])));
    let straight_intent = decide(Intent::Straight, &[levelling_off(2.0)]);
    assert!(same_velocity_bits(&base, &straight_intent));
    // The cooperative one is its own avoidance: the same as when it is
    // steady and cooperative.
    let coop = |a: f64| ObstacleState {
        cooperative: true,
        ..levelling_off(a)
    };
    let steady = decide(Intent::Turn, &[coop(0.0)]);
    assert!(same_velocity_bits(
        &steady,
        &decide(Intent::Turn, &[coop(2.0)])
    ));
}
