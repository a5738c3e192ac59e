//! Run metrics: [`Metrics`], the observer of a whole run, with one
//! [`UavMetrics`] per UAV. A UAV's metrics are made of small observers,
//! each usable alone: [`Separation`], [`ThreatLimit`], [`Saturation`],
//! [`ModeSwitches`] and [`AttitudeExtremes`]; their parts make up the
//! [`Summary`] (`summary.json`).

pub use crate::attitude_extremes::AttitudeExtremes;
pub use crate::mode_switches::{ModeSwitches, RECONVERGED_RAD};
pub use crate::saturation::Saturation;
use crate::separation::PairSeparation;
pub use crate::separation::Separation;
pub use crate::summary::{Outcome, Summary, UavSummary, WindSummary};
pub use crate::threat_limit::ThreatLimit;
pub use crate::volumes::VolumeLosses;
use crate::{Observer, SimConfig, SimError, StepView};
use quatvo_guidance::GuidanceCommand;

/// One UAV's metrics, step by step, with memory that does not grow with
/// the duration (but for the avoidance intervals): its parts, and the
/// run's facts that the summary echoes.
#[derive(Clone, Debug)]
pub struct UavMetrics {
    uav: usize,
    name: String,
    scenario: String,
    arrival_s: Option<f64>,
    t_end_s: f64,
    wind: Option<WindSummary>,
    sensing: Option<crate::SensingSpec>,
    bank_limit_rad: Option<f64>,
    separation: Separation,
    threats: ThreatLimit,
    saturation: Saturation,
    modes: ModeSwitches,
    attitude: AttitudeExtremes,
    volumes: VolumeLosses,
}

impl UavMetrics {
    /// Metrics of UAV `uav` of `config`.
    #[must_use]
    pub fn new(config: &SimConfig, uav: usize) -> Self {
        let u = config.uavs().get(uav);
        Self {
            uav,
            name: u.map_or(String::new(), |u| u.spec().name.clone()),
            scenario: config.name().to_owned(),
            arrival_s: None,
            t_end_s: 0.0,
            wind: crate::summary::wind_summary(config.wind()),
            sensing: config.sensing().map(|(s, _)| *s),
            bank_limit_rad: u.and_then(|u| u.guidance().bank_to_turn.map(|b| b.max_bank_rad)),
            separation: Separation::new(config, uav),
            threats: ThreatLimit::new(config, uav),
            saturation: Saturation::new(config, uav),
            modes: ModeSwitches::new(uav),
            attitude: AttitudeExtremes::new(config, uav),
            volumes: VolumeLosses::new(config, uav),
        }
    }

    /// Its separations.
    #[must_use]
    pub fn separation(&self) -> &Separation {
        &self.separation
    }

    /// Its threats against the physical limit.
    #[must_use]
    pub fn threats(&self) -> &ThreatLimit {
        &self.threats
    }

    /// Its actuator use.
    #[must_use]
    pub fn saturation(&self) -> &Saturation {
        &self.saturation
    }

    /// Its avoidance mode over time.
    #[must_use]
    pub fn modes(&self) -> &ModeSwitches {
        &self.modes
    }

    /// Its largest bank and sideslip.
    #[must_use]
    pub fn attitude(&self) -> &AttitudeExtremes {
        &self.attitude
    }

    /// Its losses of the field's volumes (NMAC, DAA well clear).
    #[must_use]
    pub fn volumes(&self) -> &VolumeLosses {
        &self.volumes
    }

    /// The summary so far (complete after the last step).
    #[must_use]
    pub fn summary(&self) -> Summary {
        let overall = self.separation.closest();
        let [saturated, thrust, surfaces] = self.saturation.clipped_s();
        let height = self.separation.min_height_m();
        Summary {
            quatvo_version: crate::QUATVO_VERSION,
            schema_version: crate::SCHEMA_VERSION,
            scenario: self.scenario.clone(),
            outcome: if self.arrival_s.is_some() {
                Outcome::Arrived
            } else {
                Outcome::Timeout
            },
            sim_time_s: self.t_end_s,
            arrival_time_s: self.arrival_s,
            min_separation_m: overall.map(|(d, _)| d),
            min_separation_time_s: overall.map(|(_, t)| t),
            protected_radius_m: self.separation.protected_radius_m(),
            conflict: self.separation.first_conflict_s().is_some(),
            first_conflict_time_s: self.separation.first_conflict_s(),
            avoidance_intervals_s: self.modes.intervals_s(),
            reconvergence_time_s: self.modes.reconvergence_s(),
            max_thrust_n: self.saturation.max_thrust_n(),
            max_abs_deflection_deg: self.saturation.max_deflection_rad().to_degrees(),
            saturated_time_s: saturated,
            thrust_saturated_time_s: thrust,
            surface_saturated_time_s: surfaces,
            min_separation_per_obstacle_m: self.separation.per_obstacle_m().to_vec(),
            mode_switches: self.modes.count(),
            avoidable: self.threats.avoidable(),
            avoidable_margin_m: self.threats.margin_m(),
            uavs: vec![self.line()],
            all_arrived: self.arrival_s.is_some(),
            max_bank_deg: self.attitude.max_bank_rad().to_degrees(),
            max_beta_deg: self.attitude.max_beta_rad().to_degrees(),
            wind: self.wind.clone(),
            sensing: self.sensing,
            ground_collision: height.map(|h| h <= 0.0),
            min_height_m: height,
            bank_limit_deg: self.bank_limit_rad.map(f64::to_degrees),
            bank_limit_load_factor: self.bank_limit_rad.map(|b| 1.0 / b.cos()),
            nmac: self.volumes.nmac(),
            lowc: self.volumes.lowc(),
            lowc_time_s: self.volumes.lowc_time_s(),
            first_lowc_time_s: self.volumes.first_lowc_s(),
        }
    }

    /// Its line of `uavs`.
    #[must_use]
    pub fn line(&self) -> UavSummary {
        UavSummary {
            name: self.name.clone(),
            arrival_time_s: self.arrival_s,
            min_separation_m: self.separation.closest().map(|(d, _)| d),
            conflict: self.separation.first_conflict_s().is_some(),
            mode_switches: self.modes.count(),
            avoidable: self.threats.avoidable(),
            avoidable_margin_m: self.threats.margin_m(),
            max_bank_deg: self.attitude.max_bank_rad().to_degrees(),
            max_beta_deg: self.attitude.max_beta_rad().to_degrees(),
            nmac: self.volumes.nmac(),
            lowc: self.volumes.lowc(),
            lowc_time_s: self.volumes.lowc_time_s(),
        }
    }
}

impl Observer for UavMetrics {
    fn on_guidance(&mut self, uav: usize, g: &GuidanceCommand) {
        self.modes.on_guidance(uav, g);
    }

    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav != self.uav {
            return Ok(());
        }
        self.threats.on_step(v)?;
        self.modes.on_step(v)?;
        self.separation.on_step(v)?;
        self.attitude.on_step(v)?;
        self.saturation.on_step(v)?;
        self.volumes.on_step(v)?;
        if v.arrived && self.arrival_s.is_none() {
            self.arrival_s = Some(v.t_s);
        }
        self.t_end_s = v.t_s;
        Ok(())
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
    pairs: Vec<PairSeparation>,
    /// The plant step whose pairs were last taken.
    pairs_step: Option<u64>,
    /// The field's volumes, every UAV's (one `[separation]` per run), for
    /// the pairs' NMAC and loss of well clear.
    volumes: crate::FieldVolumes,
}

impl Metrics {
    /// The metrics of every UAV of `config`.
    #[must_use]
    pub fn new(config: &SimConfig) -> Self {
        let mut uavs: Vec<UavMetrics> = (0..config.uavs().len())
            .map(|i| UavMetrics::new(config, i))
            .collect();
        let mut pairs = Vec::new();
        for (a, m_a) in uavs.iter().enumerate() {
            let r_a = m_a.separation.protected_radius_m();
            pairs.extend(
                uavs[a + 1..]
                    .iter()
                    .map(|m_b| PairSeparation::new(r_a, m_b.separation.protected_radius_m())),
            );
        }
        for m in &mut uavs {
            m.separation.take_pairs_elsewhere();
            m.volumes.take_pairs_elsewhere();
        }
        Self {
            uavs,
            pairs,
            pairs_step: None,
            volumes: *config.volumes(),
        }
    }

    /// Every pair of flying UAVs' separation at the step of `v`, and their
    /// NMAC and loss of well clear, handed to both UAVs' [`VolumeLosses`].
    fn take_pairs(&mut self, v: &StepView<'_>) {
        // The stepper gives a flying UAV both (a hand-built view without a
        // velocity has that UAV's separations, not its volumes).
        let p = |i: usize| v.uav_positions_n.get(i).copied().flatten();
        let w = |i: usize| v.uav_velocities_n.get(i).copied().flatten();
        let n = self.uavs.len();
        let mut pairs = self.pairs.iter_mut();
        for a in 0..n {
            let row = pairs.by_ref().take(n - 1 - a);
            let Some(p_a) = p(a) else { continue };
            for (pair, b) in row.zip(a + 1..) {
                let Some(p_b) = p(b) else { continue };
                let s = p_a - p_b;
                pair.note(s.length(), v.t_s);
                if let (Some(w_a), Some(w_b)) = (w(a), w(b)) {
                    let (nmac, lost) = (self.volumes.nmac(s), self.volumes.lowc(s, w_a - w_b));
                    self.uavs[a].volumes.note_pair(nmac, lost);
                    self.uavs[b].volumes.note_pair(nmac, lost);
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
                uavs[a].separation.take_pair(b, pair, pair.first_a_s);
                uavs[b].separation.take_pair(a, pair, pair.first_b_s);
            }
        }
        uavs
    }

    /// With terrain, UAV `uav`'s own smallest height above the ground so
    /// far, m (the summary's `min_height_m` is over every UAV); `None`
    /// without terrain or for no such UAV.
    #[must_use]
    pub fn min_height_m(&self, uav: usize) -> Option<f64> {
        self.uavs.get(uav)?.separation.min_height_m()
    }

    /// The summary so far (complete after the last step): the first UAV's,
    /// with the separation and conflict keys over every pair.
    #[must_use]
    pub fn summary(&self) -> Summary {
        let uavs = self.uavs();
        let mut s = uavs[0].summary();
        s.uavs = uavs.iter().map(UavMetrics::line).collect();
        s.all_arrived = uavs.iter().all(|u| u.arrival_s.is_some());
        let closest = uavs
            .iter()
            .filter_map(|u| u.separation.closest())
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        s.min_separation_m = closest.map(|(d, _)| d);
        s.min_separation_time_s = closest.map(|(_, t)| t);
        s.first_conflict_time_s = uavs
            .iter()
            .filter_map(|u| u.separation.first_conflict_s())
            .min_by(f64::total_cmp);
        s.conflict = s.first_conflict_time_s.is_some();
        s.sim_time_s = uavs.iter().map(|u| u.t_end_s).fold(0.0, f64::max);
        if s.min_height_m.is_some() {
            let h = self
                .uavs
                .iter()
                .filter_map(|u| u.separation.min_height_m())
                .fold(f64::INFINITY, f64::min);
            s.min_height_m = Some(h);
            s.ground_collision = Some(h <= 0.0);
        }
        s
    }
}

impl Observer for Metrics {
    fn on_guidance(&mut self, uav: usize, g: &GuidanceCommand) {
        if let Some(m) = self.uavs.get_mut(uav) {
            m.on_guidance(uav, g);
        }
    }

    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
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
