//! The look-ahead gate and the kinodynamic response. Oracles: straight-line
//! kinematics (distance = speed × time) and the closed-form closest point
//! of approach of the delay-then-switch path.

mod common;

use common::{R_PS, own};
use glam::DVec3;
use quatvo_guidance::{
    Guidance, GuidanceConfig, ModeReason, ObstacleState, Response, Responsibility,
};

fn config(lookahead_time_s: f64, response: Response) -> GuidanceConfig {
    let goal = DVec3::new(10_000.0, 0.0, 0.0);
    common::config(goal, Responsibility::Full, lookahead_time_s, response)
}

/// Range at which the mode first enters for a head-on intruder closing at
/// `closing` m/s, both flying straight (guidance every 0.5 s), m.
fn entry_range_m(lookahead_s: f64, closing: f64) -> f64 {
    let mut g = Guidance::new(config(lookahead_s, Response::INSTANT)).unwrap();
    let v = DVec3::new(40.0, 0.0, 0.0);
    let v_o = DVec3::new(40.0 - closing, 0.0, 0.0);
    let p_o0 = DVec3::new(20_000.0, 0.0, 0.0);
    for k in 0..2000 {
        let t = f64::from(k) * 0.5;
        let o = ObstacleState::exact(p_o0 + v_o * t, v_o);
        let c = g.step(t, &own(v * t, v), &[o]);
        if c.reason == ModeReason::Entered {
            return c.distance_m.unwrap();
        }
    }
    panic!("never entered");
}

/// Without a look-ahead the gate is d_safe; with T it is r_ps + T·closing
/// (the range from which the sphere is reached within T at that speed),
/// met within one guidance period of closing.
#[test]
fn kinematics_the_look_ahead_gate_is_the_range_covered_in_t() {
    for closing in [60.0, 160.0, 200.0] {
        let d0 = entry_range_m(0.0, closing);
        assert!(d0 <= 500.0 && d0 > 500.0 - closing * 0.5, "{closing}: {d0}");
        let gate = R_PS + 25.0 * closing;
        let d = entry_range_m(25.0, closing);
        assert!(
            d <= gate && d > gate - closing * 0.5,
            "{closing}: {d} vs {gate}"
        );
    }
}

/// A crossing intruder: the velocity chosen with the response keeps r_ps
/// when the UAV really flies on for δ(α) before switching (closed-form
/// CPA of that path); the instantaneous VO's choice does not.
#[test]
fn cpa_the_kinodynamic_choice_clears_the_delay_then_switch_path() {
    let response = Response {
        delay_s: 0.4,
        turn_rate_rad_s: 0.3,
    };
    let (p, v) = (DVec3::ZERO, DVec3::new(40.0, 0.0, 0.0));
    let v_o = DVec3::new(0.0, -60.0, 0.0);
    // On a collision course: both would meet at (240, 0) at t = 6 s.
    let p_o = DVec3::new(240.0, 360.0, 0.0);
    let o = ObstacleState::exact(p_o, v_o);
    let flown_miss = |resp: Response| {
        let mut g = Guidance::new(config(0.0, resp)).unwrap();
        let c = g.step(0.0, &own(p, v), &[o]);
        let v_new = c.v_avo_n.expect("avoiding");
        let alpha = v_new.angle_between(v);
        let d = response.delay_for_s(alpha);
        let (p1, o1) = (p + v * d, p_o + v_o * d);
        let r = o1 - p1;
        let w = v_o - v_new;
        let t = (-r.dot(w) / w.length_squared()).max(0.0);
        (r + w * t).length()
    };
    let with = flown_miss(response);
    let without = flown_miss(Response::INSTANT);
    eprintln!("flown miss: kinodynamic {with:.1} m, instantaneous {without:.1} m");
    assert!(with >= R_PS * (1.0 - 1e-6), "{with}");
    assert!(without < R_PS, "{without}");
}
