//! A short run of `cargo xtask fuzz` (the same code, 20,000 cases): no
//! panic, no non-finite output, no contract violation over the geometry and
//! the loaders of scenario, campaign and `.daa` files. The oracle for the geometry contracts is parry3d's
//! ray cast.

#[path = "../../xtask/lab/src/fuzz.rs"]
mod fuzz;

#[test]
fn a_short_fuzz_finds_no_panic_nan_or_violation() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap();
    let corpus = fuzz::shipped(root);
    assert!(
        corpus.scenarios.len() >= 8,
        "the shipped scenarios were not found"
    );
    assert!(!corpus.campaigns.is_empty() && corpus.daas.len() >= 2);
    let f = fuzz::fuzz_cases(20_000, 7, &corpus);
    assert_eq!(f.cases, 20_000);
    assert_eq!((f.panics, f.non_finite, f.violations), (0, 0, 0), "{f:?}");
}
