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

/// The head-on example with `from` replaced by `to` (or `to` appended when
/// `from` is empty): the error, as a user sees it.
fn error_of(from: &str, to: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/examples/head-on.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = if from.is_empty() {
        format!("{text}\n{to}\n")
    } else {
        assert!(text.contains(from), "{from}");
        text.replacen(from, to, 1)
    };
    SimConfig::from_toml_str(&text, "bad.toml", path.parent())
        .unwrap_err()
        .to_string()
}

/// Each bad wind, sensing or manoeuvring-intruder value is rejected at
/// load with the key that holds it.
#[test]
fn new_keys_name_themselves_when_bad() {
    let obstacle = "[[obstacles]]\nposition = [1800.0, 0.0, -100.0]\nvelocity = [-20.0, 0.0, 0.0]";
    let cases = [
        (
            obstacle,
            "[[obstacles]]\nposition = [1.0, 0.0, 0.0]\nwaypoints = [[0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0]]",
            "obstacles[0].position",
        ),
        (
            obstacle,
            "[[obstacles]]\nwaypoints = [[0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]",
            "obstacles[0].waypoints",
        ),
        (
            obstacle,
            "[[obstacles]]\nwaypoints = [[0.0, 0.0, 0.0, 0.0], [10.0, 100.0, 0.0, 0.0], [20.0, 100.0, 100.0, 0.0]]\nturn_rate_deg_s = 0.5",
            "obstacles[0].turn_rate_deg_s",
        ),
        (
            obstacle,
            "[[obstacles]]\ntrack = \"no-such-file.csv\"",
            "obstacles[0].track",
        ),
        (
            obstacle,
            "[[obstacles]]\nposition = [1.0, 0.0, 0.0]\nvelocity = [1.0, 0.0, 0.0]\nturn_rate_deg_s = 3.0",
            "obstacles[0].turn_rate_deg_s",
        ),
        ("", "[wind]\nsteady = [0.0, 1e9, 0.0]", "wind.steady"),
        ("", "[wind]\nturbulence = \"hurricane\"", "turbulence"),
        (
            "",
            "[sensing]\nposition_sigma = -1.0",
            "sensing.position_sigma",
        ),
        ("", "[sensing]\nperiod = 0.0005", "sensing.period"),
        ("", "[sensing]\nlatency = 1e9", "sensing.latency"),
        ("", "[sensing]\nrange = 0.0", "sensing.range"),
        (
            "",
            "[sensing]\nfilter_accel_sigma = 0.0",
            "sensing.filter_accel_sigma",
        ),
    ];
    let many = format!("planes_deg = [{}]", vec!["1.0"; 33].join(", "));
    let too_many = [(
        "planes_deg = [0.0, 45.0, -45.0, 90.0]",
        many.as_str(),
        "avoidance.planes_deg",
    )];
    for (from, to, key) in cases.into_iter().chain(too_many) {
        let e = error_of(from, to);
        assert!(
            e.contains(key) && e.contains("bad.toml"),
            "`{key}` not in: {e}"
        );
    }
}

#[test]
fn the_default_scenario_is_the_head_on_example_without_its_obstacle() {
    // The oracle is the shipped file: ScenarioFile::default() documents
    // itself as head-on.toml without its obstacle.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/examples/head-on.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut file = ScenarioFile::from_toml_str(&text, "head-on.toml").unwrap();
    file.obstacles.clear();
    let d = ScenarioFile {
        name: file.name.clone(),
        description: file.description.clone(),
        ..ScenarioFile::default()
    };
    assert_eq!(d, file);
}
