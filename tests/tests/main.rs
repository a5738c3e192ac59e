//! The cross-crate integration, property and tidy tests of quatvo, as one
//! test binary: each file of this folder is a module, so the workspace's
//! crates are linked into one test executable instead of one per file (the
//! cold build's link time: docs/performance.md).

mod airspace;
mod avoiding_intruders;
mod bad_input;
mod campaign;
mod closed_loop;
mod co_flying;
mod common;
mod daa;
mod excursions;
mod field_volumes;
mod fuzz_short;
mod layering;
mod manoeuvring;
mod math_properties;
mod observers;
mod physical_limit;
mod protected_volume;
mod renamed_keys;
mod scenario_files;
mod sensing;
mod several_uavs;
mod table;
mod terrain;
mod third_subtask;
mod tidy;
mod vertical_plane;
mod volume_decision;
mod wind;
