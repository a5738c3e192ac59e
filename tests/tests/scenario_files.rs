//! Scenario files serialise: every shipped scenario, written back with
//! `ScenarioFile::to_toml_string`, parses to the same file and builds the
//! same configuration. The oracle is the original parse of the file.

use quatvo_sim::{ScenarioFile, SimConfig};
use std::path::Path;

fn shipped() -> Vec<std::path::PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut out = Vec::new();
    for sub in ["paper", "examples"] {
        for e in std::fs::read_dir(root.join(sub)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn every_shipped_scenario_round_trips_through_toml() {
    let files = shipped();
    assert!(files.len() >= 10, "{files:?}");
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.display().to_string();
        let parsed = ScenarioFile::from_toml_str(&text, &name).unwrap();
        let written = parsed.to_toml_string().unwrap();
        let again = ScenarioFile::from_toml_str(&written, &name).unwrap();
        assert_eq!(parsed, again, "{name}");
        let a = SimConfig::from_file(&parsed, &name, path.parent()).unwrap();
        let b = SimConfig::from_file(&again, &name, path.parent()).unwrap();
        assert_eq!(a.to_builder(), b.to_builder(), "{name}");
    }
}

#[test]
fn an_override_is_validated_again() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/examples/head-on.toml");
    let config = SimConfig::from_path(&path).unwrap();
    let mut b = config.to_builder();
    b.uavs[0].guidance.safe_distance_m = 10.0; // below r_ps = 100 m
    let e = b.build().unwrap_err().to_string();
    assert!(e.contains("avoidance.safe_distance"), "{e}");
    let twin = config.without_avoidance().unwrap();
    assert!(!twin.ownship().guidance().avoidance_enabled);
    assert!(
        config.ownship().guidance().avoidance_enabled,
        "the original is unchanged"
    );
}
