//! The vertical bound's level-off (D57) with a response that takes time
//! to turn. Oracle: the kinodynamic model's path (straight on at the
//! present velocity for δ(α), then the new velocity), flown against the
//! intruder's straight line and sampled every millisecond for its
//! closest approach (a brute-force search, not the VO).

mod common;

use common::{R_PS, own};
use glam::DVec3;
use quatvo_guidance::{
    Guidance, GuidanceConfig, ObstacleState, PlanePolicy, Response, Responsibility,
};

const RESPONSE: Response = Response {
    delay_s: 0.4,
    turn_rate_rad_s: 0.3,
};

fn config() -> GuidanceConfig {
    let goal = DVec3::new(10_000.0, 0.0, 0.0);
    let mut c = common::config(goal, Responsibility::Full, 0.0, RESPONSE);
    c.plane_policy = PlanePolicy::Updated {
        planes_rad: vec![core::f64::consts::FRAC_PI_2],
    };
    c.vertical_bound_m = Some(200.0);
    c
}

/// The closest approach of the delay-then-switch path from `p` at `v` to
/// `v_new` after `d` s against `o`, sampled every millisecond over
/// 120 s, m.
fn flown_miss_m(p: DVec3, v: DVec3, (v_new, d): (DVec3, f64), o: &ObstacleState) -> f64 {
    (0..=120_000)
        .map(|k| {
            let t = f64::from(k) * 1e-3;
            let own = if t < d {
                p + v * t
            } else {
                p + v * d + v_new * (t - d)
            };
            (o.p_n + o.v_n * t - own).length()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Beyond the bound the UAV dives at 80°, steeper than its held command.
/// Level flight passes an intruder below and ahead by more than r_ps if
/// the turn's delay is that of the turn from the held command, and by
/// less if it is that of the turn from the dive, as the plant turns. The guidance's command, flown from the dive
/// with the delay of its own turn, keeps r_ps; level flight so flown
/// does not.
#[test]
fn brute_force_the_level_off_beyond_the_bound_takes_the_turn_from_the_present_dive_not_the_held_command()
 {
    let mut g = Guidance::new(config()).unwrap();
    let v0 = DVec3::new(40.0, 0.0, 0.0);
    // Head-on, 40 m above: the vertical plane descends.
    let first = ObstacleState::exact(DVec3::new(400.0, 0.0, -40.0), DVec3::new(-40.0, 0.0, 0.0));
    let c0 = g.step(0.0, &own(DVec3::ZERO, v0), &[first]);
    let held = c0.v_avo_n.expect("avoiding");
    let gamma_held = (-held.z / held.length()).asin();
    assert!(c0.avoiding && gamma_held < -1e-3, "{held}");
    // 250 m below where the avoidance began, diving at 80°.
    let dive = DVec3::new(80f64.to_radians().cos(), 0.0, 80f64.to_radians().sin()) * 40.0;
    let level = DVec3::new(40.0, 0.0, 0.0);
    let drop_m = |turn: f64| dive.z * RESPONSE.delay_for_s(turn);
    let (from_held, from_dive) = (drop_m(gamma_held.abs()), drop_m(dive.angle_between(level)));
    assert!(from_dive - from_held > 40.0, "{from_held} {from_dive}");
    // An intruder 200 m ahead, flying level 10 m/s slower, at a depth
    // half-way between the two: level flight passes above it by more
    // than r_ps after the held command's delay, and by less after the
    // dive's.
    let p = DVec3::new(20.0, 0.0, 250.0);
    let below_m = R_PS + 0.5 * (from_held + from_dive);
    let o = ObstacleState::exact(
        p + DVec3::new(200.0, 0.0, below_m),
        DVec3::new(30.0, 0.0, 0.0),
    );
    let delay_s = |v_new: DVec3| RESPONSE.delay_for_s(dive.angle_between(v_new));
    let as_modelled = (level, RESPONSE.delay_for_s(gamma_held.abs()));
    let modelled_miss = flown_miss_m(p, dive, as_modelled, &o);
    assert!(modelled_miss > R_PS + 10.0, "{modelled_miss}");
    let level_miss = flown_miss_m(p, dive, (level, delay_s(level)), &o);
    assert!(level_miss < R_PS - 10.0, "{level_miss}");
    let c = g.step(0.5, &own(p, dive), &[o]);
    let v_new = c.v_avo_n.expect("avoiding");
    let miss = flown_miss_m(p, dive, (v_new, delay_s(v_new)), &o);
    eprintln!(
        "held γ {:.1}°, command {v_new}, flown miss {miss:.1} m, level {level_miss:.1} m \
         ({modelled_miss:.1} m with the held command's delay)",
        gamma_held.to_degrees()
    );
    assert!(miss >= R_PS * (1.0 - 1e-6), "{v_new}: {miss}");
}
