//! Physics tests of the plant: trim holds, conservation laws, free fall,
//! quaternion norm and the surface sign conventions. Expected values come
//! from the laws named in each test, not from recorded runs.

use glam::{DQuat, DVec3};
use quatvo_dynamics::{
    AircraftModel, AircraftParams, AircraftState, Controls, ModelOptions, Plant, rk4_step, trim,
};

fn paper_uav() -> AircraftModel {
    AircraftModel::new(AircraftParams::builtin("paper-uav").unwrap())
}

#[test]
fn trimmed_level_flight_holds_speed_and_altitude_for_20_s() {
    let model = paper_uav();
    let t = trim(&model, 40.0, 0.0).unwrap();
    let mut plant = Plant::new(model, t.state(DVec3::new(0.0, 0.0, -100.0), 0.3));
    let (mut dv, mut dh) = (0.0_f64, 0.0_f64);
    for _ in 0..20_000 {
        plant.step(t.controls, 1e-3).unwrap();
        dv = dv.max((plant.state.v_b.length() - 40.0).abs());
        dh = dh.max((plant.state.p_n.z + 100.0).abs());
    }
    assert!(dv < 0.1, "speed drifted by {dv} m/s");
    assert!(dh < 0.5, "altitude drifted by {dh} m");
}

#[test]
fn trim_at_40_m_s_is_plausible_and_inside_limits() {
    let model = paper_uav();
    let t = trim(&model, 40.0, 0.0).unwrap();
    // Lift balances weight: C_L = 2mg/(rho V^2 S) at small alpha.
    let p = &model.params;
    let cl = 2.0 * p.mass.mass_kg * p.environment.gravity_m_s2
        / (p.environment.air_density_kg_m3 * 1600.0 * p.geometry.wing_area_m2);
    let alpha_lin = (cl - p.aero.c_lift_0) / p.aero.c_lift_alpha;
    assert!(
        (t.alpha_rad - alpha_lin).abs() < 0.01,
        "alpha {} vs {}",
        t.alpha_rad,
        alpha_lin
    );
    assert!(t.controls.thrust_n > 0.0 && t.controls.thrust_n < 250.0);
    assert!(t.controls.surfaces_rad.y.abs() < 15f64.to_radians());
}

#[test]
fn trim_too_slow_is_a_typed_error() {
    let model = paper_uav();
    assert!(trim(&model, 5.0, 0.0).is_err());
    assert!(trim(&model, f64::NAN, 0.0).is_err());
}

fn vacuum(gravity: bool) -> AircraftModel {
    paper_uav().with_options(ModelOptions {
        aerodynamics: false,
        gravity,
    })
}

#[test]
fn torque_free_spin_conserves_angular_momentum_and_energy() {
    let model = vacuum(false);
    let j = model.inertia();
    let x0 = AircraftState {
        p_n: DVec3::ZERO,
        v_b: DVec3::new(3.0, -1.0, 0.5),
        q_nb: DQuat::from_axis_angle(DVec3::new(0.2, 1.0, -0.4).normalize(), 0.7),
        w_b: DVec3::new(1.5, -0.8, 2.2),
    };
    let h = |x: &AircraftState| x.q_nb * (j * x.w_b);
    let e = |x: &AircraftState| 0.5 * x.w_b.dot(j * x.w_b);
    let (h0, e0) = (h(&x0), e(&x0));
    let mut x = x0;
    for _ in 0..10_000 {
        x = rk4_step(&model, &x, &Controls::default(), 1e-3).unwrap();
    }
    assert!(
        (h(&x) - h0).length() / h0.length() < 1e-9,
        "H drift {}",
        (h(&x) - h0).length() / h0.length()
    );
    assert!(
        (e(&x) - e0).abs() / e0 < 1e-9,
        "E drift {}",
        (e(&x) - e0).abs() / e0
    );
    // Linear momentum in n: constant inertial velocity.
    assert!((x.v_n() - x0.v_n()).length() < 1e-9);
}

#[test]
fn free_fall_matches_half_g_t_squared() {
    let model = vacuum(true);
    let g = model.params.environment.gravity_m_s2;
    let mut x = AircraftState {
        p_n: DVec3::new(0.0, 0.0, -1000.0),
        v_b: DVec3::ZERO,
        q_nb: DQuat::from_rotation_z(0.4) * DQuat::from_rotation_y(0.3),
        w_b: DVec3::ZERO,
    };
    for _ in 0..5000 {
        x = rk4_step(&model, &x, &Controls::default(), 1e-3).unwrap();
    }
    let drop = x.p_n.z + 1000.0;
    assert!((drop - 0.5 * g * 25.0).abs() < 1e-9, "fell {drop} m");
    assert!(x.p_n.x.abs() < 1e-9 && x.p_n.y.abs() < 1e-9);
}

#[test]
fn quaternion_norm_stays_one() {
    let model = vacuum(false);
    let mut x = AircraftState {
        p_n: DVec3::ZERO,
        v_b: DVec3::ZERO,
        q_nb: DQuat::IDENTITY,
        w_b: DVec3::new(4.0, -3.0, 6.0),
    };
    for _ in 0..5000 {
        x = rk4_step(&model, &x, &Controls::default(), 1e-3).unwrap();
        assert!((x.q_nb.length() - 1.0).abs() < 1e-12);
    }
}

/// Body rates after 0.2 s with one surface deflected by +5 deg from trim.
fn response_to(surface: usize) -> DVec3 {
    let model = paper_uav();
    let t = trim(&model, 40.0, 0.0).unwrap();
    let mut plant = Plant::new(model, t.state(DVec3::new(0.0, 0.0, -100.0), 0.0));
    let mut cmd = t.controls;
    cmd.surfaces_rad[surface] += 5f64.to_radians();
    for _ in 0..200 {
        plant.step(cmd, 1e-3).unwrap();
    }
    plant.state.w_b
}

#[test]
fn positive_elevator_pitches_nose_down() {
    assert!(response_to(1).y < -0.05);
}

#[test]
fn positive_aileron_rolls_right_wing_down() {
    assert!(response_to(0).x > 0.05);
}

#[test]
fn positive_rudder_yaws_nose_left() {
    assert!(response_to(2).z < -0.01);
}

#[test]
fn plant_saturates_and_reports() {
    let model = paper_uav();
    let t = trim(&model, 40.0, 0.0).unwrap();
    let mut plant = Plant::new(model, t.state(DVec3::ZERO, 0.0));
    let r = plant
        .step(
            Controls {
                thrust_n: 400.0,
                surfaces_rad: DVec3::new(0.0, -1.0, 0.1),
            },
            1e-3,
        )
        .unwrap();
    assert_eq!(r.applied.thrust_n, 250.0);
    assert!((r.applied.surfaces_rad.y + 15f64.to_radians()).abs() < 1e-15);
    assert!(r.saturation.thrust && r.saturation.surfaces == [false, true, false]);
    let r = plant
        .step(
            Controls {
                thrust_n: -3.0,
                surfaces_rad: DVec3::ZERO,
            },
            1e-3,
        )
        .unwrap();
    assert!(r.applied.thrust_n == 0.0 && r.saturation.thrust);
}

#[test]
fn non_finite_input_and_bad_step_are_errors() {
    let model = paper_uav();
    let t = trim(&model, 40.0, 0.0).unwrap();
    let mut plant = Plant::new(model, t.state(DVec3::ZERO, 0.0));
    let before = plant.state;
    let e = plant
        .step(
            Controls {
                thrust_n: f64::NAN,
                surfaces_rad: DVec3::ZERO,
            },
            1e-3,
        )
        .unwrap_err();
    assert!(e.to_string().contains("thrust"));
    assert!(plant.step(t.controls, 0.0).is_err());
    assert!(plant.step(t.controls, f64::INFINITY).is_err());
    assert_eq!(plant.state, before);
}

#[test]
fn control_forces_are_off_by_default_and_follow_the_set_when_on() {
    let model = paper_uav();
    let v_b = DVec3::new(40.0, 0.0, 0.0);
    let u2 = DVec3::new(0.0, 0.1, 0.0);
    assert_eq!(model.control_force_b(v_b, u2), DVec3::ZERO);
    let mut p = AircraftParams::builtin("paper-uav").unwrap();
    p.aero.control_forces = true;
    let on = AircraftModel::new(p);
    // At alpha = 0 the elevator's lift q̄S·C_Lδe·δe acts along −z_b.
    let qs = on.dynamic_pressure(v_b) * on.params.geometry.wing_area_m2;
    let want_z = -qs * on.params.aero.c_lift_delta_e * 0.1;
    let f = on.control_force_b(v_b, u2);
    assert!((f.z - want_z).abs() < 1e-12 * qs, "{} vs {want_z}", f.z);
    assert!(f.x.abs() < 1e-12 * qs && f.y.abs() < 1e-12 * qs);
}

#[test]
fn lift_blending_matches_beard_mclain_eq_4_10() {
    // σ(α) = (1 + e^{−M(α−α0)} + e^{M(α+α0)}) / ((1 + e^{−M(α−α0)})(1 + e^{M(α+α0)}))
    let model = paper_uav();
    let a = model.params.aero;
    for alpha in [-1.2, -0.5, -0.2, 0.0, 0.1, 0.3, 0.45, 0.47, 0.5, 0.8, 1.5] {
        let (m, a0) = (a.stall_blend_per_rad, a.stall_alpha_rad);
        let (x, y) = ((-m * (alpha - a0)).exp(), (m * (alpha + a0)).exp());
        let sigma = (1.0 + x + y) / ((1.0 + x) * (1.0 + y));
        let flat = 2.0 * f64::signum(alpha) * alpha.sin().powi(2) * alpha.cos();
        let want = (1.0 - sigma) * (a.c_lift_0 + a.c_lift_alpha * alpha) + sigma * flat;
        assert!(
            (model.lift_coefficient(alpha) - want).abs() < 1e-12,
            "alpha {alpha}"
        );
    }
}

#[test]
fn control_moment_equals_the_effectiveness_matrix_times_u2() {
    let model = paper_uav();
    let v_b = DVec3::new(42.0, 1.5, 3.0);
    let u2 = DVec3::new(0.05, -0.1, 0.2);
    let pt = model.aero_point(v_b);
    let direct = model.control_moment_at(&pt, u2);
    let via_a = model.control_effectiveness(v_b) * u2;
    assert!((direct - via_a).length() <= 1e-12 * via_a.length());
}
