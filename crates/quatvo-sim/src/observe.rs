//! The standard in-memory observers of a run: [`Recorder`] (samples, with
//! an optional bound on how many are kept) and [`GuidanceLog`], the row
//! layout of `guidance.csv` ([`GuidanceRow`]; `quatvo-io` streams it);
//! plus [`run`], which flies a configuration with the metrics, a recorder
//! and a guidance log.

use crate::config::SimConfig;
use crate::error::SimError;
use crate::metrics::{Metrics, Summary};
use crate::record::Record;
use crate::stepper::{Observer, Simulation, StepView};
use glam::{DVec3, DVec4};
use quatvo_guidance::{GuidanceCommand, Subtask};
use quatvo_math::{aero_angles, euler_zyx};

/// The most samples kept in memory for the plots of one run (a bounded
/// [`Recorder`]).
pub const PLOT_SAMPLES: usize = 20_000;

/// The sample of one UAV at one step.
#[must_use]
pub fn sample(v: &StepView<'_>) -> Record {
    let s = v.state;
    // α, β and the airspeed from the velocity relative to the air.
    let ang = aero_angles(quatvo_dynamics::air_velocity_b(s, v.wind_n));
    let e = euler_zyx(s.q_nb);
    let att = v.attitude;
    let cmd = v.command;
    Record {
        t_s: v.t_s,
        p_n: s.p_n,
        v_b: s.v_b,
        v_n: s.v_n(),
        q_nb: s.q_nb,
        w_b: s.w_b,
        euler_rad: DVec3::new(e.roll_rad, e.pitch_rad, e.yaw_rad),
        alpha_rad: ang.alpha_rad,
        beta_rad: ang.beta_rad,
        speed_m_s: ang.airspeed_m_s,
        wind_n: v.wind_n,
        thrust_n: v.applied.applied.thrust_n,
        surfaces_rad: v.applied.applied.surfaces_rad,
        saturated: [
            v.applied.saturation.thrust,
            v.applied.saturation.surfaces[0],
            v.applied.saturation.surfaces[1],
            v.applied.saturation.surfaces[2],
        ],
        q_star: att.map_or(DVec4::ZERO, |a| a.q_star),
        error_angle_rad: att.map_or(0.0, |a| a.error_angle_rad),
        rate_error_b: att.map_or(DVec3::ZERO, |a| a.s_b),
        avoiding: cmd.is_some_and(|c| c.avoiding),
        v_avo_n: cmd.and_then(|c| c.v_avo_n),
        plane_delta_rad: cmd.and_then(|c| c.plane.map(|p| p.delta_rad)),
        obstacle_distances_m: v
            .obstacle_states
            .iter()
            .map(|o| (s.p_n - o.p_n).length())
            .collect(),
        uav_distances_m: v
            .uav_positions_n
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != v.uav)
            .map(|(_, p)| p.map(|p| (s.p_n - p).length()))
            .collect(),
    }
}

/// Keeps one UAV's samples at the record interval (and the last state).
/// With a capacity, it keeps at most that many: when full it drops every
/// other sample and doubles its interval, so memory stays bounded whatever
/// the duration (deterministic; the last sample is always kept).
#[derive(Clone, Debug)]
pub struct Recorder {
    uav: usize,
    capacity: Option<usize>,
    stride: u64,
    skip: u64,
    /// The samples.
    pub records: Vec<Record>,
}

impl Recorder {
    /// Every sample of UAV `uav`.
    #[must_use]
    pub fn new(config: &SimConfig, uav: usize) -> Self {
        let expected = config.time().max_steps / config.time().steps_per_record + 2;
        Self {
            uav,
            capacity: None,
            stride: 1,
            skip: 0,
            records: Vec::with_capacity(expected.min(1 << 16) as usize),
        }
    }

    /// At most `capacity` (≥ 4, rounded down to even) samples, thinned evenly.
    #[must_use]
    pub fn bounded(config: &SimConfig, uav: usize, capacity: usize) -> Self {
        Self {
            capacity: Some(capacity.max(4) / 2 * 2),
            ..Self::new(config, uav)
        }
    }
}

impl Observer for Recorder {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav != self.uav || !v.record_due {
            return Ok(());
        }
        if self.skip > 0 && !v.last {
            self.skip -= 1;
            return Ok(());
        }
        self.skip = self.stride - 1;
        self.records.push(sample(v));
        if let Some(cap) = self.capacity
            && self.records.len() >= cap
        {
            let mut i = 0;
            self.records.retain(|_| {
                i += 1;
                (i - 1) % 2 == 0
            });
            self.stride *= 2;
        }
        Ok(())
    }
}

/// The `guidance.csv` header, with units.
pub const GUIDANCE_CSV_HEADER: &str = "t_s,mode_y,reason,obstacle,distance_m,lambda_deg,\
in_conflict,plane_delta_deg,plane_alpha_deg,fig5_case,section_shape,selection_source,\
v_avo_x_m_s,v_avo_y_m_s,v_avo_z_m_s";

/// One row of `guidance.csv` ([`GUIDANCE_CSV_HEADER`]'s columns): a
/// guidance decision with angles in degrees, names for the enums, and
/// `None` where a value does not apply (never NaN).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct GuidanceRow {
    /// Time, s.
    pub t_s: f64,
    /// The mode flag Y (0 or 1).
    pub mode_y: u8,
    /// Why the mode is what it is.
    pub reason: String,
    /// The traffic index acted on (obstacles first, then the UAVs).
    pub obstacle: Option<usize>,
    /// Its separation, m.
    pub distance_m: Option<f64>,
    /// Its λ, degrees.
    pub lambda_deg: Option<f64>,
    /// Inside the protected sphere (0 or 1).
    pub in_conflict: u8,
    /// The plane δ, degrees.
    pub plane_delta_deg: Option<f64>,
    /// The rotation α, degrees.
    pub plane_alpha_deg: Option<f64>,
    /// The Fig. 5 case.
    pub fig5_case: Option<String>,
    /// The conic section's shape.
    pub section_shape: Option<String>,
    /// Which plane set the choice came from.
    pub selection_source: Option<String>,
    /// v_avo, north, m/s.
    pub v_avo_x_m_s: Option<f64>,
    /// v_avo, east, m/s.
    pub v_avo_y_m_s: Option<f64>,
    /// v_avo, down, m/s.
    pub v_avo_z_m_s: Option<f64>,
}

fn name_of(x: impl std::fmt::Debug) -> String {
    format!("{x:?}")
}

impl GuidanceRow {
    /// The row of decision `g`.
    #[must_use]
    pub fn new(g: &GuidanceCommand) -> Self {
        let fin = |v: f64| v.is_finite().then_some(v);
        let p = g.plane;
        let v = g.v_avo_n;
        Self {
            t_s: g.t_s,
            mode_y: u8::from(g.avoiding),
            reason: name_of(g.reason),
            obstacle: g.obstacle,
            distance_m: g.distance_m.and_then(fin),
            lambda_deg: g.lambda_rad.map(f64::to_degrees).and_then(fin),
            in_conflict: u8::from(g.in_conflict),
            plane_delta_deg: p.map(|p| p.delta_rad.to_degrees()).and_then(fin),
            plane_alpha_deg: p.map(|p| p.alpha_rad.to_degrees()).and_then(fin),
            fig5_case: p.and_then(|p| p.case).map(name_of),
            section_shape: p.and_then(|p| p.shape).map(name_of),
            selection_source: p.and_then(|p| p.source).map(name_of),
            v_avo_x_m_s: v.map(|v| v.x).and_then(fin),
            v_avo_y_m_s: v.map(|v| v.y).and_then(fin),
            v_avo_z_m_s: v.map(|v| v.z).and_then(fin),
        }
    }
}

/// Keeps one UAV's guidance decisions in memory.
#[derive(Clone, Debug, Default)]
pub struct GuidanceLog {
    uav: usize,
    /// The decisions, one per guidance step.
    pub commands: Vec<GuidanceCommand>,
}

impl GuidanceLog {
    /// The log of UAV `uav`.
    #[must_use]
    pub fn new(uav: usize) -> Self {
        Self {
            uav,
            commands: Vec::new(),
        }
    }
}

impl Observer for GuidanceLog {
    fn on_guidance(&mut self, uav: usize, g: &GuidanceCommand) {
        if uav == self.uav {
            self.commands.push(*g);
        }
    }
    fn on_step(&mut self, _: &StepView<'_>) -> Result<(), SimError> {
        Ok(())
    }
}

/// Everything an in-memory run produced (for the ownship).
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The metrics.
    pub summary: Summary,
    /// Samples at the record interval (and the last state).
    pub records: Vec<Record>,
    /// Every guidance step's decision.
    pub guidance: Vec<GuidanceCommand>,
}

/// Flies `config` to arrival or its duration, keeping everything in memory.
pub fn run(config: &SimConfig) -> Result<RunResult, SimError> {
    run_with(config, Vec::new())
}

/// Like [`run`], with extra guidance subtasks above the paper's two for the
/// ownship.
pub fn run_with(
    config: &SimConfig,
    extra: Vec<Box<dyn Subtask + Send>>,
) -> Result<RunResult, SimError> {
    let mut sim = Simulation::new(config)?;
    for t in extra {
        sim = sim.with_subtask(0, t);
    }
    let mut metrics = Metrics::new(config);
    let mut rec = Recorder::new(config, 0);
    let mut log = GuidanceLog::new(0);
    sim.run_until(f64::INFINITY, &mut [&mut metrics, &mut rec, &mut log])?;
    Ok(RunResult {
        summary: metrics.summary(),
        records: rec.records,
        guidance: log.commands,
    })
}
