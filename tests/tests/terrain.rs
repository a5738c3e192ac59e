//! Flat ground (`[terrain]`): the altitude floor keeps a UAV whose goal lies
//! under the ground above it, and summary.json says whether it touched the
//! ground and how low it came. The oracle is the geometry of the ground
//! plane: height = ground altitude's z − z.

use crate::common::load_raw;
use quatvo_io::LoadScenario as _;
use quatvo_io::scenario::TerrainSection;
use quatvo_sim::{SimConfig, run};

fn dive(floor_height: f64) -> quatvo_sim::RunResult {
    let mut raw = load_raw("examples/no-obstacle.toml");
    // The goal 50 m under the ground, 1.5 km ahead.
    raw.goal.position_n_m = [1500.0, 0.0, 50.0];
    raw.time.duration_s = 60.0;
    raw.terrain = Some(TerrainSection {
        ground_altitude_m: 0.0,
        floor_height_m: floor_height,
        floor_climb_deg_per_m: 0.5,
        floor_horizon_s: 25.0,
    });
    run(&SimConfig::from_file(&raw, "dive", None).unwrap()).unwrap()
}

#[test]
fn the_floor_keeps_a_uav_off_the_ground_and_the_summary_says_how_low() {
    let floored = dive(30.0);
    let s = &floored.summary;
    let lowest = floored
        .records
        .iter()
        .map(|r| -r.p_n.z)
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "floor 30 m: min height {:?}, lowest record {lowest:.2} m",
        s.min_height_m
    );
    assert_eq!(s.ground_collision, Some(false));
    let h = s.min_height_m.unwrap();
    assert!(h > 0.0 && h <= lowest + 1e-9, "{h} vs {lowest}");
    // Without a floor above the ground, the dive reaches it.
    let bare = dive(0.0);
    assert_eq!(
        bare.summary.ground_collision,
        Some(true),
        "{:?}",
        bare.summary.min_height_m
    );
    assert!(bare.summary.min_height_m.unwrap() <= 0.0);
}

#[test]
fn without_terrain_the_ground_keys_are_null() {
    let raw = load_raw("examples/no-obstacle.toml");
    let mut raw = raw;
    raw.time.duration_s = 5.0;
    let r = run(&SimConfig::from_file(&raw, "flat", None).unwrap()).unwrap();
    assert_eq!(r.summary.ground_collision, None);
    assert_eq!(r.summary.min_height_m, None);
}
