//! A short run of `cargo xtask fuzz` (the same code, 20,000 cases): no
//! panic, no non-finite output, no contract violation over the geometry and
//! the scenario loader. The oracle for the geometry contracts is parry3d's
//! ray cast.

#[path = "../../xtask/src/fuzz.rs"]
mod fuzz;

#[test]
fn a_short_fuzz_finds_no_panic_nan_or_violation() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap();
    let texts = fuzz::shipped_scenarios(root);
    assert!(texts.len() >= 8, "the shipped scenarios were not found");
    let f = fuzz::fuzz_cases(20_000, 7, &texts);
    assert_eq!(f.cases, 20_000);
    assert_eq!((f.panics, f.non_finite, f.violations), (0, 0, 0), "{f:?}");
}
