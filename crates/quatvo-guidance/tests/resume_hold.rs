//! The resume logic's hold (D54) on a pair that closes to a far miss.
//! Oracle: each pair's closest approach on straight lines, found by a
//! brute-force search (sampled every millisecond over 1,000 s), and its
//! look-ahead threat range worked by hand (r_ps + T·‖v − v_o‖); neither
//! is the guidance's.

mod common;

use common::{R_PS, own};
use glam::DVec3;
use quatvo_guidance::{
    Guidance, GuidanceConfig, ModeLogic, ObstacleState, Response, Responsibility,
};

const LOOKAHEAD_S: f64 = 25.0;
const D_SAFE_M: f64 = 500.0;

fn config() -> GuidanceConfig {
    let goal = DVec3::new(10_000.0, 0.0, 0.0);
    let mut c = common::config(goal, Responsibility::Full, LOOKAHEAD_S, Response::INSTANT);
    c.mode_logic = ModeLogic::ResumeWhenClear;
    c
}

/// The least separation of the UAV from `p` at `v` against `o`, both on
/// straight lines, sampled every millisecond over 1,000 s, m, and whether
/// the pair starts by closing (the separation falls in the first 1 ms).
fn sampled_approach(p: DVec3, v: DVec3, o: &ObstacleState) -> (f64, bool) {
    let at = |t: f64| (o.p_n + o.v_n * t - (p + v * t)).length();
    let least = (0..=1_000_000)
        .map(|k| at(f64::from(k) * 1e-3))
        .fold(f64::INFINITY, f64::min);
    (least, at(1e-3) < at(0.0))
}

/// The UAV at t = 0.5 s: 20 m on, turned east by its avoidance.
const P: DVec3 = DVec3::new(20.0, 0.0, 0.0);
const V_NOW: DVec3 = DVec3::new(0.0, 42.0, 0.0);
/// The velocity towards the goal (north) at that speed.
const V_GOAL: DVec3 = DVec3::new(42.0, 0.0, 0.0);

/// Two guidance steps: a head-on intruder 400 m ahead starts an avoidance
/// at t = 0; at t = 0.5 s that intruder is passed (behind, opening) and a
/// second one, `other`, flies east as the UAV now does. Whether the
/// avoidance is still on.
fn still_avoiding(other: ObstacleState) -> bool {
    let mut g = Guidance::new(config()).unwrap();
    let v = DVec3::new(40.0, 0.0, 0.0);
    let head_on = ObstacleState::exact(DVec3::new(400.0, 0.0, 0.0), DVec3::new(-40.0, 0.0, 0.0));
    assert!(g.step(0.0, &own(DVec3::ZERO, v), &[head_on]).avoiding);
    let passed = ObstacleState::exact(DVec3::new(-300.0, 0.0, 0.0), DVec3::new(-40.0, 0.0, 0.0));
    g.step(0.5, &own(P, V_NOW), &[passed, other]).avoiding
}

/// A second intruder flies east at 40 m/s, 800 m north and 600 m east
/// of the UAV: beyond d_safe, the threat range at the present velocity
/// (2 m/s apart), so the latch ends the avoidance. At the goal velocity
/// the pair closes, within that velocity's look-ahead range, towards a
/// closest approach 986 m away, beyond D_SAFE_M: it no longer holds the
/// avoidance on. Moved to 700 m north and 400 m west, where the closest
/// approach at the goal velocity is 193 m (outside r_ps, so not in the
/// VO), it still does.
#[test]
fn brute_force_a_pair_closing_to_a_miss_beyond_d_safe_does_not_hold_the_resume_logic_on() {
    let east = DVec3::new(0.0, 40.0, 0.0);
    let far = ObstacleState::exact(P + DVec3::new(800.0, 600.0, 0.0), east);
    let near = ObstacleState::exact(P + DVec3::new(700.0, -400.0, 0.0), east);
    for (o, miss_m) in [(&far, 986.2), (&near, 193.1)] {
        let (least, closing) = sampled_approach(P, V_GOAL, o);
        assert!(closing && (least - miss_m).abs() < 0.1, "{least}");
        assert!(least > R_PS);
        let range_m = R_PS + LOOKAHEAD_S * (V_GOAL - o.v_n).length();
        let d = (o.p_n - P).length();
        assert!(d < range_m && d > D_SAFE_M, "{d} {range_m}");
        assert!(R_PS + LOOKAHEAD_S * (V_NOW - o.v_n).length() < D_SAFE_M);
    }
    // At the present velocity the far one closes too, to 800 m.
    let (least, closing) = sampled_approach(P, V_NOW, &far);
    assert!(
        closing && (least - 800.0).abs() < 0.1 && least > D_SAFE_M,
        "{least}"
    );
    assert!(!still_avoiding(far));
    assert!(still_avoiding(near));
}

/// The separation at the straight-line closest approach, as the mode
/// takes it, is the brute-force search's, to 1 mm; a position that is not
/// finite gives 0, never NaN.
#[test]
fn brute_force_the_closest_approach_is_the_sampled_least_separation() {
    let cases = [
        (
            DVec3::new(-200.0, 1400.0, 30.0),
            DVec3::new(3.0, -40.0, 2.0),
        ),
        (DVec3::new(300.0, -50.0, 0.0), DVec3::new(60.0, 0.0, 0.0)), // opening
        (DVec3::new(500.0, 20.0, -10.0), DVec3::new(-35.0, 1.0, 0.5)),
        (DVec3::new(250.0, 0.0, 0.0), DVec3::new(40.0, 0.0, 0.0)), // keeping station
    ];
    let v = DVec3::new(40.0, 0.0, 0.0);
    for (p_o, v_o) in cases {
        let o = ObstacleState::exact(p_o, v_o);
        let (least, _) = sampled_approach(DVec3::ZERO, v, &o);
        let m = quatvo_guidance::closest_approach_m(DVec3::ZERO, v, p_o, v_o);
        assert!((m - least).abs() < 1e-3, "{p_o}: {m} against {least}");
    }
    // Not finite in, the most cautious miss out, never NaN.
    for bad in [f64::NAN, f64::INFINITY] {
        let m = quatvo_guidance::closest_approach_m(DVec3::ZERO, v, DVec3::splat(bad), v);
        assert_eq!(m, 0.0);
    }
}
