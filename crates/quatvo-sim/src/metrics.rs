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
    /// How often the avoidance mode switched on or off.
    pub mode_switches: u32,
}

/// Attitude error below which the loop counts as re-converged, rad (2°).
pub const RECONVERGED_RAD: f64 = 2.0 * core::f64::consts::PI / 180.0;

/// The observer that computes one UAV's [`Summary`], step by step, with
/// memory that does not grow with the duration (but for the avoidance
/// intervals).
#[derive(Clone, Debug)]
pub struct Metrics {
    uav: usize,
    scenario: String,
    dt_s: f64,
    r_ps: f64,
    min_sep: Vec<f64>,
    min_sep_t: Vec<f64>,
    first_conflict: Option<f64>,
    intervals: Vec<[f64; 2]>,
    open_interval: Option<f64>,
    reconv: Option<f64>,
    max_thrust: f64,
    max_defl: f64,
    sat: [f64; 3],
    switches: u32,
    was_avoiding: bool,
    arrival: Option<f64>,
    t_end: f64,
}

impl Metrics {
    /// Metrics of UAV `uav` of `config`.
    #[must_use]
    pub fn new(config: &crate::SimConfig, uav: usize) -> Self {
        let n = config.obstacles().len();
        let r_ps = config
            .uavs()
            .get(uav)
            .map_or(0.0, |u| u.guidance().protected_radius_m);
        Self {
            uav,
            scenario: config.name().to_owned(),
            dt_s: config.time().spec.plant_step_s,
            r_ps,
            min_sep: vec![f64::INFINITY; n],
            min_sep_t: vec![0.0; n],
            first_conflict: None,
            intervals: Vec::new(),
            open_interval: None,
            reconv: None,
            max_thrust: 0.0,
            max_defl: 0.0,
            sat: [0.0; 3],
            switches: 0,
            was_avoiding: false,
            arrival: None,
            t_end: 0.0,
        }
    }

    /// The summary so far (complete after the last step).
    #[must_use]
    pub fn summary(&self) -> Summary {
        let mut intervals = self.intervals.clone();
        if let Some(start) = self.open_interval {
            intervals.push([start, self.t_end]);
        }
        let overall = self
            .min_sep
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, d)| d.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1));
        Summary {
            scenario: self.scenario.clone(),
            outcome: if self.arrival.is_some() {
                Outcome::Arrived
            } else {
                Outcome::Timeout
            },
            sim_time_s: self.t_end,
            arrival_time_s: self.arrival,
            min_separation_m: overall.map(|(_, d)| d),
            min_separation_time_s: overall.map(|(i, _)| self.min_sep_t[i]),
            protected_radius_m: self.r_ps,
            conflict: self.first_conflict.is_some(),
            first_conflict_time_s: self.first_conflict,
            avoidance_intervals_s: intervals,
            reconvergence_time_s: self.reconv,
            max_thrust_n: self.max_thrust,
            max_abs_deflection_deg: self.max_defl.to_degrees(),
            saturated_time_s: self.sat[0],
            thrust_saturated_time_s: self.sat[1],
            surface_saturated_time_s: self.sat[2],
            min_separation_per_obstacle_m: self.min_sep.clone(),
            mode_switches: self.switches,
        }
    }
}

impl crate::Observer for Metrics {
    fn on_guidance(&mut self, uav: usize, g: &quatvo_guidance::GuidanceCommand) {
        if uav != self.uav {
            return;
        }
        if g.avoiding != self.was_avoiding {
            self.switches += 1;
            self.was_avoiding = g.avoiding;
        }
        match (self.open_interval, g.avoiding) {
            (None, true) => self.open_interval = Some(g.t_s),
            (Some(start), false) => {
                self.intervals.push([start, g.t_s]);
                self.open_interval = None;
                self.reconv = None;
            }
            _ => {}
        }
    }

    fn on_step(&mut self, v: &crate::StepView<'_>) -> Result<(), crate::SimError> {
        if v.uav != self.uav {
            return Ok(());
        }
        let t = v.t_s;
        if let (Some(a), None, Some(last)) = (v.attitude, self.open_interval, self.intervals.last())
            && self.reconv.is_none()
            && a.error_angle_rad < RECONVERGED_RAD
        {
            self.reconv = Some(t - last[1]);
        }
        for (i, o) in v.obstacles.iter().enumerate() {
            let d = (v.state.p_n - o.at(t).p_n).length();
            if d < self.min_sep[i] {
                self.min_sep[i] = d;
                self.min_sep_t[i] = t;
            }
            if d < self.r_ps && self.first_conflict.is_none() {
                self.first_conflict = Some(t);
            }
        }
        if v.arrived && self.arrival.is_none() {
            self.arrival = Some(t);
        }
        self.t_end = t;
        if v.last {
            return Ok(());
        }
        let applied = &v.applied.applied;
        self.max_thrust = self.max_thrust.max(applied.thrust_n);
        self.max_defl = self.max_defl.max(applied.surfaces_rad.abs().max_element());
        let s = &v.applied.saturation;
        let surf = s.surfaces.iter().any(|c| *c);
        for (acc, on) in self.sat.iter_mut().zip([s.thrust || surf, s.thrust, surf]) {
            if on {
                *acc += self.dt_s;
            }
        }
        Ok(())
    }
}
