//! Aircraft files: the shipped files load, and each kind of bad file gets an
//! error that names the field and the problem.

use quatvo_dynamics::{AircraftParams, BUILTIN_AIRCRAFT, DynamicsError};

const GOOD: &str = include_str!("../../../scenarios/aircraft/paper-uav.toml");

fn err(text: &str) -> String {
    AircraftParams::from_toml_str(text, "test.toml")
        .unwrap_err()
        .to_string()
}

/// Oracle: the published Aerosonde set (Beard & McLain, *Small Unmanned
/// Aircraft*, 2012, Appendix E: m = 13.5 kg, S = 0.55 m², b = 2.8956 m,
/// c = 0.18994 m, Jx = 0.8244, Jy = 1.135, Jz = 1.759, Jxz = 0.1204 kg m²),
/// scaled to the paper's m = 20.64 kg at constant wing loading (areas × k,
/// lengths × √k, inertias × k², k = 20.64/13.5), and the paper's limits.
#[test]
fn paper_uav_is_the_published_aerosonde_scaled_to_20_64_kg() {
    assert!(BUILTIN_AIRCRAFT.iter().any(|(n, _)| *n == "paper-uav"));
    let p = AircraftParams::builtin("paper-uav").unwrap();
    let k: f64 = 20.64 / 13.5;
    let close = |got: f64, want: f64, what: &str| {
        assert!(
            (got - want).abs() <= 5e-6 * want.abs().max(1.0),
            "{what}: {got} vs {want}"
        );
    };
    close(p.mass.mass_kg, 20.64, "mass");
    close(p.geometry.wing_area_m2, 0.55 * k, "S");
    close(p.geometry.span_m, 2.8956 * k.sqrt(), "b");
    close(p.geometry.chord_m, 0.18994 * k.sqrt(), "c");
    let j = p.mass.inertia_kg_m2;
    close(j[0][0], 0.8244 * k * k, "Jx");
    close(j[1][1], 1.135 * k * k, "Jy");
    close(j[2][2], 1.759 * k * k, "Jz");
    close(-j[0][2], 0.1204 * k * k, "Jxz");
    close(p.limits.max_thrust_n, 250.0, "paper §6 thrust limit");
    close(
        p.limits.max_deflection_rad,
        15f64.to_radians(),
        "paper §6 deflection limit",
    );
    let a = AircraftParams::builtin("aerosonde").unwrap();
    close(a.aero.c_drag_0, 0.0437, "the set's C_Dp");
    close(a.aero.c_m_delta_e, -0.5, "C_m_delta_e");
}

#[test]
fn unknown_model_lists_known_ones() {
    let e = AircraftParams::builtin("cessna").unwrap_err();
    assert!(matches!(e, DynamicsError::UnknownModel { .. }));
    assert!(e.to_string().contains("paper-uav"));
}

#[test]
fn unknown_key_is_named() {
    let e = err(&GOOD.replace("[geometry]", "[geometry]\nwingspan = 3.0"));
    assert!(e.contains("test.toml") && e.contains("wingspan"), "{e}");
}

#[test]
fn missing_key_is_named() {
    let e = err(&GOOD.replace("chord_m = 0.234857", ""));
    assert!(e.contains("chord_m"), "{e}");
}

#[test]
fn negative_mass_is_named() {
    let e = err(&GOOD.replace("mass_kg = 20.64", "mass_kg = -1.0"));
    assert!(e.contains("mass.mass_kg") && e.contains("positive"), "{e}");
}

#[test]
fn nan_is_named() {
    let e = err(&GOOD.replace("c_m_alpha = -0.38", "c_m_alpha = nan"));
    assert!(e.contains("aero.c_m_alpha") && e.contains("finite"), "{e}");
}

#[test]
fn asymmetric_inertia_is_rejected() {
    let e = err(&GOOD.replace("[[1.927036, 0.0, -0.281435]", "[[1.927036, 0.5, -0.281435]"));
    assert!(
        e.contains("inertia_kg_m2") && e.contains("symmetric"),
        "{e}"
    );
}

#[test]
fn indefinite_inertia_is_rejected() {
    let e = err(&GOOD.replace("[0.0, 2.653064, 0.0]", "[0.0, -2.653064, 0.0]"));
    assert!(
        e.contains("inertia_kg_m2") && e.contains("positive-definite"),
        "{e}"
    );
}

#[test]
fn zero_area_is_rejected() {
    let e = err(&GOOD.replace("wing_area_m2 = 0.840889", "wing_area_m2 = 0.0"));
    assert!(e.contains("geometry.wing_area_m2"), "{e}");
}
