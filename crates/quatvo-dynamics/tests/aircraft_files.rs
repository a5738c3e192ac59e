//! Aircraft files: the shipped files load, and each kind of bad file gets an
//! error that names the field and the problem.

use quatvo_dynamics::{AircraftParams, BUILTIN_AIRCRAFT, DynamicsError};

const GOOD: &str = include_str!("../../../scenarios/aircraft/paper-uav.toml");

fn err(text: &str) -> String {
    AircraftParams::from_toml_str(text, "test.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn builtins_load_and_match_their_files() {
    for (name, _) in BUILTIN_AIRCRAFT {
        let p = AircraftParams::builtin(name).unwrap();
        assert_eq!(p.name, *name);
        let path = format!(
            "{}/../../scenarios/aircraft/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        assert_eq!(AircraftParams::from_path(path.as_ref()).unwrap(), p);
    }
    let p = AircraftParams::builtin("paper-uav").unwrap();
    assert_eq!(p.mass.mass_kg, 20.64);
    assert!((p.limits.max_deflection_rad - 15f64.to_radians()).abs() < 1e-15);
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

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let e = AircraftParams::from_path("/nonexistent/plane.toml".as_ref()).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/plane.toml"));
}
