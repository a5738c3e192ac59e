//! The closed loop: plant, control and guidance at their three rates.

use crate::error::SimError;
use crate::metrics::{Outcome, Summary};
use crate::record::Record;
use crate::scenario::{CommandHold, Scenario};
use glam::DVec3;
use quatvo_control::{AttitudeLaw, AttitudeOutput, AttitudeTarget, SpeedLaw};
use quatvo_dynamics::{Controls, Plant};
use quatvo_guidance::{Guidance, GuidanceCommand, ObstacleTrack, Subtask};
use quatvo_math::{aero_angles, euler_zyx};

/// Attitude error below which the loop counts as re-converged, rad (2°).
pub const RECONVERGED_RAD: f64 = 2.0 * core::f64::consts::PI / 180.0;

/// Everything a run produced.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The metrics.
    pub summary: Summary,
    /// Samples at the scenario's record interval (and the last state).
    pub records: Vec<Record>,
    /// Every guidance step's decision.
    pub guidance: Vec<GuidanceCommand>,
}

/// Obstacle positions at time `t_s` (constant velocity, Assumption 2).
#[must_use]
pub fn obstacles_at(initial: &[ObstacleTrack], t_s: f64) -> Vec<ObstacleTrack> {
    initial
        .iter()
        .map(|o| ObstacleTrack {
            p_n: o.p_n + o.v_n * t_s,
            v_n: o.v_n,
        })
        .collect()
}

/// Runs a scenario to arrival or its time limit.
pub fn run(scenario: &Scenario) -> Result<RunResult, SimError> {
    run_with(scenario, Vec::new())
}

/// Runs a scenario with extra guidance subtasks above the paper's two.
pub fn run_with(
    scenario: &Scenario,
    extra: Vec<Box<dyn Subtask + Send>>,
) -> Result<RunResult, SimError> {
    let wall = std::time::Instant::now();
    let raw = &scenario.raw;
    let model = scenario.model.clone();
    let fail = |t_s: f64, message: String| SimError::Simulation { t_s, message };
    let c = &raw.control;
    let mut speed = SpeedLaw::new(c.k1, c.k2, raw.goal.speed, scenario.law_options)
        .map_err(|e| fail(0.0, e.to_string()))?;
    let mut attitude = AttitudeLaw::new(
        c.kappa1,
        c.kappa2,
        DVec3::from_array(c.ks),
        scenario.law_options,
    )
    .map_err(|e| fail(0.0, e.to_string()))?;
    let mut guidance =
        Guidance::new(scenario.guidance.clone()).map_err(|e| fail(0.0, e.to_string()))?;
    for t in extra {
        guidance = guidance.with_subtask(t);
    }
    let mut plant = Plant::new(model.clone(), scenario.initial);

    let dt = raw.time.plant_step;
    let ctrl_dt = dt * scenario.steps_per_control as f64;
    let steps_per_guidance = scenario.steps_per_control * scenario.controls_per_guidance;
    let max_steps = (raw.time.duration / dt).round() as u64;
    let goal = scenario.guidance.goal_n;
    let arrival = raw.goal.arrival_radius;
    let r_ps = scenario.guidance.protected_radius_m;
    let limits = model.params.limits;
    let n_obs = scenario.obstacles.len();

    let mut records = Vec::with_capacity((max_steps / scenario.steps_per_record + 2) as usize);
    let mut log: Vec<GuidanceCommand> = Vec::new();
    let mut cmd: Option<GuidanceCommand> = None;
    let mut controls = Controls::default();
    let mut att_out: Option<AttitudeOutput> = None;
    let mut clipped = [false; 4];

    let mut min_sep = vec![f64::INFINITY; n_obs];
    let mut min_sep_t = vec![0.0; n_obs];
    let mut first_conflict = None;
    let mut intervals: Vec<[f64; 2]> = Vec::new();
    let mut open_interval: Option<f64> = None;
    let mut reconv: Option<f64> = None;
    let (mut max_thrust, mut max_defl) = (0.0_f64, 0.0_f64);
    let (mut sat_t, mut sat_thrust_t, mut sat_surf_t) = (0.0, 0.0, 0.0);
    let mut outcome = Outcome::Timeout;
    let mut arrival_t = None;
    let mut k: u64 = 0;

    loop {
        let t = k as f64 * dt;
        let state = plant.state;
        if k % steps_per_guidance == 0 {
            let obs = obstacles_at(&scenario.obstacles, t);
            let g = guidance.step(t, &state, &obs);
            match (open_interval, g.avoiding) {
                (None, true) => open_interval = Some(t),
                (Some(start), false) => {
                    intervals.push([start, t]);
                    open_interval = None;
                    reconv = None;
                }
                _ => {}
            }
            log.push(g);
            cmd = Some(g);
        }
        if k % scenario.steps_per_control == 0 {
            let target = match (scenario.command_hold, &cmd) {
                (CommandHold::ZeroOrder, Some(g)) => g.desired,
                _ => guidance.desired(t, &state).0,
            };
            let s = speed
                .update(&model, &state, ctrl_dt)
                .map_err(|e| fail(t, e.to_string()))?;
            let a = attitude
                .update(
                    &model,
                    &state,
                    s.thrust_n,
                    controls.surfaces_rad,
                    &AttitudeTarget {
                        q_nd: target.q_n,
                        w_nd_d: target.w,
                    },
                    ctrl_dt,
                )
                .map_err(|e| fail(t, e.to_string()))?;
            controls = Controls {
                thrust_n: s.thrust_n,
                surfaces_rad: a.surfaces_rad,
            };
            let d = limits.max_deflection_rad;
            clipped = [
                s.thrust_unclipped_n > limits.max_thrust_n || s.thrust_unclipped_n < 0.0,
                a.surfaces_unclipped_rad.x.abs() > d,
                a.surfaces_unclipped_rad.y.abs() > d,
                a.surfaces_unclipped_rad.z.abs() > d,
            ];
            if open_interval.is_none()
                && !intervals.is_empty()
                && reconv.is_none()
                && a.error_angle_rad < RECONVERGED_RAD
            {
                reconv = Some(t - intervals[intervals.len() - 1][1]);
            }
            att_out = Some(a);
        }
        // Separation and arrival at this instant (no allocation per step).
        let distance = |o: &ObstacleTrack| (state.p_n - (o.p_n + o.v_n * t)).length();
        for (i, o) in scenario.obstacles.iter().enumerate() {
            let d = distance(o);
            if d < min_sep[i] {
                min_sep[i] = d;
                min_sep_t[i] = t;
            }
            if d < r_ps && first_conflict.is_none() {
                first_conflict = Some(t);
            }
        }
        let arrived = (state.p_n - goal).length() <= arrival;
        let done = arrived || k >= max_steps;
        if k % scenario.steps_per_record == 0 || done {
            records.push(sample(
                t,
                &state,
                &controls,
                clipped,
                att_out.as_ref(),
                cmd.as_ref(),
                scenario.obstacles.iter().map(distance).collect(),
            ));
        }
        if arrived {
            outcome = Outcome::Arrived;
            arrival_t = Some(t);
        }
        if done {
            break;
        }
        let report = plant
            .step(controls, dt)
            .map_err(|e| fail(t, e.to_string()))?;
        max_thrust = max_thrust.max(report.applied.thrust_n);
        max_defl = max_defl.max(report.applied.surfaces_rad.abs().max_element());
        if clipped.iter().any(|c| *c) {
            sat_t += dt;
        }
        if clipped[0] {
            sat_thrust_t += dt;
        }
        if clipped[1..].iter().any(|c| *c) {
            sat_surf_t += dt;
        }
        k += 1;
    }
    let t_end = k as f64 * dt;
    if let Some(start) = open_interval {
        intervals.push([start, t_end]);
    }
    let overall = min_sep
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let summary = Summary {
        scenario: raw.name.clone(),
        outcome,
        sim_time_s: t_end,
        arrival_time_s: arrival_t,
        min_separation_m: overall.map(|(_, d)| d),
        min_separation_time_s: overall.map(|(i, _)| min_sep_t[i]),
        protected_radius_m: r_ps,
        conflict: first_conflict.is_some(),
        first_conflict_time_s: first_conflict,
        avoidance_intervals_s: intervals,
        reconvergence_time_s: reconv,
        max_thrust_n: max_thrust,
        max_abs_deflection_deg: max_defl.to_degrees(),
        saturated_time_s: sat_t,
        thrust_saturated_time_s: sat_thrust_t,
        surface_saturated_time_s: sat_surf_t,
        min_separation_per_obstacle_m: min_sep,
        wall_time_s: wall.elapsed().as_secs_f64(),
    };
    Ok(RunResult {
        summary,
        records,
        guidance: log,
    })
}

fn sample(
    t: f64,
    state: &quatvo_dynamics::AircraftState,
    controls: &Controls,
    clipped: [bool; 4],
    att: Option<&AttitudeOutput>,
    cmd: Option<&GuidanceCommand>,
    obstacle_distances_m: Vec<f64>,
) -> Record {
    let ang = aero_angles(state.v_b);
    let e = euler_zyx(state.q_nb);
    Record {
        t_s: t,
        p_n: state.p_n,
        v_b: state.v_b,
        v_n: state.v_n(),
        q_nb: state.q_nb,
        w_b: state.w_b,
        euler_rad: DVec3::new(e.roll_rad, e.pitch_rad, e.yaw_rad),
        alpha_rad: ang.alpha_rad,
        beta_rad: ang.beta_rad,
        speed_m_s: ang.airspeed_m_s,
        thrust_n: controls.thrust_n,
        surfaces_rad: controls.surfaces_rad,
        saturated: clipped,
        q_star: att.map_or(glam::DVec4::ZERO, |a| a.q_star),
        error_angle_rad: att.map_or(0.0, |a| a.error_angle_rad),
        rate_error_b: att.map_or(DVec3::ZERO, |a| a.s_b),
        avoiding: cmd.is_some_and(|c| c.avoiding),
        v_avo_n: cmd.and_then(|c| c.v_avo_n),
        plane_delta_rad: cmd.and_then(|c| c.plane.map(|p| p.delta_rad)),
        obstacle_distances_m,
    }
}
