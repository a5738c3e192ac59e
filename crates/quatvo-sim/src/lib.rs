//! `quatvo-sim`: the closed loop and its edges.
//!
//! **Owns:** the scenario-file schema and its validation ([`scenario`]), the
//! closed loop at three rates (plant RK4 step, control period, guidance
//! period τ; [`run`]), constant-velocity obstacles, the recorder
//! ([`record`]), the metrics ([`Summary`]) and atomic output files
//! ([`output`]), and, with the default `plots` feature, SVG plots of runs
//! laid out like the paper's figures (`plot`).
//!
//! **Knows nothing about:** command lines.
//!
//! **Invariants:**
//! - Time is `k · plant_step` (no accumulated rounding); control runs every
//!   whole number of plant steps and guidance every whole number of control
//!   periods, both from t = 0.
//! - Measurements are exact (Assumption 3).
//! - A run ends on arrival (‖p − p_d‖ ≤ Λ, checked every plant step), at the
//!   time limit, or with an error that names the time and the variable when
//!   the state stops being finite. Output files never hold NaN and are
//!   written atomically.

pub mod closed_loop;
mod error;
pub mod metrics;
pub mod output;
#[cfg(feature = "plots")]
pub mod plot;
pub mod record;
pub mod scenario;

pub use closed_loop::{RECONVERGED_RAD, RunResult, obstacles_at, run, run_with};
pub use error::SimError;
pub use metrics::{Outcome, Summary};
pub use scenario::{CommandHold, Scenario, ScenarioFile};
