//! Run metrics and the `summary.json` schema: [`Metrics`], the observer of
//! a whole run, with one [`UavMetrics`] per UAV.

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

/// One UAV's line of `summary.json`'s `uavs`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UavSummary {
    /// Its name (`uav1` for the first).
    pub name: String,
    /// Time of arrival, s (null if it did not arrive).
    pub arrival_time_s: Option<f64>,
    /// Its smallest separation from any obstacle or other UAV, m (null if
    /// there is none).
    pub min_separation_m: Option<f64>,
    /// Whether that separation ever dropped below r_ps.
    pub conflict: bool,
    /// How often its avoidance mode switched on or off.
    pub mode_switches: u32,
    /// Whether every threat it was warned of could be kept beyond r_ps by
    /// some manoeuvre within its load-factor limit ([`crate::limit`]); null
    /// if it was never warned of one.
    pub avoidable: Option<bool>,
    /// The smallest best-possible miss over those threats, minus r_ps, m
    /// (negative: physically unavoidable by that much).
    pub avoidable_margin_m: Option<f64>,
    /// The largest bank angle |φ| it flew, degrees.
    pub max_bank_deg: f64,
    /// The largest sideslip |β| (relative to the air) it flew, degrees.
    pub max_beta_deg: f64,
}

/// The metrics of one run (`summary.json`). Every key is always present;
/// values that do not apply are `null`. The keys describe the first UAV,
/// but for `min_separation_m`, `min_separation_time_s`, `conflict` and
/// `first_conflict_time_s`, which are over every pair (UAV–obstacle and
/// UAV–UAV; with one UAV, its own), and `uavs` and `all_arrived`.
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
    /// Smallest separation over every pair, m (null without any pair).
    pub min_separation_m: Option<f64>,
    /// When it happened, s.
    pub min_separation_time_s: Option<f64>,
    /// r_ps, m.
    pub protected_radius_m: f64,
    /// Whether any pair's separation ever dropped below its protected
    /// radius (an obstacle's own, else r_ps).
    pub conflict: bool,
    /// First time any pair's separation dropped below r_ps, s.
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
    /// Whether every threat the first UAV was warned of was physically
    /// avoidable (see [`UavSummary::avoidable`]).
    pub avoidable: Option<bool>,
    /// Its margin, m (see [`UavSummary::avoidable_margin_m`]).
    pub avoidable_margin_m: Option<f64>,
    /// Every UAV, in file order (the first included).
    pub uavs: Vec<UavSummary>,
    /// Whether every UAV arrived.
    pub all_arrived: bool,
    /// The largest bank angle |φ| the first UAV flew (sampled every
    /// control period), degrees.
    pub max_bank_deg: f64,
    /// The largest sideslip |β| (relative to the air) it flew, degrees.
    pub max_beta_deg: f64,
    /// The wind used (null: still air).
    pub wind: Option<WindSummary>,
    /// The sensing used (null: the true states).
    pub sensing: Option<crate::SensingSpec>,
    /// With `[terrain]`: whether any UAV touched the ground (null without
    /// terrain).
    pub ground_collision: Option<bool>,
    /// With `[terrain]`: the smallest height above the ground of any UAV,
    /// m (null without terrain).
    pub min_height_m: Option<f64>,
    /// With bank-to-turn: the first UAV's bank limit, degrees (null
    /// without).
    pub bank_limit_deg: Option<f64>,
    /// The load factor of a level turn at that bank, 1/cos φ_max.
    pub bank_limit_load_factor: Option<f64>,
}

/// `summary.json`'s `wind`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WindSummary {
    /// Steady wind, NED, m/s.
    pub steady_n_m_s: [f64; 3],
    /// Turbulence intensity.
    pub turbulence: crate::Turbulence,
    /// Its seed.
    pub seed: u64,
}

fn wind_summary(w: &crate::WindSpec) -> Option<WindSummary> {
    (!w.is_calm()).then(|| WindSummary {
        steady_n_m_s: w.steady_n.to_array(),
        turbulence: w.turbulence,
        seed: w.seed,
    })
}

/// Attitude error below which the loop counts as re-converged, rad (2°).
pub const RECONVERGED_RAD: f64 = 2.0 * core::f64::consts::PI / 180.0;

/// One UAV's metrics, step by step, with memory that does not grow with
/// the duration (but for the avoidance intervals).
#[derive(Clone, Debug)]
pub struct UavMetrics {
    uav: usize,
    name: String,
    scenario: String,
    dt_s: f64,
    r_ps: f64,
    min_sep: Vec<f64>,
    min_sep_t: Vec<f64>,
    /// Smallest separation from each UAV (∞ for itself), m, and when.
    min_sep_uav: Vec<f64>,
    min_sep_uav_t: Vec<f64>,
    /// Whether the owning [`Metrics`] takes the UAV separations (each pair
    /// once per step, [`Pair`]) instead of this.
    pairs_elsewhere: bool,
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
    model: quatvo_dynamics::AircraftModel,
    /// Whether each obstacle, then each UAV, has been assessed.
    assessed: Vec<bool>,
    /// The smallest best-possible miss minus r_ps so far, m.
    margin: Option<f64>,
    /// The largest |φ| and |β| so far, rad.
    max_bank: f64,
    /// Plant steps per control period (the sampling of the two above).
    steps_per_control: u64,
    max_beta: f64,
    /// cos of `max_bank` and sin of `max_beta` (the tests that skip the
    /// inverse functions, [`UavMetrics::sample_angles`]).
    cos_max_bank: f64,
    sin_max_beta: f64,
    wind: Option<WindSummary>,
    sensing: Option<crate::SensingSpec>,
    /// The ground's NED z, m (with terrain).
    ground_z: Option<f64>,
    /// The smallest height above it so far, m.
    min_height: f64,
    bank_limit: Option<f64>,
}

impl UavMetrics {
    /// Metrics of UAV `uav` of `config`.
    #[must_use]
    pub fn new(config: &crate::SimConfig, uav: usize) -> Self {
        let n = config.obstacles().len();
        let m = config.uavs().len();
        let u = config.uavs().get(uav);
        Self {
            uav,
            name: u.map_or(String::new(), |u| u.spec().name.clone()),
            scenario: config.name().to_owned(),
            dt_s: config.time().spec.plant_step_s,
            r_ps: u.map_or(0.0, |u| u.guidance().protected_radius_m),
            min_sep: vec![f64::INFINITY; n],
            min_sep_t: vec![0.0; n],
            min_sep_uav: vec![f64::INFINITY; m],
            min_sep_uav_t: vec![0.0; m],
            pairs_elsewhere: false,
            model: config.uavs()[uav.min(m - 1)].model().clone(),
            assessed: vec![false; n + m],
            margin: None,
            max_bank: 0.0,
            steps_per_control: config.time().steps_per_control,
            max_beta: 0.0,
            cos_max_bank: 1.0,
            sin_max_beta: 0.0,
            wind: wind_summary(config.wind()),
            ground_z: u.and_then(|u| u.guidance().altitude_floor.map(|f| f.ground_z_m)),
            min_height: f64::INFINITY,
            bank_limit: u.and_then(|u| u.guidance().bank_to_turn.map(|b| b.max_bank_rad)),
            sensing: config.sensing().map(|(s, _)| *s),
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
        let overall = self.closest();
        Summary {
            scenario: self.scenario.clone(),
            outcome: if self.arrival.is_some() {
                Outcome::Arrived
            } else {
                Outcome::Timeout
            },
            sim_time_s: self.t_end,
            arrival_time_s: self.arrival,
            min_separation_m: overall.map(|(d, _)| d),
            min_separation_time_s: overall.map(|(_, t)| t),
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
            avoidable: self.margin.map(|m| m >= 0.0),
            avoidable_margin_m: self.margin,
            uavs: vec![self.line()],
            all_arrived: self.arrival.is_some(),
            max_bank_deg: self.max_bank.to_degrees(),
            max_beta_deg: self.max_beta.to_degrees(),
            wind: self.wind.clone(),
            sensing: self.sensing,
            ground_collision: self.ground_z.map(|_| self.min_height <= 0.0),
            min_height_m: self.ground_z.map(|_| self.min_height),
            bank_limit_deg: self.bank_limit.map(f64::to_degrees),
            bank_limit_load_factor: self.bank_limit.map(|b| 1.0 / b.cos()),
        }
    }

    /// Its line of `uavs`.
    #[must_use]
    pub fn line(&self) -> UavSummary {
        UavSummary {
            name: self.name.clone(),
            arrival_time_s: self.arrival,
            min_separation_m: self.closest().map(|(d, _)| d),
            conflict: self.first_conflict.is_some(),
            mode_switches: self.switches,
            avoidable: self.margin.map(|m| m >= 0.0),
            avoidable_margin_m: self.margin,
            max_bank_deg: self.max_bank.to_degrees(),
            max_beta_deg: self.max_beta.to_degrees(),
        }
    }

    /// At a warning (the avoidance mode just entered), the physical limit
    /// of every intruder not yet assessed that is on a conflict course
    /// (straight-line closest approach below r_ps).
    fn assess_threats(&mut self, v: &crate::StepView<'_>) {
        let (p, vel) = (v.state.p_n, v.state.v_n());
        let Ok(limits) = self.model.manoeuvre_limits(v.state.v_b.length()) else {
            return;
        };
        let r_ps = self.r_ps;
        let obstacles = v
            .obstacle_states
            .iter()
            .map(|s| Some((s.p_n, s.v_n, s.protected_radius_m.unwrap_or(r_ps))));
        let uavs = v.uav_positions_n.iter().zip(v.uav_velocities_n).enumerate();
        let uavs = uavs.map(|(j, (p, w))| {
            p.zip(*w)
                .filter(|_| j != self.uav)
                .map(|(p, w)| (p, w, r_ps))
        });
        for (k, other) in obstacles.chain(uavs).enumerate() {
            let Some((p_o, v_o, r)) = other else { continue };
            if self.assessed[k] || crate::limit::cpa_m(p, vel, p_o, v_o) >= r {
                continue;
            }
            self.assessed[k] = true;
            let m = crate::limit::best_miss_m(&limits, p, vel, p_o, v_o) - r;
            self.margin = Some(self.margin.map_or(m, |x| x.min(m)));
        }
    }

    /// The bank |φ| (of `euler_zyx`) and sideslip |β| (of `aero_angles`)
    /// into their maxima. Each inverse function is skipped when a test
    /// shows, with a margin of 10⁻⁹ rad, that its angle is below the
    /// maximum so far (so the maxima are the same, bit for bit):
    /// - φ = atan2(R₃₂, R₃₃) of the attitude matrix away from gimbal lock
    ///   (√(R₃₂² + R₃₃²) = cos θ > 10⁻³), and |φ| < M ⟺ cos φ > cos M; a
    ///   change of 10⁻⁹ in cos is one of at least 10⁻⁹ rad;
    /// - β = asin(v/V) and asin is increasing with slope ≥ 1, so
    ///   |v/V| < sin M − 10⁻⁹ gives |β| < M − 10⁻⁹.
    fn sample_angles(&mut self, v: &crate::StepView<'_>) {
        const MARGIN: f64 = 1e-9;
        let q = v.state.q_nb;
        let r32 = 2.0 * (q.y * q.z + q.w * q.x);
        let r33 = 1.0 - 2.0 * (q.x * q.x + q.y * q.y);
        let r = r32.hypot(r33);
        if !(r > 1e-3 && r33 / r > self.cos_max_bank + MARGIN) {
            let bank = quatvo_math::euler_zyx(q).roll_rad.abs();
            if bank > self.max_bank {
                self.max_bank = bank;
                self.cos_max_bank = bank.cos();
            }
        }
        let air = quatvo_dynamics::air_velocity_b(v.state, v.wind_n);
        if !((air.y / air.length()).abs() < self.sin_max_beta - MARGIN) {
            let beta = quatvo_math::aero_angles(air).beta_rad.abs();
            if beta > self.max_beta {
                self.max_beta = beta;
                self.sin_max_beta = beta.sin();
            }
        }
    }

    /// The smallest separation from any obstacle or UAV so far, m, and
    /// when, s (the earliest of equal ones; obstacles first).
    fn closest(&self) -> Option<(f64, f64)> {
        let obs = self.min_sep.iter().zip(&self.min_sep_t);
        let uav = self.min_sep_uav.iter().zip(&self.min_sep_uav_t);
        obs.chain(uav)
            .filter(|(d, _)| d.is_finite())
            .map(|(d, t)| (*d, *t))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)))
    }
}

impl crate::Observer for UavMetrics {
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
        if let Some(c) = v.command
            && c.t_s == t
            && c.reason == quatvo_guidance::ModeReason::Entered
        {
            self.assess_threats(v);
        }
        if let (Some(a), None, Some(last)) = (v.attitude, self.open_interval, self.intervals.last())
            && self.reconv.is_none()
            && a.error_angle_rad < RECONVERGED_RAD
        {
            self.reconv = Some(t - last[1]);
        }
        for (i, o) in v.obstacle_states.iter().enumerate() {
            let d = (v.state.p_n - o.p_n).length();
            if d < self.min_sep[i] {
                self.min_sep[i] = d;
                self.min_sep_t[i] = t;
            }
            let r = o.protected_radius_m.unwrap_or(self.r_ps);
            if d < r && self.first_conflict.is_none() {
                self.first_conflict = Some(t);
            }
        }
        if !self.pairs_elsewhere {
            for (j, p) in v.uav_positions_n.iter().enumerate() {
                let Some(p) = p.filter(|_| j != self.uav) else {
                    continue;
                };
                let d = (v.state.p_n - p).length();
                if d < self.min_sep_uav[j] {
                    self.min_sep_uav[j] = d;
                    self.min_sep_uav_t[j] = t;
                }
                if d < self.r_ps && self.first_conflict.is_none() {
                    self.first_conflict = Some(t);
                }
            }
        }
        if v.arrived && self.arrival.is_none() {
            self.arrival = Some(t);
        }
        // The largest bank and sideslip, sampled every control period (a
        // roll or β reached and left within one is not a manoeuvre).
        if v.step % self.steps_per_control == 0 || v.last {
            self.sample_angles(v);
        }
        if let Some(z) = self.ground_z {
            self.min_height = self.min_height.min(z - v.state.p_n.z);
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

/// One pair of UAVs (a < b): their smallest separation so far, m, and when,
/// s, and the first time it was below each one's r_ps, s.
#[derive(Clone, Copy, Debug)]
struct Pair {
    min_m: f64,
    min_t: f64,
    r_a: f64,
    r_b: f64,
    first_a: Option<f64>,
    first_b: Option<f64>,
}

impl Pair {
    /// Their separation `d_m` (m) at `t_s` (s), with the same tests as
    /// [`UavMetrics`] makes for each of the two.
    #[inline]
    fn note(&mut self, d_m: f64, t_s: f64) {
        if d_m < self.min_m {
            self.min_m = d_m;
            self.min_t = t_s;
        }
        if d_m < self.r_a && self.first_a.is_none() {
            self.first_a = Some(t_s);
        }
        if d_m < self.r_b && self.first_b.is_none() {
            self.first_b = Some(t_s);
        }
    }
}

/// The observer of a whole run: one [`UavMetrics`] per UAV, and the run's
/// [`Summary`]. The UAV separations are taken once per pair and step (a
/// UAV's own metrics would take each pair twice); every UAV's view of one
/// step holds the same positions and ‖a − b‖ = ‖b − a‖ bit for bit, so
/// the result is the same.
#[derive(Clone, Debug)]
pub struct Metrics {
    uavs: Vec<UavMetrics>,
    /// The pairs (0, 1), (0, 2), …, (1, 2), …, row by row.
    pairs: Vec<Pair>,
    /// The plant step whose pairs were last taken.
    pairs_step: Option<u64>,
}

impl Metrics {
    /// The metrics of every UAV of `config`.
    #[must_use]
    pub fn new(config: &crate::SimConfig) -> Self {
        let mut uavs: Vec<UavMetrics> = (0..config.uavs().len())
            .map(|i| UavMetrics::new(config, i))
            .collect();
        let mut pairs = Vec::new();
        for (a, m_a) in uavs.iter().enumerate() {
            pairs.extend(uavs[a + 1..].iter().map(|m_b| Pair {
                min_m: f64::INFINITY,
                min_t: 0.0,
                r_a: m_a.r_ps,
                r_b: m_b.r_ps,
                first_a: None,
                first_b: None,
            }));
        }
        for m in &mut uavs {
            m.pairs_elsewhere = true;
        }
        Self {
            uavs,
            pairs,
            pairs_step: None,
        }
    }

    /// Every pair of flying UAVs' separation at the step of `v`.
    fn take_pairs(&mut self, v: &crate::StepView<'_>) {
        let p = |i: usize| v.uav_positions_n.get(i).copied().flatten();
        let mut pairs = self.pairs.iter_mut();
        for a in 0..self.uavs.len() {
            let row = pairs.by_ref().take(self.uavs.len() - 1 - a);
            let Some(p_a) = p(a) else { continue };
            for (pair, b) in row.zip(a + 1..) {
                if let Some(p_b) = p(b) {
                    pair.note((p_a - p_b).length(), v.t_s);
                }
            }
        }
    }

    /// Each UAV's metrics, in file order, with its separations from the
    /// other UAVs filled in.
    #[must_use]
    pub fn uavs(&self) -> Vec<UavMetrics> {
        let mut uavs = self.uavs.clone();
        let mut pairs = self.pairs.iter();
        for a in 0..uavs.len() {
            for (pair, b) in pairs.by_ref().take(uavs.len() - 1 - a).zip(a + 1..) {
                for (i, j, first) in [(a, b, pair.first_a), (b, a, pair.first_b)] {
                    let m = &mut uavs[i];
                    m.min_sep_uav[j] = pair.min_m;
                    m.min_sep_uav_t[j] = pair.min_t;
                    m.first_conflict = match (m.first_conflict, first) {
                        (Some(x), Some(y)) => Some(x.min(y)),
                        (x, y) => x.or(y),
                    };
                }
            }
        }
        uavs
    }

    /// The summary so far (complete after the last step): the first UAV's,
    /// with the separation and conflict keys over every pair.
    #[must_use]
    pub fn summary(&self) -> Summary {
        let uavs = self.uavs();
        let mut s = uavs[0].summary();
        s.uavs = uavs.iter().map(UavMetrics::line).collect();
        s.all_arrived = uavs.iter().all(|u| u.arrival.is_some());
        let closest = uavs
            .iter()
            .filter_map(UavMetrics::closest)
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        s.min_separation_m = closest.map(|(d, _)| d);
        s.min_separation_time_s = closest.map(|(_, t)| t);
        s.first_conflict_time_s = uavs
            .iter()
            .filter_map(|u| u.first_conflict)
            .min_by(f64::total_cmp);
        s.conflict = s.first_conflict_time_s.is_some();
        s.sim_time_s = uavs.iter().map(|u| u.t_end).fold(0.0, f64::max);
        if s.min_height_m.is_some() {
            let h = self
                .uavs
                .iter()
                .map(|u| u.min_height)
                .fold(f64::INFINITY, f64::min);
            s.min_height_m = Some(h);
            s.ground_collision = Some(h <= 0.0);
        }
        s
    }
}

impl crate::Observer for Metrics {
    fn on_guidance(&mut self, uav: usize, g: &quatvo_guidance::GuidanceCommand) {
        if let Some(m) = self.uavs.get_mut(uav) {
            m.on_guidance(uav, g);
        }
    }

    fn on_step(&mut self, v: &crate::StepView<'_>) -> Result<(), crate::SimError> {
        if !self.pairs.is_empty() && self.pairs_step != Some(v.step) {
            self.pairs_step = Some(v.step);
            self.take_pairs(v);
        }
        match self.uavs.get_mut(v.uav) {
            Some(m) => m.on_step(v),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Observer, SimConfig, Simulation, StepView};

    /// The brute force: |φ| and |β| of every UAV at every control period
    /// (and the last step), by `euler_zyx` and `aero_angles` each time.
    struct EveryAngle {
        every: u64,
        max: Vec<(f64, f64)>,
    }

    impl Observer for EveryAngle {
        fn on_step(&mut self, v: &StepView<'_>) -> Result<(), crate::SimError> {
            if v.step % self.every == 0 || v.last {
                let bank = quatvo_math::euler_zyx(v.state.q_nb).roll_rad.abs();
                let air = quatvo_dynamics::air_velocity_b(v.state, v.wind_n);
                let beta = quatvo_math::aero_angles(air).beta_rad.abs();
                let m = &mut self.max[v.uav];
                *m = (m.0.max(bank), m.1.max(beta));
            }
            Ok(())
        }
    }

    /// An example scenario cut to its first 20 s, after `edit`.
    fn first_20_s(name: &str, edit: impl FnOnce(&mut crate::SimConfigBuilder)) -> SimConfig {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/examples/");
        let path = std::path::Path::new(dir).join(name);
        let mut b = SimConfig::from_path(&path).unwrap().to_builder();
        b.time.duration_s = b.time.duration_s.min(20.0);
        edit(&mut b);
        b.build().unwrap()
    }

    /// The largest bank and sideslip of the summary, whose inverse
    /// functions are skipped where a bound shows they cannot raise the
    /// maximum, equal the brute force's bit for bit: eight UAVs turning
    /// (20 s) and a head-on encounter in a crosswind (sideslip).
    #[test]
    fn max_bank_and_beta_equal_the_brute_force_bit_for_bit() {
        for name in ["eight-uavs-antipodal.toml", "head-on-crosswind.toml"] {
            let config = first_20_s(name, |_| {});
            let mut metrics = Metrics::new(&config);
            let mut brute = EveryAngle {
                every: config.time().steps_per_control,
                max: vec![(0.0, 0.0); config.uavs().len()],
            };
            Simulation::new(&config)
                .unwrap()
                .run_until(f64::INFINITY, &mut [&mut metrics, &mut brute])
                .unwrap();
            let lines = metrics.summary().uavs;
            for (line, (bank, beta)) in lines.iter().zip(&brute.max) {
                assert_eq!(line.max_bank_deg.to_bits(), bank.to_degrees().to_bits());
                assert_eq!(line.max_beta_deg.to_bits(), beta.to_degrees().to_bits());
                assert!(*bank > 0.05 && *beta > 1e-4, "{name}: {bank} {beta}");
            }
        }
    }

    /// The run's metrics take each UAV pair once per step; each UAV's own
    /// metrics (the brute force) take every pair from its side. Their
    /// summaries agree, every field bit for bit: eight UAVs (20 s), and two
    /// UAVs started 60 m apart with r_ps of 100 and 40 m (one is in
    /// conflict at once, the other not).
    #[test]
    fn pairs_taken_once_equal_each_uavs_own_separations() {
        for name in ["eight-uavs-antipodal.toml", "two-uavs-head-on.toml"] {
            let config = first_20_s(name, |b| {
                if b.uavs.len() == 2 {
                    b.uavs[1].initial.p_n =
                        b.uavs[0].initial.p_n + glam::DVec3::new(0.0, 60.0, 0.0);
                    b.uavs[1].guidance.protected_radius_m = 40.0;
                }
            });
            let mut metrics = Metrics::new(&config);
            let mut own: Vec<UavMetrics> = (0..config.uavs().len())
                .map(|i| UavMetrics::new(&config, i))
                .collect();
            let mut observers: Vec<&mut dyn Observer> = vec![&mut metrics];
            observers.extend(own.iter_mut().map(|m| m as &mut dyn Observer));
            Simulation::new(&config)
                .unwrap()
                .run_until(f64::INFINITY, &mut observers)
                .unwrap();
            let run = metrics.uavs();
            for (a, b) in run.iter().zip(&own) {
                assert_eq!(format!("{:?}", a.summary()), format!("{:?}", b.summary()));
            }
            let conflicts: Vec<bool> = own.iter().map(|m| m.first_conflict.is_some()).collect();
            if name.starts_with("two") {
                assert_eq!(conflicts, [true, false], "{name}");
            }
        }
    }
}
