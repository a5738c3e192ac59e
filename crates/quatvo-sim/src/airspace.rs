//! An airspace: flights spawned by a [`TrafficSpec`] into a sector, each a
//! UAV of one template (aircraft, laws, guidance, rates, wind), flown in
//! parallel ([`Airspace::run`]), with the field's counts: conflicts,
//! losses of separation and their events, the cost in path and time.
//!
//! **Invariants:**
//! - Every flight steps from the previous snapshot (every flight's state
//!   at t): the guidance of one reads no state another has already moved,
//!   so the result is the same bit for bit whatever the thread count.
//! - A flight's threats are the flights within its threat gate
//!   ([`quatvo_guidance::threat_range_m`]), in id order; the broad phase
//!   ([`crate::broad_phase::Grid`]) only finds them faster, and
//!   [`BroadPhase::AllPairs`] is the reference it must equal.
//! - Spawns happen at guidance steps; a flight enters only where no flight
//!   is inside the separation cylinder around its entry point, else it
//!   waits (and is counted as delayed).
//! - Rows reach the observers as flights and events end: memory holds the
//!   flights aloft, not the flights flown.

use crate::broad_phase::Grid;
use crate::error::SimError;
use crate::flight::{AirspaceObserver, Flight, FlightEnd};
use crate::stepper::{UavLoop, fail, uav_as_intruder};
use crate::traffic::{SpawnClearance, SpawnRequest, TrafficSpec};
use crate::{FieldVolumes, SimConfig, TimeConfig, UavConfig, UavSpec, WindSpec};
use glam::{DQuat, DVec3};
use quatvo_dynamics::AircraftState;
use quatvo_guidance::mvp::detect;
use quatvo_guidance::{GuidanceConfig, ObstacleState, VelocitySource, threat_range_m};
use std::collections::VecDeque;
use std::sync::Arc;

/// The most flights aloft at once.
pub const MAX_ALOFT: usize = 20_000;

/// How each flight's candidate threats and the pairs the metrics need are
/// found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BroadPhase {
    /// A uniform grid (about linear in the flights at a fixed density).
    #[default]
    Grid,
    /// Every pair: the reference the grid must equal bit for bit.
    AllPairs,
}

/// Makes a flight's avoidance velocity source (a baseline such as ORCA)
/// from its guidance configuration.
pub type SourceFactory = Arc<dyn Fn(&GuidanceConfig) -> Box<dyn VelocitySource> + Send + Sync>;

/// What an airspace run counts, beyond its rows.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AirspaceCounts {
    /// Flights asked for within the duration.
    pub requested: u64,
    /// Flights that entered.
    pub spawned: u64,
    /// Flights that waited at least one guidance period for a clear entry.
    pub delayed: u64,
    /// Flights still waiting when the run ended.
    pub never_spawned: u64,
    /// The summed wait of the delayed flights, s.
    pub delay_s: f64,
    /// Flights that arrived, left at the edge, were aloft at the end.
    pub arrived: u64,
    /// Flights that left the sector short of their destination.
    pub left_at_edge: u64,
    /// Flights aloft when the duration ran out.
    pub aloft_at_end: u64,
    /// Summed flight time, s.
    pub flight_time_s: f64,
    /// Conflicts: pairs that became predicted to lose separation within
    /// the look-ahead (counted when a pair enters that state).
    pub conflicts: u64,
    /// Losses of separation (events).
    pub los_events: u64,
    /// Summed duration of the events, s.
    pub los_time_s: f64,
    /// The most flights aloft at once.
    pub peak_aloft: u64,
    /// Guidance steps that kept only the nearest threats.
    pub truncated_decisions: u64,
    /// Extra path of each arrived flight, m, in order of ending.
    pub extra_path_m: Vec<f64>,
    /// Extra time of each arrived flight, s.
    pub extra_time_s: Vec<f64>,
    /// Distance left to the destination of each flight that left at the
    /// edge, m.
    pub edge_remaining_m: Vec<f64>,
    /// How far each flight strayed from its cruise altitude (its entry's),
    /// up or down, m, in order of ending.
    #[serde(default)]
    pub vertical_deviation_m: Vec<f64>,
}

/// An airspace run in progress.
pub struct Airspace {
    template: UavSpec,
    time: TimeConfig,
    wind: WindSpec,
    volumes: FieldVolumes,
    traffic: TrafficSpec,
    broad_phase: BroadPhase,
    source: Option<SourceFactory>,
    schedule: Vec<SpawnRequest>,
    next_request: usize,
    waiting: VecDeque<SpawnRequest>,
    flights: Vec<Flight>,
    next_id: u64,
    k: u64,
    max_steps: u64,
    snap_p: Vec<DVec3>,
    snap_v: Vec<DVec3>,
    snap_id: Vec<u64>,
    grid: Grid,
    pairs: Pairs,
    counts: AirspaceCounts,
}

impl Airspace {
    /// An airspace at t = 0 of `traffic`, each flight a copy of `template`'s
    /// first UAV (its start and goal replaced by the flight's), with
    /// `template`'s rates, wind and `[separation]` volumes. The separation
    /// the run scores is the NMAC cylinder of those volumes.
    ///
    /// # Errors
    /// The traffic's keys, a template with sensing, obstacles or more than
    /// one UAV, a most-urgent decision (it latches an obstacle by index,
    /// which traffic that comes and goes reorders), or a flow speed the
    /// template's aircraft cannot fly.
    pub fn new(template: &SimConfig, traffic: &TrafficSpec) -> Result<Self, SimError> {
        let invalid = |key: &str, problem: String| SimError::Invalid {
            file: template.origin().to_string(),
            key: key.to_string(),
            problem,
        };
        let schedule = traffic.schedule().map_err(|e| invalid(&e.key, e.problem))?;
        check_template(template).map_err(|(k, p)| invalid(k, p.to_string()))?;
        let spec = template.ownship().spec().clone();
        let flows = traffic.flows.iter().enumerate();
        let speeds = flows.flat_map(|(i, f)| {
            f.speed_m_s
                .map(|v| (format!("traffic.flows[{i}].speed_m_s"), v))
        });
        let listed = traffic.spawns.iter().enumerate();
        let listed = listed.map(|(i, s)| (format!("traffic.spawns[{i}].speed_m_s"), s.speed_m_s));
        let mut checked: Vec<f64> = Vec::new();
        for (key, speed) in speeds.chain(listed) {
            if checked.contains(&speed) {
                continue;
            }
            flight_config(&spec, DVec3::ZERO, DVec3::X * 1e3, speed)
                .map_err(|e| invalid(&key, format!("{speed} m/s: {e}")))?;
            checked.push(speed);
        }
        let time = *template.time();
        let max_steps = (traffic.duration_s / time.spec.plant_step_s).round() as u64;
        let max_speed = traffic
            .flows
            .iter()
            .map(|f| f.speed_m_s[1])
            .chain(traffic.spawns.iter().map(|s| s.speed_m_s))
            .fold(0.0, f64::max);
        let budget_m =
            (1.5 * max_speed + template.wind().steady_n.length()) * time.spec.guidance_period_s;
        Ok(Self {
            template: spec,
            time,
            wind: *template.wind(),
            volumes: *template.volumes(),
            traffic: traffic.clone(),
            broad_phase: BroadPhase::Grid,
            source: None,
            counts: AirspaceCounts {
                requested: schedule.len() as u64,
                ..AirspaceCounts::default()
            },
            schedule,
            next_request: 0,
            waiting: VecDeque::new(),
            flights: Vec::new(),
            next_id: 0,
            k: 0,
            max_steps,
            snap_p: Vec::new(),
            snap_v: Vec::new(),
            snap_id: Vec::new(),
            grid: Grid::default(),
            pairs: Pairs::new(template.volumes().dthr_m, budget_m.max(1.0)),
        })
    }

    /// The same airspace with the broad phase `b`.
    #[must_use]
    pub fn with_broad_phase(mut self, b: BroadPhase) -> Self {
        self.broad_phase = b;
        self
    }

    /// The same airspace with every flight's avoidance velocity from
    /// `source` (see [`VelocitySource`]).
    #[must_use]
    pub fn with_velocity_source(mut self, source: SourceFactory) -> Self {
        self.source = Some(source);
        self
    }

    /// The current time, s.
    #[must_use]
    pub fn time_s(&self) -> f64 {
        self.k as f64 * self.time.spec.plant_step_s
    }

    /// The flights aloft.
    #[must_use]
    pub fn aloft(&self) -> usize {
        self.flights.len()
    }

    /// Whether the duration has run out.
    #[must_use]
    pub fn finished(&self) -> bool {
        self.k > self.max_steps
    }

    /// The counts so far (complete once [`Self::finished`]).
    #[must_use]
    pub fn counts(&self) -> &AirspaceCounts {
        &self.counts
    }

    /// Steps until the duration runs out, calling `progress` every
    /// `every` plant steps.
    ///
    /// # Errors
    /// A flight whose state stops being finite, more than [`MAX_ALOFT`]
    /// flights aloft, or an observer's error.
    pub fn run(
        &mut self,
        observer: &mut dyn AirspaceObserver,
        every: u64,
        progress: &mut dyn FnMut(&Airspace) -> bool,
    ) -> Result<(), SimError> {
        while !self.finished() {
            self.step(observer)?;
            if self.k % every.max(1) == 0 && !progress(self) {
                return Err(fail(self.time_s(), &"interrupted"));
            }
        }
        Ok(())
    }

    /// One plant step: flights that have arrived or left end; at a guidance
    /// step, spawns; the snapshot; then every flight's separations on it,
    /// guidance, control and plant step, in parallel; then the losses.
    ///
    /// # Errors
    /// As [`Self::run`].
    pub fn step(&mut self, observer: &mut dyn AirspaceObserver) -> Result<(), SimError> {
        if self.finished() {
            return Ok(());
        }
        let t = self.time_s();
        let last = self.k == self.max_steps;
        let guide = self.k % self.time.steps_per_guidance() == 0;
        let control = self.k % self.time.steps_per_control == 0;
        self.end_flights(t, last, observer)?;
        if last {
            self.k += 1;
            let r = self.volumes.nmac_horizontal_m;
            return self.pairs.close_all(t, r, &mut self.counts, observer);
        }
        if guide {
            self.spawn(t)?;
        }
        self.snap_p.clear();
        self.snap_v.clear();
        self.snap_id.clear();
        for f in &self.flights {
            let s = &f.uav.plant.state;
            self.snap_p.push(s.p_n);
            self.snap_v.push(s.v_n());
            self.snap_id.push(f.id);
        }
        observer.on_snapshot(t, &self.snap_id, &self.snap_p);
        if guide {
            self.find_pairs();
        } else if self.flights.iter().any(|f| f.moved_m > self.pairs.budget_m) {
            self.rebuild_near();
        }
        self.fly(t, guide, control)?;
        let r = self.volumes.nmac_horizontal_m;
        self.pairs
            .record_losses(t, &mut self.flights, r, &mut self.counts, observer)?;
        self.k += 1;
        Ok(())
    }

    /// Ends the flights within Λ of their destination or outside the
    /// sector (every flight, at the last step).
    fn end_flights(
        &mut self,
        t: f64,
        last: bool,
        observer: &mut dyn AirspaceObserver,
    ) -> Result<(), SimError> {
        let sector = &self.traffic.sector;
        let ends: Vec<(usize, FlightEnd)> = self
            .flights
            .iter()
            .enumerate()
            .filter_map(|(i, f)| {
                let p = f.p_n();
                if (p - f.request.destination_n).length() <= f.arrival_radius_m {
                    Some((i, FlightEnd::Arrived))
                } else if !sector.contains(p.x, p.y) {
                    Some((i, FlightEnd::Edge))
                } else {
                    last.then_some((i, FlightEnd::Duration))
                }
            })
            .collect();
        if ends.is_empty() {
            return Ok(());
        }
        for &(i, end) in &ends {
            let (id, r) = (self.flights[i].id, self.volumes.nmac_horizontal_m);
            self.pairs
                .close_flight(id, t, r, &mut self.counts, observer)?;
            let row = self.flights[i].row(t, end, self.pairs.near_m);
            self.count_end(&row);
            observer.on_flight(&row)?;
        }
        let mut new_index = vec![0u32; self.flights.len()];
        let mut kept = 0u32;
        let mut gone = ends.iter().map(|e| e.0).peekable();
        for (i, slot) in new_index.iter_mut().enumerate() {
            if gone.peek() == Some(&i) {
                gone.next();
                *slot = u32::MAX;
            } else {
                *slot = kept;
                kept += 1;
            }
        }
        let mut i = 0;
        self.flights.retain(|_| {
            i += 1;
            new_index[i - 1] != u32::MAX
        });
        self.pairs.forget(&new_index);
        Ok(())
    }

    fn count_end(&mut self, row: &crate::flight::FlightRow) {
        let c = &mut self.counts;
        c.flight_time_s += row.end_s - row.spawn_s;
        c.truncated_decisions += u64::from(row.truncated_decisions);
        match row.end {
            FlightEnd::Arrived => c.arrived += 1,
            FlightEnd::Edge => {
                c.left_at_edge += 1;
                c.edge_remaining_m.push(row.remaining_m);
            }
            FlightEnd::Duration => c.aloft_at_end += 1,
        }
        c.extra_path_m.extend(row.extra_path_m);
        c.extra_time_s.extend(row.extra_time_s);
        let cruise = -row.request.origin_n.z;
        let [low, high] = row.altitude_range_m;
        c.vertical_deviation_m
            .push((cruise - low).max(high - cruise));
    }

    /// Moves the requests now due to the queue, then spawns each waiting
    /// flight whose entry is clear, in order.
    fn spawn(&mut self, t: f64) -> Result<(), SimError> {
        let period = self.time.spec.plant_step_s * self.time.steps_per_guidance() as f64;
        while let Some(r) = self.schedule.get(self.next_request) {
            if r.t_s > t {
                break;
            }
            self.waiting.push_back(*r);
            self.next_request += 1;
        }
        let mut still = VecDeque::with_capacity(self.waiting.len());
        let entering = self.waiting.iter().map(|r| r.speed_m_s).fold(0.0, f64::max);
        let n_before = self.flights.len();
        if !self.waiting.is_empty() {
            self.build_spawn_grid(entering);
        }
        while let Some(r) = self.waiting.pop_front() {
            if !self.entry_clear(&r, n_before) {
                still.push_back(r);
                continue;
            }
            if self.flights.len() >= MAX_ALOFT {
                return Err(fail(t, &format!("more than {MAX_ALOFT} flights aloft")));
            }
            if t - r.t_s >= period {
                self.counts.delayed += 1;
                self.counts.delay_s += t - r.t_s;
            }
            self.launch(t, r)?;
        }
        self.waiting = still;
        self.counts.never_spawned =
            (self.waiting.len() + self.schedule.len() - self.next_request) as u64;
        self.counts.peak_aloft = self.counts.peak_aloft.max(self.flights.len() as u64);
        Ok(())
    }

    /// The grid over the flights aloft for the entry checks: cells as wide
    /// as the widest reach of a conflict within the look-ahead with a
    /// flight entering at up to `entering_m_s`.
    fn build_spawn_grid(&mut self, entering_m_s: f64) {
        let fastest = self
            .flights
            .iter()
            .map(|f| f.uav.plant.state.v_n().length());
        let fastest = fastest.fold(0.0, f64::max);
        let look_ahead_s = self.template.guidance.lookahead_time_s.max(10.0);
        let reach = look_ahead_s * (fastest + entering_m_s + 1.0);
        let radius = self.volumes.nmac_horizontal_m + reach;
        let points = self.flights.iter().map(|f| Some(f.p_n()));
        self.grid.build(points, radius);
    }

    /// Whether `r` may enter now ([`crate::traffic::SpawnClearance`]): the
    /// first `n_grid` flights through the spawn grid, those launched since
    /// one by one.
    fn entry_clear(&self, r: &SpawnRequest, n_grid: usize) -> bool {
        let v = &self.volumes;
        let d = r.destination_n - r.origin_n;
        let v0 = DVec3::new(d.x, d.y, 0.0).normalize_or_zero() * r.speed_m_s;
        let look_ahead_s = self.template.guidance.lookahead_time_s.max(10.0);
        let conflict_free = self.traffic.spawn_clearance == SpawnClearance::ConflictFree;
        let blocks = |f: &Flight| {
            let s = f.p_n() - r.origin_n;
            let (h, z) = (v.nmac_horizontal_m, v.nmac_vertical_m);
            let w = f.uav.plant.state.v_n() - v0;
            v.nmac(s) || conflict_free && detect(s, w, h, z, look_ahead_s).is_some()
        };
        let grid = (self.broad_phase == BroadPhase::Grid).then_some(&self.grid);
        let mut clear = true;
        pairs::candidates(grid, n_grid, r.origin_n, |j| {
            clear &= !blocks(&self.flights[j])
        });
        clear && !self.flights[n_grid..].iter().any(blocks)
    }

    fn launch(&mut self, t: f64, r: SpawnRequest) -> Result<(), SimError> {
        let id = self.next_id;
        let config = flight_config(&self.template, r.origin_n, r.destination_n, r.speed_m_s)
            .map_err(|e| fail(t, &format!("flight {id}: {e}")))?;
        let mut uav = UavLoop::flight(&config, &self.wind, id)?;
        if let Some(make) = &self.source {
            uav.guidance.set_velocity_source(make(config.guidance()));
        }
        self.flights.push(Flight {
            id,
            request: r,
            spawn_s: t,
            uav,
            arrival_radius_m: config.spec().arrival_radius_m,
            threats: Vec::new(),
            path_m: 0.0,
            moved_m: 0.0,
            min_separation_m: f64::INFINITY,
            z_range_m: [r.origin_n.z; 2],
            los_count: 0,
            truncated: 0,
            candidates: Vec::new(),
            failed: None,
            los_hits: Vec::new(),
        });
        self.next_id += 1;
        self.counts.spawned += 1;
        Ok(())
    }
}

mod fly;
mod pairs;

use pairs::Pairs;

/// A copy of `spec` flying level from `origin_n` to `destination_n` at
/// `speed_m_s`, validated.
fn flight_config(
    spec: &UavSpec,
    origin_n: DVec3,
    destination_n: DVec3,
    speed_m_s: f64,
) -> Result<UavConfig, SimError> {
    let mut s = spec.clone();
    let d = destination_n - origin_n;
    s.initial = AircraftState {
        p_n: origin_n,
        v_b: DVec3::new(speed_m_s, 0.0, 0.0),
        q_nb: DQuat::from_rotation_z(d.y.atan2(d.x)),
        w_b: DVec3::ZERO,
    };
    s.speed_m_s = speed_m_s;
    s.guidance.goal_n = destination_n;
    UavConfig::new(s).map_err(|e| e.into_sim_error("the airspace's template"))
}

/// What an airspace's template may not hold: the key and why.
fn check_template(c: &SimConfig) -> Result<(), (&'static str, &'static str)> {
    if c.uavs().len() != 1 {
        return Err((
            "uavs",
            "must be empty in an airspace's base: the traffic makes the flights",
        ));
    }
    if !c.obstacles().is_empty() {
        return Err((
            "obstacles",
            "must be empty in an airspace's base: the traffic makes the flights",
        ));
    }
    if c.sensing().is_some() {
        return Err((
            "sensing",
            "is not yet flown in an airspace: its flights see the true traffic",
        ));
    }
    let g = c.ownship().guidance();
    if g.avoidance_enabled && g.decision == quatvo_guidance::Decision::MostUrgent {
        return Err((
            "avoidance.decision",
            "\"most-urgent\" latches an obstacle by its index, which traffic that comes and \
             goes reorders: use \"all-threats\" or \"mvp\" in an airspace",
        ));
    }
    Ok(())
}

/// Flight `o` as flight `me`'s intruder, from the snapshot.
fn intruder(p: DVec3, v: DVec3) -> ObstacleState {
    uav_as_intruder(&quatvo_guidance::KinematicState {
        p_n: p,
        v_n: v,
        q_nb: DQuat::IDENTITY,
    })
}

/// The widest threat gate any flight can have now: d_safe, or the
/// protected radius plus the look-ahead at twice the fastest speed.
fn widest_gate_m(g: &GuidanceConfig, fastest_m_s: f64) -> f64 {
    let r = quatvo_guidance::protected_radius_m(g.protected_radius_m, g.protect);
    threat_range_m(g.safe_distance_m, r, g.lookahead_time_s, 2.0 * fastest_m_s)
}
