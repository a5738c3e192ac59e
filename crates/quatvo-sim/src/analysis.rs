//! Figures computed from a run's records after the fact: how a manoeuvre
//! was flown (load factor, roll, a pinned rudder) and how close the first
//! pass came to the goal.

use crate::record::Record;
use glam::DVec3;

/// What a turn towards a goal cost, from the records.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurnFigures {
    /// The first local minimum of the distance to the goal, m.
    pub first_pass_miss_m: f64,
    /// Peak load factor n = |a − g|/g, with a from central differences of
    /// v^n over neighbouring records (so it depends on the record interval).
    pub peak_load_factor: f64,
    /// Largest |roll|, degrees.
    pub max_roll_deg: f64,
    /// Share of records with the rudder command clipped.
    pub rudder_clipped_share: f64,
}

/// [`TurnFigures`] of `records` flying to `goal_n` (NED, m) with gravity
/// `g_m_s2` (down).
#[must_use]
pub fn turn_figures(records: &[Record], goal_n: DVec3, g_m_s2: f64) -> TurnFigures {
    let d: Vec<f64> = records.iter().map(|r| (r.p_n - goal_n).length()).collect();
    let first_pass_miss_m = d
        .windows(3)
        .find(|w| w[1] <= w[0] && w[1] < w[2])
        .map_or_else(|| d.last().copied().unwrap_or(f64::NAN), |w| w[1]);
    let g = DVec3::new(0.0, 0.0, g_m_s2);
    let peak_load_factor = records
        .windows(3)
        .map(|w| {
            let a = (w[2].v_n - w[0].v_n) / (w[2].t_s - w[0].t_s);
            (a - g).length() / g_m_s2
        })
        .fold(0.0, f64::max);
    let max_roll_deg = records
        .iter()
        .map(|r| r.euler_rad.x.abs().to_degrees())
        .fold(0.0, f64::max);
    let pinned = records.iter().filter(|r| r.saturated[3]).count() as f64;
    TurnFigures {
        first_pass_miss_m,
        peak_load_factor,
        max_roll_deg,
        rudder_clipped_share: pinned / records.len().max(1) as f64,
    }
}
