//! The keys renamed in 0.1 to carry their units: a file written with the
//! old names (as every shipped file was before, text kept here as the
//! oracle) loads to the same configuration with one warning per old key;
//! giving both names is refused; no shipped file uses an old name.

use quatvo_io::LoadScenario as _;
use quatvo_io::ScenarioFile;
use quatvo_sim::{SimConfig, SimError};
use std::path::Path;

/// A scenario in the 0.0 key names: every renamed table once, one further
/// UAV as inline tables, and an obstacle of each kind that was renamed.
const OLD: &str = r#"
name = "old-names"
[time]
duration = 20.0
plant_step = 0.001
control_period = 0.01
guidance_period = 0.5
record_interval = 0.1
[aircraft]
model = "paper-uav"
position = [0.0, 0.0, -100.0]
velocity_body = [40.0, 0.0, 0.0]
attitude = [1.0, 0.0, 0.0, 0.0]
body_rates = [0.0, 0.0, 0.0]
[goal]
position = [3000.0, 0.0, -100.0]
arrival_radius = 5.0
speed = 40.0
[avoidance]
enabled = true
protected_radius = 100.0
safe_distance = 500.0
lambda_star_deg = 90.0
alpha_max_deg = 90.0
planes_deg = [0.0]
plane_mode = "updated"
lookahead_time = 20.0
[guidance]
heading_time = 3.0
[terrain]
ground_altitude = 0.0
floor_height = 25.0
[control]
k1 = 2.0
k2 = 2.0
kappa1 = 2.0
kappa2 = 2.0
ks = [2.0, 2.0, 2.0]
max_thrust = 250.0
max_deflection_deg = 15.0
[sensing]
position_sigma = 5.0
velocity_sigma = 1.0
range = 3000.0
period = 0.5
latency = 0.1
filter_accel_sigma = 3.0
[wind]
steady = [0.0, 4.0, 0.0]
[[uavs]]
name = "uav2"
aircraft = { model = "paper-uav", position = [3000.0, 0.0, -100.0], velocity_body = [40.0, 0.0, 0.0], attitude = [0.0, 0.0, 0.0, 1.0], body_rates = [0.0, 0.0, 0.0] }
goal = { position = [0.0, 0.0, -100.0], arrival_radius = 5.0, speed = 40.0 }
[[obstacles]]
position = [1800.0, 0.0, -100.0]
velocity = [-20.0, 0.0, 0.0]
protected_radius = 80.0
[[obstacles]]
waypoints = [[0.0, 2000.0, 500.0, -100.0], [30.0, 2000.0, -500.0, -100.0]]
"#;

/// The same scenario in the new names, written by hand.
const NEW: &str = r#"
name = "old-names"
[time]
duration_s = 20.0
plant_step_s = 0.001
control_period_s = 0.01
guidance_period_s = 0.5
record_interval_s = 0.1
[aircraft]
model = "paper-uav"
position_n_m = [0.0, 0.0, -100.0]
velocity_b_m_s = [40.0, 0.0, 0.0]
attitude = [1.0, 0.0, 0.0, 0.0]
rates_b_rad_s = [0.0, 0.0, 0.0]
[goal]
position_n_m = [3000.0, 0.0, -100.0]
arrival_radius_m = 5.0
speed_m_s = 40.0
[avoidance]
enabled = true
protected_radius_m = 100.0
safe_distance_m = 500.0
lambda_star_deg = 90.0
alpha_max_deg = 90.0
planes_deg = [0.0]
plane_mode = "updated"
lookahead_time_s = 20.0
[guidance]
heading_time_s = 3.0
[terrain]
ground_altitude_m = 0.0
floor_height_m = 25.0
[control]
k1 = 2.0
k2 = 2.0
kappa1 = 2.0
kappa2 = 2.0
ks = [2.0, 2.0, 2.0]
max_thrust_n = 250.0
max_deflection_deg = 15.0
[sensing]
position_sigma_m = 5.0
velocity_sigma_m_s = 1.0
range_m = 3000.0
period_s = 0.5
latency_s = 0.1
filter_accel_sigma_m_s2 = 3.0
[wind]
steady_n_m_s = [0.0, 4.0, 0.0]
[[uavs]]
name = "uav2"
aircraft = { model = "paper-uav", position_n_m = [3000.0, 0.0, -100.0], velocity_b_m_s = [40.0, 0.0, 0.0], attitude = [0.0, 0.0, 0.0, 1.0], rates_b_rad_s = [0.0, 0.0, 0.0] }
goal = { position_n_m = [0.0, 0.0, -100.0], arrival_radius_m = 5.0, speed_m_s = 40.0 }
[[obstacles]]
position_n_m = [1800.0, 0.0, -100.0]
velocity_n_m_s = [-20.0, 0.0, 0.0]
protected_radius_m = 80.0
[[obstacles]]
waypoints_s_m = [[0.0, 2000.0, 500.0, -100.0], [30.0, 2000.0, -500.0, -100.0]]
"#;

#[test]
fn a_file_in_the_old_key_names_loads_to_the_hand_renamed_file_with_a_warning_per_key() {
    let old = ScenarioFile::parse(OLD, "old.toml").unwrap();
    let new = ScenarioFile::parse(NEW, "new.toml").unwrap();
    assert_eq!(old.scenario, new.scenario);
    assert!(new.renamed.is_empty());
    // Every old key of the oracle text once: 29 in tables (counted by
    // hand: time 5, aircraft 3, goal 3, avoidance 3, guidance 1, terrain 2,
    // control 1, sensing 6, wind 1, obstacles 3 + 1) and 6 in the further
    // UAV's inline tables.
    assert_eq!(old.renamed.len(), 35);
    let first = &old.renamed[0];
    assert_eq!(
        (first.old.as_str(), first.new.as_str()),
        ("time.duration", "time.duration_s")
    );
    let uav = old
        .renamed
        .iter()
        .find(|r| r.old == "uavs[0].goal.speed")
        .unwrap();
    assert_eq!(uav.new, "uavs[0].goal.speed_m_s");
    let obstacle = old
        .renamed
        .iter()
        .find(|r| r.old == "obstacles[1].waypoints")
        .unwrap();
    assert_eq!(obstacle.new, "obstacles[1].waypoints_s_m");
    assert!(
        first
            .to_string()
            .contains("`time.duration` is now `time.duration_s`")
    );
    // The configuration carries them for the CLI and Python to show.
    let config = SimConfig::from_toml_str(OLD, "old.toml", None).unwrap();
    assert_eq!(config.renamed_keys(), old.renamed.as_slice());
}

#[test]
fn giving_a_key_under_both_names_is_refused_naming_the_old_one() {
    let both = NEW.replace(
        "speed_m_s = 40.0\n[avoidance]",
        "speed_m_s = 40.0\nspeed = 40.0\n[avoidance]",
    );
    match ScenarioFile::parse(&both, "both.toml") {
        Err(SimError::Invalid { key, problem, .. }) => {
            assert_eq!(key, "goal.speed");
            assert!(problem.contains("`goal.speed_m_s`"), "{problem}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_track_with_the_old_header_loads_the_same_samples_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let samples = "0.0,2200.0,0.0,-100.0\n60.0,-200.0,0.0,-100.0\n";
    std::fs::write(
        dir.path().join("old.csv"),
        format!("t_s,n_m,e_m,d_m\n{samples}"),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("new.csv"),
        format!("t_s,x_n_m,y_n_m,z_n_m\n{samples}"),
    )
    .unwrap();
    let with = |csv: &str| {
        let text = NEW.split("[[obstacles]]").next().unwrap().to_owned()
            + &format!("[[obstacles]]\ntrack = \"{csv}\"\n");
        SimConfig::from_toml_str(&text, "t.toml", Some(dir.path())).unwrap()
    };
    let (old, new) = (with("old.csv"), with("new.csv"));
    assert_eq!(old.obstacles(), new.obstacles());
    assert!(new.renamed_keys().is_empty());
    assert_eq!(old.renamed_keys().len(), 1);
    assert_eq!(old.renamed_keys()[0].new, "t_s,x_n_m,y_n_m,z_n_m");
}

#[test]
fn no_shipped_scenario_uses_an_old_key_name() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut n = 0;
    for dir in ["examples", "paper", "campaigns"] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            let text = std::fs::read_to_string(&p).unwrap();
            if p.extension().is_some_and(|x| x == "toml") && text.contains("[time]") {
                let c = SimConfig::from_path(&p).unwrap();
                assert!(
                    c.renamed_keys().is_empty(),
                    "{}: {:?}",
                    p.display(),
                    c.renamed_keys()
                );
                n += 1;
            }
        }
    }
    assert!(n >= 24, "{n}");
}
