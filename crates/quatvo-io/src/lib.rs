//! `quatvo-io`: the files of quatvo, above the I/O-free core.
//!
//! **Owns:** the scenario file's schema with its defaults ([`ScenarioFile`],
//! the typed API a file, a Python dict or code fills) and its conversion to
//! the core's [`quatvo_sim::SimConfigBuilder`] ([`scenario`]); loading a
//! configuration from a path or text ([`LoadScenario`]); the keys renamed
//! in 0.1 ([`renamed`]); recorded tracks; reading user files within their
//! bounds ([`input`]); the `.daa` format and WGS-84 ([`daa`],
//! [`geodesy`]); the CSV streams of a run ([`csv_observe`]); output folders
//! written as one set ([`output`], [`atomic`]); and, with the default
//! `plots` feature, SVG plots of runs laid out like the paper's figures
//! (`plot`).
//!
//! **Knows nothing about:** command lines, campaigns and the closed loop's
//! insides: it builds a configuration, hands it to `quatvo-sim`, and writes
//! what its observers saw.
//!
//! **Invariants:**
//! - Every user file is read through [`input`]: size caps, regular files
//!   only, and paths kept within the folder of the file that names them.
//! - Every error names the file and the key path (serde's, or the one the
//!   validating crate's check names).
//! - An output folder is replaced as one set, never half-written; outputs
//!   never hold NaN (an empty CSV field where a value does not apply).
//!
//! ```
//! use quatvo_io::LoadScenario as _;
//! use quatvo_sim::{SimConfig, run};
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/examples/head-on.toml");
//! let config = SimConfig::from_path(std::path::Path::new(path)).unwrap();
//! let result = run(&config).unwrap();
//! assert!(result.summary.min_separation_m.unwrap() > result.summary.protected_radius_m);
//! ```
//!
//! The schema is the builder, with no file: the defaults are the head-on
//! example without its intruder, and an intruder is one line.
//!
//! ```
//! use quatvo_io::scenario::{AvoidanceSection, ObstacleSection};
//! use quatvo_io::{LoadScenario as _, ScenarioFile};
//! use quatvo_sim::{SimConfig, run};
//! let scenario = ScenarioFile {
//!     name: "in-code".into(),
//!     obstacles: vec![ObstacleSection::constant([1800.0, 0.0, -100.0], [-20.0, 0.0, 0.0])],
//!     avoidance: AvoidanceSection { lookahead_time_s: 30.0, ..Default::default() },
//!     ..Default::default()
//! };
//! let config = SimConfig::from_file(&scenario, "in-code", None).unwrap();
//! let result = run(&config).unwrap();
//! assert!(result.summary.min_separation_m.unwrap() > result.summary.protected_radius_m);
//! ```

pub mod atomic;
pub mod csv_observe;
pub mod daa;
pub mod geodesy;
pub mod input;
pub mod output;
#[cfg(feature = "plots")]
pub mod plot;
pub mod renamed;
pub mod scenario;

pub use scenario::{LoadScenario, ScenarioFile};
