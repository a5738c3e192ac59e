//! The §5 laws on the plant without guidance: the speed law drives the speed
//! to v_d (eq. 45's Lyapunov decrease) and the attitude law turns the
//! velocity frame onto a fixed desired frame (eq. 52). Expected behaviour is
//! convergence, the laws' design property.

use glam::{DQuat, DVec3};
use quatvo_control::{AttitudeLaw, AttitudeTarget, LawOptions, SpeedLaw};
use quatvo_dynamics::{AircraftModel, AircraftParams, Controls, Plant, trim};

struct Run {
    speed_err_m_s: f64,
    error_deg: f64,
    max_thrust_n: f64,
}

/// Flies `seconds` from trim at `v0` towards the desired frame `q_nd`
/// (fixed, ω_nd = 0) at speed `vd`, laws at 100 Hz, plant at 1 kHz.
fn fly(v0: f64, vd: f64, q_nd: DQuat, seconds: f64, options: LawOptions) -> Run {
    let model = AircraftModel::new(AircraftParams::builtin("paper-uav").unwrap());
    let t = trim(&model, v0, 0.0).unwrap();
    let mut plant = Plant::new(model.clone(), t.state(DVec3::new(0.0, 0.0, -500.0), 0.0));
    let mut speed = SpeedLaw::new(2.0, 2.0, vd, options).unwrap();
    let mut att = AttitudeLaw::new(2.0, 2.0, DVec3::splat(2.0), options).unwrap();
    let target = AttitudeTarget {
        q_nd,
        w_nd_d: DVec3::ZERO,
    };
    let mut controls = Controls::default();
    let mut err = 0.0;
    let mut max_thrust = 0.0_f64;
    for k in 0..(seconds * 1000.0) as usize {
        if k % 10 == 0 {
            let s = speed.update(&model, &plant.state, 0.01).unwrap();
            let a = att
                .update(
                    &model,
                    &plant.state,
                    s.thrust_n,
                    controls.surfaces_rad,
                    &target,
                    0.01,
                )
                .unwrap();
            controls = Controls {
                thrust_n: s.thrust_n,
                surfaces_rad: a.surfaces_rad,
            };
            err = a.error_angle_rad.to_degrees();
            max_thrust = max_thrust.max(s.thrust_n);
        }
        plant.step(controls, 1e-3).unwrap();
    }
    Run {
        speed_err_m_s: (plant.state.v_b.length() - vd).abs(),
        error_deg: err,
        max_thrust_n: max_thrust,
    }
}

#[test]
fn speed_law_reaches_the_desired_speed_in_level_flight() {
    let r = fly(30.0, 40.0, DQuat::IDENTITY, 20.0, LawOptions::QUATVO);
    assert!(r.speed_err_m_s < 0.2, "speed error {} m/s", r.speed_err_m_s);
    assert!(r.error_deg < 1.0, "attitude error {} deg", r.error_deg);
    assert!(r.max_thrust_n <= 250.0);
}

#[test]
fn attitude_law_turns_onto_a_new_heading_and_climb() {
    let q = DQuat::from_rotation_z(0.6) * DQuat::from_rotation_y(0.1);
    let r = fly(40.0, 40.0, q, 15.0, LawOptions::QUATVO);
    assert!(r.error_deg < 1.0, "attitude error {} deg", r.error_deg);
    assert!(r.speed_err_m_s < 0.5);
}

#[test]
fn attitude_law_reverses_heading_the_short_way() {
    // 170 deg of heading error: the hemisphere choice lets the law turn.
    let q = DQuat::from_rotation_z(170f64.to_radians());
    let r = fly(40.0, 40.0, q, 40.0, LawOptions::QUATVO);
    assert!(r.error_deg < 2.0, "attitude error {} deg", r.error_deg);
}

#[test]
fn bad_gains_are_typed_errors() {
    assert!(SpeedLaw::new(0.0, 2.0, 40.0, LawOptions::QUATVO).is_err());
    assert!(SpeedLaw::new(2.0, 2.0, f64::NAN, LawOptions::QUATVO).is_err());
    assert!(AttitudeLaw::new(2.0, -1.0, DVec3::ONE, LawOptions::QUATVO).is_err());
    assert!(AttitudeLaw::new(2.0, 2.0, DVec3::new(1.0, 0.0, 1.0), LawOptions::QUATVO).is_err());
}
