//! Helpers shared by the cross-crate tests: the shipped scenarios, by path
//! under `scenarios/`, and the generator's check of a drawn encounter.
#![allow(dead_code)] // not every helper is used by every build of the tests

use quatvo_io::ScenarioFile;
use std::path::{Path, PathBuf};

/// `scenarios/<rel>`.
pub fn scenario_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(rel)
}

/// The parsed (not yet validated) file `scenarios/<rel>`.
pub fn load_raw(rel: &str) -> ScenarioFile {
    let text = std::fs::read_to_string(scenario_path(rel)).unwrap();
    toml::from_str(&text).unwrap()
}

/// The primer's check of a generator: the unequipped arm's horizontal
/// closest approach `o` is the drawn horizontal miss of `d`, and the
/// vertical separation there the drawn vertical miss, within 1 m; the
/// message, prefixed by `at`, gives both.
pub fn assert_meets_draw(
    at: &str,
    d: &quatvo_campaign::Draw,
    o: &quatvo_campaign::encounter::Outcome,
) -> String {
    let at = format!(
        "{at}: drawn h {:.2} v {:.2}; measured h {:.2} v {:.2}",
        d.horizontal_miss_m, d.vertical_miss_m, o.min_horizontal_m, o.vertical_at_horizontal_cpa_m
    );
    assert!(
        (o.min_horizontal_m - d.horizontal_miss_m).abs() < 1.0,
        "{at}"
    );
    assert!(
        (o.vertical_at_horizontal_cpa_m - d.vertical_miss_m).abs() < 1.0,
        "{at}"
    );
    at
}
