//! Run metrics and the `summary.json` schema.

use serde::Serialize;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Came within Λ of the destination.
    Arrived,
    /// Reached the time limit.
    Timeout,
}

/// The metrics of one run (`summary.json`). Every key is always present;
/// values that do not apply are `null`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// How the run ended.
    pub outcome: Outcome,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Time of arrival (‖e‖ ≤ Λ), s: the paper's "flight time".
    pub arrival_time_s: Option<f64>,
    /// Smallest separation from any obstacle, m (null without obstacles).
    pub min_separation_m: Option<f64>,
    /// When it happened, s.
    pub min_separation_time_s: Option<f64>,
    /// r_ps, m.
    pub protected_radius_m: f64,
    /// Whether the separation ever dropped below r_ps.
    pub conflict: bool,
    /// First time the separation dropped below r_ps, s.
    pub first_conflict_time_s: Option<f64>,
    /// Avoidance-mode intervals, [[start, end], …], s.
    pub avoidance_intervals_s: Vec<[f64; 2]>,
    /// Time from the end of the last avoidance interval until the attitude
    /// error first falls below 2°, s (null if no avoidance or never).
    pub reconvergence_time_s: Option<f64>,
    /// Largest applied thrust, N.
    pub max_thrust_n: f64,
    /// Largest applied surface deflection, degrees.
    pub max_abs_deflection_deg: f64,
    /// Time with any command clipped at a limit, s.
    pub saturated_time_s: f64,
    /// Time with the thrust command clipped, s.
    pub thrust_saturated_time_s: f64,
    /// Time with some surface command clipped, s.
    pub surface_saturated_time_s: f64,
    /// Separation at each obstacle's closest approach, m.
    pub min_separation_per_obstacle_m: Vec<f64>,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
}
