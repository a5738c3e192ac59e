//! The closed loop as a stepper: [`Simulation::new`], [`Simulation::step`],
//! [`Simulation::run_until`]. Each UAV has its plant, laws and guidance;
//! every plant step is shown to the observers ([`Observer`]), which keep
//! the records and the metrics. Nothing here allocates per step.

use crate::config::{CommandHold, SimConfig};
use crate::error::SimError;
use crate::obstacle::ObstacleTrack;
use crate::sensing::Sensor;
use crate::wind::Dryden;
use glam::DVec3;
use quatvo_control::{AttitudeLaw, AttitudeOutput, AttitudeTarget, SpeedLaw};
use quatvo_dynamics::{AircraftState, Controls, Plant, StepReport, air_velocity_b, saturate};
use quatvo_guidance::{Guidance, GuidanceCommand, KinematicState, ObstacleState, Subtask};

/// What the observers see of one UAV at one plant step: the state at
/// `t_s`, and the inputs applied from `t_s` to `t_s + dt` (at the last
/// step, the inputs that would be applied).
#[derive(Clone, Copy, Debug)]
pub struct StepView<'a> {
    /// Time, s (`step · plant_step`).
    pub t_s: f64,
    /// The plant step index k.
    pub step: u64,
    /// Whether a sample is due: every record interval, and the last step.
    pub record_due: bool,
    /// Which UAV.
    pub uav: usize,
    /// Its state at `t_s` (`v_b` over the ground).
    pub state: &'a AircraftState,
    /// The wind at the UAV from `t_s` to `t_s + dt` (steady plus gusts),
    /// n-frame, m/s.
    pub wind_n: DVec3,
    /// What the plant applied, and which inputs it clipped.
    pub applied: &'a StepReport,
    /// The latest attitude-law output (none before the first control step).
    pub attitude: Option<&'a AttitudeOutput>,
    /// The latest guidance decision.
    pub command: Option<&'a GuidanceCommand>,
    /// The obstacles' true motion.
    pub obstacles: &'a [ObstacleTrack],
    /// Every obstacle's true state at `t_s` (`obstacles[i].at(t_s)`), in
    /// file order: the step's traffic snapshot, taken once by the stepper
    /// for the sensors, the guidance and every observer.
    pub obstacle_states: &'a [ObstacleState],
    /// Every UAV's position at `t_s`, in file order (this one included), m;
    /// `None` for a UAV that has arrived and left.
    pub uav_positions_n: &'a [Option<DVec3>],
    /// Every UAV's velocity at `t_s`, m/s, like `uav_positions_n`.
    pub uav_velocities_n: &'a [Option<DVec3>],
    /// Whether this UAV is within Λ of its destination.
    pub arrived: bool,
    /// Whether this is this UAV's last step: the run ends, or it has
    /// arrived (an arrived UAV leaves the airspace; see the [`Simulation`]
    /// docs).
    pub last: bool,
}

/// Watches a run. Records, metrics and streams are observers; add any
/// number of them.
pub trait Observer {
    /// A guidance decision, at a guidance step.
    fn on_guidance(&mut self, _uav: usize, _command: &GuidanceCommand) {}
    /// One plant step of one UAV. An error stops the run.
    fn on_step(&mut self, view: &StepView<'_>) -> Result<(), SimError>;
}

pub(crate) struct UavLoop {
    pub(crate) plant: Plant,
    speed: SpeedLaw,
    attitude: AttitudeLaw,
    pub(crate) guidance: Guidance,
    command_hold: CommandHold,
    arrival_radius_m: f64,
    pub(crate) command: Option<GuidanceCommand>,
    attitude_out: Option<AttitudeOutput>,
    pub(crate) controls: Controls,
    pub(crate) applied: Controls,
    arrived: bool,
    /// Arrived at an earlier step: no longer flown, seen or shown.
    gone: bool,
    /// Its gusts.
    dryden: Dryden,
    /// The wind at it over the current control period, n-frame, m/s.
    pub(crate) wind_n: DVec3,
    /// Its sensor (`None`: it sees the true states).
    sensor: Option<Sensor>,
    /// The intruders' turn rates from what it sees.
    turns: crate::turn_rate::TurnRates,
}

impl UavLoop {
    /// This loop's state with `guidance` ([`Simulation::branch`]).
    fn with_guidance(&self, guidance: Guidance) -> Self {
        Self {
            plant: self.plant.clone(),
            speed: self.speed.clone(),
            attitude: self.attitude.clone(),
            guidance,
            command_hold: self.command_hold,
            arrival_radius_m: self.arrival_radius_m,
            command: self.command,
            attitude_out: self.attitude_out,
            controls: self.controls,
            applied: self.applied,
            arrived: self.arrived,
            gone: self.gone,
            dryden: self.dryden.clone(),
            wind_n: self.wind_n,
            sensor: self.sensor.clone(),
            turns: self.turns.clone(),
        }
    }

    fn new(c: &SimConfig, index: usize) -> Result<Self, SimError> {
        let n_traffic = c.obstacles().len() + c.uavs().len();
        let sensor = c
            .sensing()
            .map(|(s, _)| Sensor::new(*s, index as u64, n_traffic));
        Self::with_sensor(&c.uavs()[index], c.wind(), index as u64, sensor)
    }

    /// One UAV of `u` in `wind`, its gusts on stream `stream`, seeing the
    /// true traffic (an airspace's flight).
    pub(crate) fn flight(
        u: &crate::UavConfig,
        wind: &crate::WindSpec,
        stream: u64,
    ) -> Result<Self, SimError> {
        Self::with_sensor(u, wind, stream, None)
    }

    fn with_sensor(
        u: &crate::UavConfig,
        wind: &crate::WindSpec,
        stream: u64,
        sensor: Option<Sensor>,
    ) -> Result<Self, SimError> {
        let spec = u.spec();
        let guidance = Guidance::new(u.guidance().clone()).map_err(|e| fail(0.0, &e))?;
        Ok(Self {
            plant: Plant::new(u.model().clone(), spec.initial),
            speed: u.speed_law().clone(),
            attitude: u.attitude_law().clone(),
            guidance,
            command_hold: spec.command_hold,
            arrival_radius_m: spec.arrival_radius_m,
            command: None,
            attitude_out: None,
            controls: Controls::default(),
            applied: Controls::default(),
            arrived: false,
            gone: false,
            dryden: Dryden::new(wind.turbulence, wind.seed, stream),
            wind_n: wind.steady_n,
            sensor,
            turns: crate::turn_rate::TurnRates::default(),
        })
    }

    /// The wind over the next control period of `dt_s`: the steady wind
    /// plus the next gust, at the UAV's airspeed and height above the ground
    /// (`[terrain]`'s, else the NED origin's level).
    pub(crate) fn update_wind(&mut self, steady_n: DVec3, dt_s: f64) {
        if !self.dryden.is_active() {
            self.wind_n = steady_n;
            return;
        }
        let s = &self.plant.state;
        let airspeed = air_velocity_b(s, steady_n).length();
        let ground_z = self
            .guidance
            .config()
            .altitude_floor
            .map_or(0.0, |f| f.ground_z_m);
        let gust_b = self.dryden.step(dt_s, airspeed, ground_z - s.p_n.z);
        self.wind_n = steady_n + s.q_nb * gust_b;
    }

    /// The state the laws see: the body velocity relative to the air (what
    /// the air data measure), with position and attitude as they are.
    fn air_state(&self) -> AircraftState {
        let s = self.plant.state;
        AircraftState {
            v_b: air_velocity_b(&s, self.wind_n),
            ..s
        }
    }

    pub(crate) fn kinematics(&self) -> KinematicState {
        let s = &self.plant.state;
        KinematicState {
            p_n: s.p_n,
            v_n: s.v_n(),
            q_nb: s.q_nb,
        }
    }

    /// Both laws at `t_s`; the command goes to the plant unclipped, and the
    /// plant clips it.
    pub(crate) fn control(&mut self, t_s: f64, dt_s: f64) -> Result<(), SimError> {
        let state = self.air_state();
        let target = match (self.command_hold, &self.command) {
            (CommandHold::ZeroOrder, Some(g)) => g.desired,
            _ => self.guidance.desired(t_s, &self.kinematics()).0,
        };
        let model = &self.plant.model;
        let s = self
            .speed
            .update(model, &state, dt_s)
            .map_err(|e| fail(t_s, &e))?;
        let target = AttitudeTarget {
            q_nd: target.q_n,
            w_nd_d: target.w,
        };
        let a = self
            .attitude
            .update(
                model,
                &state,
                s.thrust_n,
                self.applied.surfaces_rad,
                &target,
                dt_s,
            )
            .map_err(|e| fail(t_s, &e))?;
        self.controls = Controls {
            thrust_n: s.thrust_unclipped_n,
            surfaces_rad: a.surfaces_unclipped_rad,
        };
        self.attitude_out = Some(a);
        Ok(())
    }
}

pub(crate) fn fail(t_s: f64, e: &dyn std::fmt::Display) -> SimError {
    SimError::Simulation {
        t_s,
        message: e.to_string(),
    }
}

/// Why [`Simulation::run_until`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// Every UAV arrived.
    Arrived,
    /// The scenario's duration ran out.
    Duration,
    /// The caller's time limit was reached.
    Limit,
}

/// A closed-loop simulation of every UAV of a [`SimConfig`] among its
/// obstacles, at three rates: plant RK4 step, control period and guidance
/// period τ, all whole numbers of plant steps from t = 0 (t = k·dt, no
/// accumulated rounding).
///
/// Each UAV sees the obstacles and every other UAV still flying as
/// intruders (the others marked cooperative). A UAV that arrives leaves
/// the airspace at that step: it is no longer flown, seen by the others,
/// or shown to the observers. The run ends when every UAV has arrived or
/// the duration runs out. A command's `obstacle` index counts the
/// obstacles first, then the UAVs in file order (`n_obstacles + j` is UAV
/// j), the same for every UAV.
pub struct Simulation {
    /// Shared with the copies [`Simulation::fork`] makes.
    config: std::sync::Arc<SimConfig>,
    uavs: Vec<UavLoop>,
    /// The obstacles' true states at the current step (the snapshot).
    obstacle_states: Vec<ObstacleState>,
    obstacle_buf: Vec<ObstacleState>,
    /// Traffic index (see above) of each entry of `obstacle_buf`.
    index_buf: Vec<usize>,
    /// The UAVs' true states as intruders, for the sensors.
    truth_buf: Vec<Option<ObstacleState>>,
    positions: Vec<Option<DVec3>>,
    velocities: Vec<Option<DVec3>>,
    k: u64,
    /// The next steps at which guidance, control and a record are due.
    next: [u64; 3],
    finished: bool,
}

impl Simulation {
    /// A simulation at t = 0.
    pub fn new(config: &SimConfig) -> Result<Self, SimError> {
        let uavs = config
            .uavs()
            .iter()
            .enumerate()
            .map(|(i, _)| UavLoop::new(config, i))
            .collect::<Result<Vec<_>, _>>()?;
        let n = config.obstacles().len() + uavs.len();
        Ok(Self {
            obstacle_states: config.obstacles().iter().map(|o| o.at(0.0)).collect(),
            obstacle_buf: Vec::with_capacity(n),
            index_buf: Vec::with_capacity(n),
            truth_buf: Vec::with_capacity(uavs.len()),
            positions: vec![None; uavs.len()],
            velocities: vec![None; uavs.len()],
            config: std::sync::Arc::new(config.clone()),
            uavs,
            k: 0,
            next: [0; 3],
            finished: false,
        })
    }

    /// Adds a guidance subtask above the paper's two for UAV `uav`.
    #[must_use]
    pub fn with_subtask(mut self, uav: usize, task: Box<dyn Subtask + Send>) -> Self {
        if let Some(u) = self.uavs.get_mut(uav) {
            u.guidance.push_subtask(task);
        }
        self
    }

    /// Lets `source` choose UAV `uav`'s avoidance velocity (a baseline:
    /// see [`quatvo_guidance::VelocitySource`]).
    #[must_use]
    pub fn with_velocity_source(
        mut self,
        uav: usize,
        source: Box<dyn quatvo_guidance::VelocitySource>,
    ) -> Self {
        if let Some(u) = self.uavs.get_mut(uav) {
            u.guidance.set_velocity_source(source);
        }
        self
    }

    /// Sends UAV `uav` to `goal_n` (n-frame, m) from the next guidance
    /// step; its arrival is judged against the new goal.
    ///
    /// # Errors
    /// A UAV index out of range, or a goal the guidance refuses.
    pub fn set_goal(&mut self, uav: usize, goal_n: DVec3) -> Result<(), SimError> {
        let t = self.time_s();
        let u = self.uav_mut(uav)?;
        u.guidance.set_goal(goal_n).map_err(|e| fail(t, &e))
    }

    /// Switches UAV `uav`'s avoidance on or off from the next guidance
    /// step.
    ///
    /// # Errors
    /// A UAV index out of range.
    pub fn set_avoidance(&mut self, uav: usize, enabled: bool) -> Result<(), SimError> {
        self.uav_mut(uav)?.guidance.set_avoidance(enabled);
        Ok(())
    }

    fn uav_mut(&mut self, uav: usize) -> Result<&mut UavLoop, SimError> {
        let (t, n) = (self.time_s(), self.uavs.len());
        self.uavs
            .get_mut(uav)
            .ok_or_else(|| fail(t, &format!("there is no UAV {uav} (the scenario has {n})")))
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The current time, s.
    #[must_use]
    pub fn time_s(&self) -> f64 {
        self.k as f64 * self.config.time().spec.plant_step_s
    }

    /// Whether the next step runs the guidance (a guidance period starts).
    #[must_use]
    pub fn guidance_due(&self) -> bool {
        !self.finished && self.k == self.next[0]
    }

    /// Whether UAV `uav`'s avoidance mode is on.
    #[must_use]
    pub fn avoiding(&self, uav: usize) -> bool {
        self.uavs.get(uav).is_some_and(|u| u.guidance.avoiding())
    }

    /// This flight, to go on under `config`: every state (plants, laws,
    /// gusts, sensors, the guidance's tasks, the clock) is this one's, and
    /// the guidance's decision policies are `config`'s
    /// ([`quatvo_guidance::Guidance::branch`]). For arms that fly one
    /// trunk until the first alert and differ only in how they avoid: the
    /// caller holds `config` to that. `None` when a UAV is avoiding or
    /// carries a subtask that cannot be copied.
    ///
    /// # Errors
    /// A `config` with other UAVs or obstacles (named), or whose guidance
    /// does not validate.
    pub fn branch(&self, config: &SimConfig) -> Result<Option<Self>, SimError> {
        self.branch_to(std::sync::Arc::new(config.clone()))
    }

    /// A copy of this flight ([`Self::branch`] under its own scenario,
    /// which the copy shares): cheap enough to take at every guidance step.
    ///
    /// # Errors
    /// As [`Self::branch`] (not for a flight's own scenario).
    pub fn fork(&self) -> Result<Option<Self>, SimError> {
        self.branch_to(std::sync::Arc::clone(&self.config))
    }

    fn branch_to(&self, config: std::sync::Arc<SimConfig>) -> Result<Option<Self>, SimError> {
        let same = config.uavs().len() == self.uavs.len()
            && config.obstacles().len() == self.config.obstacles().len();
        if !same {
            return Err(SimError::Invalid {
                file: config.name().to_owned(),
                key: "uavs".into(),
                problem: "a branch must have the trunk's UAVs and obstacles".into(),
            });
        }
        let mut uavs = Vec::with_capacity(self.uavs.len());
        let own = std::sync::Arc::ptr_eq(&config, &self.config);
        for (u, spec) in self.uavs.iter().zip(config.uavs()) {
            let guidance = if own {
                u.guidance.fork()
            } else {
                u.guidance.branch(spec.guidance().clone()).map_err(|e| {
                    crate::error::ConfigError::Guidance(e).into_sim_error(config.name())
                })?
            };
            let Some(guidance) = guidance else {
                return Ok(None);
            };
            uavs.push(u.with_guidance(guidance));
        }
        Ok(Some(Self {
            config,
            uavs,
            obstacle_states: self.obstacle_states.clone(),
            obstacle_buf: self.obstacle_buf.clone(),
            index_buf: self.index_buf.clone(),
            truth_buf: self.truth_buf.clone(),
            positions: self.positions.clone(),
            velocities: self.velocities.clone(),
            k: self.k,
            next: self.next,
            finished: self.finished,
        }))
    }

    /// Whether every UAV has arrived.
    #[must_use]
    pub fn all_arrived(&self) -> bool {
        self.uavs.iter().all(|u| u.arrived)
    }

    /// Whether the run has ended (every UAV arrived, or the duration ran out).
    #[must_use]
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// The state of UAV `uav`.
    #[must_use]
    pub fn state(&self, uav: usize) -> Option<&AircraftState> {
        self.uavs.get(uav).map(|u| &u.plant.state)
    }

    /// One plant step: guidance and control when due, the observers, then
    /// RK4. Returns whether the run has ended.
    pub fn step(&mut self, observers: &mut [&mut dyn Observer]) -> Result<bool, SimError> {
        if self.finished {
            return Ok(true);
        }
        let time = *self.config.time();
        let dt = time.spec.plant_step_s;
        let t = self.k as f64 * dt;
        let periods = [
            time.steps_per_guidance(),
            time.steps_per_control,
            time.steps_per_record,
        ];
        let mut due = [false; 3];
        for ((d, next), period) in due.iter_mut().zip(&mut self.next).zip(periods) {
            if self.k == *next {
                *d = true;
                *next += period;
            }
        }
        // One state per obstacle from the start, overwritten in place.
        let snapshot = self.obstacle_states.iter_mut();
        for (state, o) in snapshot.zip(self.config.obstacles()) {
            *state = o.at(t);
        }
        // The gusts move at the control rate (their bandwidth is a few Hz
        // at most; the filters are discretised exactly for any step), held
        // over the plant steps between.
        if due[1] {
            let steady = self.config.wind().steady_n;
            let ctrl_dt = dt * time.steps_per_control as f64;
            for u in self.uavs.iter_mut().filter(|u| !u.gone) {
                u.update_wind(steady, ctrl_dt);
            }
        }
        if let Some((_, every)) = self.config.sensing()
            && self.k % every == 0
        {
            self.measure(t);
        }
        if due[0] {
            self.guide(t, observers);
        }
        if due[1] {
            let ctrl_dt = dt * time.steps_per_control as f64;
            for u in self.uavs.iter_mut().filter(|u| !u.gone) {
                u.control(t, ctrl_dt)?;
            }
        }
        let mut all_arrived = true;
        let traffic = self.positions.iter_mut().zip(&mut self.velocities);
        for (u, (pos, vel)) in self.uavs.iter_mut().zip(traffic) {
            let goal = u.guidance.config().goal_n;
            u.arrived = u.arrived || (u.plant.state.p_n - goal).length() <= u.arrival_radius_m;
            all_arrived &= u.arrived;
            *pos = (!u.gone).then_some(u.plant.state.p_n);
            *vel = (!u.gone).then(|| u.plant.state.v_n());
        }
        let last = all_arrived || self.k >= time.max_steps;
        for i in 0..self.uavs.len() {
            self.step_uav(i, t, last, due[2], observers)?;
        }
        self.finished = last;
        if !last {
            self.k += 1;
        }
        Ok(last)
    }

    /// UAV `i`'s plant step (or, at its last, the inputs that would be
    /// applied) and its view. A UAV gone before this step is skipped.
    fn step_uav(
        &mut self,
        i: usize,
        t: f64,
        run_last: bool,
        record_due: bool,
        observers: &mut [&mut dyn Observer],
    ) -> Result<(), SimError> {
        let dt = self.config.time().spec.plant_step_s;
        let u = &mut self.uavs[i];
        if u.gone {
            return Ok(());
        }
        let last = run_last || u.arrived;
        let state = u.plant.state;
        let report = if last {
            let (applied, saturation) =
                saturate(&u.plant.model, u.controls).map_err(|e| fail(t, &e))?;
            StepReport {
                applied,
                saturation,
            }
        } else {
            u.plant
                .step_in_wind(u.controls, dt, u.wind_n)
                .map_err(|e| fail(t, &e))?
        };
        u.applied = report.applied;
        u.gone = u.arrived;
        let view = StepView {
            t_s: t,
            step: self.k,
            record_due: record_due || last,
            uav: i,
            state: &state,
            wind_n: u.wind_n,
            applied: &report,
            attitude: u.attitude_out.as_ref(),
            command: u.command.as_ref(),
            obstacles: self.config.obstacles(),
            obstacle_states: &self.obstacle_states,
            uav_positions_n: &self.positions,
            uav_velocities_n: &self.velocities,
            arrived: u.arrived,
            last,
        };
        for o in observers.iter_mut() {
            o.on_step(&view)?;
        }
        Ok(())
    }

    /// Every flying UAV's sensor measures the obstacles and the other flying
    /// UAVs at `t`.
    fn measure(&mut self, t: f64) {
        let n_obs = self.config.obstacles().len();
        let truth = &mut self.truth_buf;
        truth.clear();
        truth.extend(
            self.uavs
                .iter()
                .map(|u| (!u.gone).then(|| uav_as_intruder(&u.kinematics()))),
        );
        for (i, u) in self.uavs.iter_mut().enumerate() {
            let own = u.plant.state.p_n;
            let (false, Some(sensor)) = (u.gone, u.sensor.as_mut()) else {
                continue;
            };
            for (j, o) in self.obstacle_states.iter().enumerate() {
                sensor.measure(t, own, j, o);
            }
            for (j, other) in truth.iter().enumerate() {
                if let (true, Some(o)) = (j != i, other) {
                    sensor.measure(t, own, n_obs + j, o);
                }
            }
        }
    }

    /// Every flying UAV's guidance step, each against the obstacles and
    /// the other flying UAVs (their tracks, when it has a sensor).
    fn guide(&mut self, t: f64, observers: &mut [&mut dyn Observer]) {
        let n_obs = self.config.obstacles().len();
        for i in 0..self.uavs.len() {
            if self.uavs[i].gone {
                continue;
            }
            self.obstacle_buf.clear();
            self.index_buf.clear();
            for (j, o) in self.obstacle_states.iter().enumerate() {
                self.obstacle_buf.push(*o);
                self.index_buf.push(j);
            }
            for (j, other) in self.uavs.iter().enumerate() {
                if j != i && !other.gone {
                    self.obstacle_buf.push(uav_as_intruder(&other.kinematics()));
                    self.index_buf.push(n_obs + j);
                }
            }
            let u = &mut self.uavs[i];
            if let Some(sensor) = u.sensor.as_mut() {
                seen_only(sensor, t, &mut self.obstacle_buf, &mut self.index_buf);
            }
            if u.guidance.config().intent == quatvo_guidance::Intent::Turn {
                let sensor = u.sensor.as_ref();
                let sigma = |k: usize| sensor.map_or(0.0, |s| s.velocity_sigma_m_s(k));
                u.turns
                    .update(t, &mut self.obstacle_buf, &self.index_buf, sigma);
            }
            let mut g = u.guidance.step(t, &u.kinematics(), &self.obstacle_buf);
            g.obstacle = g.obstacle.and_then(|k| self.index_buf.get(k).copied());
            for o in observers.iter_mut() {
                o.on_guidance(i, &g);
            }
            u.command = Some(g);
        }
    }

    /// Steps until the run ends or the time reaches `limit_s`.
    pub fn run_until(
        &mut self,
        limit_s: f64,
        observers: &mut [&mut dyn Observer],
    ) -> Result<Stop, SimError> {
        loop {
            if self.step(observers)? {
                let all = self.all_arrived();
                return Ok(if all { Stop::Arrived } else { Stop::Duration });
            }
            if self.time_s() >= limit_s {
                return Ok(Stop::Limit);
            }
        }
    }
}

/// Another UAV as an intruder: its true state, marked cooperative.
pub(crate) fn uav_as_intruder(k: &KinematicState) -> ObstacleState {
    ObstacleState {
        p_n: k.p_n,
        v_n: k.v_n,
        cooperative: true,
        protected_radius_m: None,
        uncertainty_m: 0.0,
        turn_rate_rad_s: 0.0,
        climb_accel_m_s2: 0.0,
    }
}

/// Replaces each true intruder state by its track at `t` (keeping its
/// radius and cooperation), and drops the intruders without a track.
fn seen_only(sensor: &mut Sensor, t: f64, states: &mut Vec<ObstacleState>, index: &mut Vec<usize>) {
    let mut kept = 0;
    for k in 0..states.len() {
        if let Some((p_n, v_n, uncertainty_m)) = sensor.track(t, index[k]) {
            states[kept] = ObstacleState {
                p_n,
                v_n,
                uncertainty_m,
                ..states[k]
            };
            index[kept] = index[k];
            kept += 1;
        }
    }
    states.truncate(kept);
    index.truncate(kept);
}
