//! Helpers shared by the cross-crate tests: the shipped scenarios, by path
//! under `scenarios/`.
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
