//! Responsibility against a cooperative intruder. The oracle is the closest
//! point of approach of straight-line relative motion (closed form), not
//! the guidance's own cone test.

mod common;

use common::R_PS;
use glam::{DQuat, DVec3};
use quatvo_guidance::{Guidance, KinematicState, ObstacleState, Response, Responsibility};

fn config(goal_n: DVec3, responsibility: Responsibility) -> quatvo_guidance::GuidanceConfig {
    common::config(goal_n, responsibility, 0.0, Response::INSTANT)
}

/// Distance at the closest point of approach of B seen from A, with A at
/// `v_a` and B at `v_b` from now on, m.
fn cpa_m(p_a: DVec3, v_a: DVec3, p_b: DVec3, v_b: DVec3) -> f64 {
    let r = p_b - p_a;
    let w = v_b - v_a;
    let t = (-r.dot(w) / w.length_squared()).max(0.0);
    (r + w * t).length()
}

/// A's and B's avoidance velocities after one guidance step each.
fn decide(resp: Responsibility) -> (DVec3, DVec3, [DVec3; 4]) {
    let (p_a, v_a) = (DVec3::ZERO, DVec3::new(40.0, 0.0, 0.0));
    let (p_b, v_b) = (DVec3::new(400.0, 20.0, 0.0), DVec3::new(-40.0, 0.0, 0.0));
    let a = KinematicState {
        p_n: p_a,
        v_n: v_a,
        q_nb: DQuat::IDENTITY,
    };
    let b = KinematicState {
        p_n: p_b,
        v_n: v_b,
        q_nb: DQuat::from_rotation_z(core::f64::consts::PI),
    };
    let mut ga = Guidance::new(config(DVec3::new(3000.0, 0.0, 0.0), resp)).unwrap();
    let mut gb = Guidance::new(config(DVec3::new(-3000.0, 20.0, 0.0), resp)).unwrap();
    let seen = |s: &KinematicState| ObstacleState {
        p_n: s.p_n,
        v_n: s.v_n,
        cooperative: true,
        protected_radius_m: None,
        uncertainty_m: 0.0,
        turn_rate_rad_s: 0.0,
        climb_accel_m_s2: 0.0,
    };
    let ca = ga.step(0.0, &a, &[seen(&b)]);
    let cb = gb.step(0.0, &b, &[seen(&a)]);
    assert!(ca.avoiding && cb.avoiding);
    (
        ca.v_avo_n.unwrap(),
        cb.v_avo_n.unwrap(),
        [p_a, v_a, p_b, v_b],
    )
}

/// Reciprocal: neither velocity alone clears the pair, both together do
/// (each took half; van den Berg, Lin and Manocha 2008).
#[test]
fn cpa_reciprocal_pair_clears_together_and_not_alone() {
    let (va2, vb2, [p_a, v_a, p_b, v_b]) = decide(Responsibility::Reciprocal);
    assert!(
        cpa_m(p_a, v_a, p_b, v_b) < R_PS,
        "the encounter is a conflict"
    );
    let both = cpa_m(p_a, va2, p_b, vb2);
    assert!(both >= R_PS * (1.0 - 1e-9), "together: {both}");
    assert!(cpa_m(p_a, va2, p_b, v_b) < R_PS, "A's half alone");
    assert!(cpa_m(p_a, v_a, p_b, vb2) < R_PS, "B's half alone");
}

/// Full: each velocity alone clears the pair against the other's current
/// velocity.
#[test]
fn cpa_full_responsibility_clears_alone() {
    let (va2, vb2, [p_a, v_a, p_b, v_b]) = decide(Responsibility::Full);
    assert!(cpa_m(p_a, va2, p_b, v_b) >= R_PS * (1.0 - 1e-9));
    assert!(cpa_m(p_a, v_a, p_b, vb2) >= R_PS * (1.0 - 1e-9));
}
