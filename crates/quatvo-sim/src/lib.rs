//! `quatvo-sim`: the closed loop and its edges.
//!
//! **Owns:** the validated configuration ([`SimConfig`], built only by
//! [`SimConfigBuilder::build`]), the scenario-file schema and the one table
//! that maps parameters to file keys ([`scenario`]), the closed loop as a
//! stepper ([`Simulation`]) for any number of UAVs with any number of
//! [`Observer`]s, the obstacles' true motion ([`ObstacleTrack::at`]), the
//! recorder and CSV streams ([`observe`], [`record`]), the metrics
//! ([`Metrics`], [`Summary`]), output folders written as one set
//! ([`output`]), and, with the default `plots` feature, SVG plots of runs
//! laid out like the paper's figures (`plot`).
//!
//! **Knows nothing about:** command lines.
//!
//! **Invariants:**
//! - Time is `k · plant_step` (no accumulated rounding); control runs every
//!   whole number of plant steps and guidance every whole number of control
//!   periods, both from t = 0. A run has at most [`MAX_PLANT_STEPS`] steps.
//! - Each parameter is validated once, by the crate that defines it; only
//!   this crate names file keys.
//! - Measurements are exact (Assumption 3); the guidance sees only
//!   kinematics.
//! - A run ends on arrival (‖p − p_d‖ ≤ Λ, checked every plant step), at the
//!   duration, or with an error that names the time and the variable when
//!   the state stops being finite. Outputs never hold NaN; an output folder
//!   is replaced as one set.
//!
//! A scenario can come from a file, as below, or be built in code from
//! [`ScenarioFile::default`] (its documentation flies one without any
//! file). Every user file is read through [`input`]: size caps, regular
//! files only, and paths kept within the folder of the file that names
//! them.
//!
//! ```
//! use quatvo_sim::{SimConfig, run};
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/examples/head-on.toml");
//! let config = SimConfig::from_path(std::path::Path::new(path)).unwrap();
//! let result = run(&config).unwrap();
//! assert!(result.summary.min_separation_m.unwrap() > result.summary.protected_radius_m);
//! ```

pub mod analysis;
pub mod atomic;
mod attitude_extremes;
pub mod config;
pub mod daa;
mod error;
pub mod geodesy;
pub mod input;
pub mod limit;
pub mod metrics;
mod mode_switches;
pub mod observe;
pub mod obstacle;
pub mod output;
#[cfg(feature = "plots")]
pub mod plot;
pub mod record;
pub mod renamed;
mod saturation;
pub mod scenario;
pub mod sensing;
mod separation;
pub mod stepper;
mod summary;
mod threat_limit;
pub mod wind;

pub use config::{
    CommandHold, FIRST_UAV_NAME, Gains, MAX_PLANT_STEPS, SimConfig, SimConfigBuilder, TimeConfig,
    TimeSpec, UavConfig, UavSpec,
};
pub use error::SimError;
pub use metrics::{Metrics, Outcome, RECONVERGED_RAD, Summary, UavMetrics, UavSummary};
pub use observe::{RunResult, run, run_with};
pub use obstacle::{MAX_PATH_SAMPLES, MAX_SPEED_M_S, Motion, ObstacleTrack, TrackError};
pub use scenario::ScenarioFile;
pub use sensing::{SensingSpec, Sensor, TrackFilter};
pub use stepper::{Observer, Simulation, StepView, Stop};
pub use wind::{Dryden, DrydenParams, Turbulence, WindSpec};
