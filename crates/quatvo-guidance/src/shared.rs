//! What every decision policy shares ([`Core`]): the guidance's state
//! between steps, the cone of an obstacle after the response delay, the
//! threat gate, the mode inputs of eq. 15, the kinodynamic fixed point, the
//! command and the avoidance point of eq. 25.

use crate::behaviours::{AvoidanceTask, DestinationTask};
use crate::config::{GuidanceConfig, PlaneFrame, Responsibility, threat_range_m};
use crate::mode::{ModeInputs, ModeReason, lambda_rad};
use crate::state::{GuidanceCommand, KinematicState, ObstacleState, PlaneChoice};
use crate::task::{Subtask, TaskContext, TaskFrame, TaskOutput, compose};
use glam::DVec3;
use quatvo_geometry::{GeometryError, SFrame, VoCone, VolumeVo};
use quatvo_math::shortest_arc_from_x;

/// The most times a kinodynamic decision is solved again for the delay of
/// the turn it found. The iteration α ← solve(δ(α)) rises to the fixed
/// point from below, slowly when δ(α) grows fast; it stops when a step is
/// below [`RESPONSE_TOLERANCE_RAD`].
pub const RESPONSE_ITERATIONS: usize = 64;

/// The step of α below which the kinodynamic iteration has converged, rad
/// (10⁻⁸: at 1 km, 10 µm of miss distance).
pub const RESPONSE_TOLERANCE_RAD: f64 = 1e-8;

/// The fixed point α = solve(δ(α)) of a kinodynamic decision, from `first`
/// (the solution for the delay of no turn): solved again for the delay of
/// the turn found until a step is below [`RESPONSE_TOLERANCE_RAD`] (at most
/// [`RESPONSE_ITERATIONS`]; a failed solve keeps the last). If only a
/// least-bad choice remains while `first` was free, no turn clears within
/// its own delay: the encounter is at the limit, and `first`, the choice of
/// the shortest delay, is the better guess.
pub(crate) fn response_fixed_point<T>(
    first: T,
    alpha: impl Fn(&T) -> f64,
    least_bad: impl Fn(&T) -> bool,
    solve: impl Fn(f64) -> Option<T>,
) -> T {
    let mut best: Option<T> = None;
    for _ in 0..RESPONSE_ITERATIONS {
        let last = best.as_ref().unwrap_or(&first);
        let Some(next) = solve(alpha(last)) else {
            break;
        };
        let done = (alpha(&next).abs() - alpha(last).abs()).abs() < RESPONSE_TOLERANCE_RAD;
        best = Some(next);
        if done {
            break;
        }
    }
    match best {
        Some(b) if !least_bad(&b) || least_bad(&first) => b,
        _ => first,
    }
}

/// The velocity a decision is made for and its s-frame ([`PlaneFrame`]):
/// the UAV's own with the body's s-frame, or levelled (its heading at its
/// speed) with `y_s` horizontal. A velocity with no heading (straight up or
/// down) keeps the body's. What every built-in decision solves in, public
/// so that a decision written elsewhere (a Python policy) can solve in the
/// same frame.
#[must_use]
pub fn decision_frame(plane_frame: PlaneFrame, state: &KinematicState) -> (DVec3, SFrame) {
    let body = || {
        let q_ns = state.q_nb * shortest_arc_from_x(state.v_b()).unwrap_or(glam::DQuat::IDENTITY);
        (state.v_n, SFrame::from_quat(q_ns))
    };
    if plane_frame == PlaneFrame::Body {
        return body();
    }
    let h = DVec3::new(state.v_n.x, state.v_n.y, 0.0);
    match h.try_normalize() {
        Some(dir) if h.length() > 1e-6 * state.v_n.length() => {
            let v = dir * state.v_n.length();
            SFrame::from_velocity(v).map_or_else(|_| body(), |f| (v, f))
        }
        _ => body(),
    }
}

/// The guidance's state between steps (the tasks, the mode, the obstacle
/// acted on) and the helpers every decision policy shares: the cones, the
/// threat gate, the mode inputs, the command and the avoidance point.
pub(crate) struct Core {
    pub(crate) config: GuidanceConfig,
    pub(crate) destination: DestinationTask,
    pub(crate) avoidance: AvoidanceTask,
    pub(crate) extra: Vec<Box<dyn Subtask + Send>>,
    pub(crate) obstacle: Option<usize>,
    pub(crate) started_s: Option<f64>,
    /// The UAV's NED z where the present avoidance began (kept while it
    /// lasts, whatever the mode logic), m: the vertical bound's reference
    /// height ([`GuidanceConfig::vertical_bound_m`]).
    pub(crate) entry_z_m: Option<f64>,
    /// An avoidance past its obstacle that goes on until the way to the
    /// goal is clear ([`crate::ModeLogic::ResumeWhenClear`]): decided about
    /// the goal velocity ([`Self::goal_velocity`]).
    pub(crate) resuming: bool,
}

pub(crate) struct Assessment {
    pub(crate) index: usize,
    pub(crate) distance_m: f64,
    /// The threat range of [`Core::gate_m`], m.
    pub(crate) gate_m: f64,
    pub(crate) in_vo: bool,
    pub(crate) lambda_rad: f64,
    pub(crate) hit_time_s: f64,
}

impl Assessment {
    pub(crate) fn inputs(&self) -> ModeInputs {
        ModeInputs {
            distance_m: self.distance_m,
            in_vo: self.in_vo,
            lambda_rad: self.lambda_rad,
        }
    }
}

impl Core {
    /// The desired frame at `t_s` for `state`, with the latest decisions
    /// (mode, v_avo) held: eqs. 25–39 re-evaluated between guidance steps.
    /// Returns q_nd with ω_nd^d, and the outputs of tasks 1 and 2.
    pub(crate) fn desired(
        &mut self,
        t_s: f64,
        state: &KinematicState,
    ) -> (TaskFrame, TaskOutput, TaskOutput) {
        let ctx = TaskContext {
            t_s,
            p_n: state.p_n,
            v_n: state.v_n,
            q_nb: state.q_nb,
        };
        let mut outputs = [TaskOutput::IDENTITY; 2];
        let tasks: &mut [&mut dyn Subtask] = &mut [&mut self.destination, &mut self.avoidance];
        let mut frame = compose(&ctx, tasks, Some(&mut outputs));
        // Then, in order: the caller's subtasks, the floor, bank-to-turn
        // (compose's product, one task at a time, without a list).
        for t in &mut self.extra {
            frame = frame.then(&t.evaluate(&ctx, &frame));
        }
        let mut floor = self.config.altitude_floor;
        let mut bank = self.config.bank_to_turn;
        let top = [
            floor.as_mut().map(|f| f as &mut dyn Subtask),
            bank.as_mut().map(|b| b as &mut dyn Subtask),
        ];
        for t in top.into_iter().flatten() {
            frame = frame.then(&t.evaluate(&ctx, &frame));
        }
        (frame, outputs[0], outputs[1])
    }

    /// The velocity a decision is made for and its s-frame
    /// ([`decision_frame`]).
    pub(crate) fn decision_frame(&self, state: &KinematicState) -> (DVec3, SFrame) {
        decision_frame(self.config.plane_frame, state)
    }

    /// The apex of `o`'s cone for a UAV at velocity `v`: `o`'s velocity, or
    /// with reciprocal responsibility for a cooperative `o`, the mean of the
    /// two velocities.
    pub(crate) fn apex_n(&self, v: DVec3, o: &ObstacleState) -> DVec3 {
        if o.cooperative && self.config.responsibility == Responsibility::Reciprocal {
            0.5 * (v + o.v_n)
        } else {
            o.v_n
        }
    }

    /// The range within which `o` is a threat, m ([`threat_range_m`]).
    pub(crate) fn gate_m(&self, v: DVec3, o: &ObstacleState) -> f64 {
        let c = &self.config;
        let v_rel = (v - o.v_n).length();
        let gate = threat_range_m(
            c.safe_distance_m,
            self.radius_m(o),
            c.lookahead_time_s,
            v_rel,
        );
        // Well clear reaches out by its τ_mod as well as the look-ahead.
        c.well_clear.map_or(gate, |wc| {
            let r = wc.bounding_radius_m() + o.uncertainty_m;
            gate.max(threat_range_m(
                0.0,
                r,
                c.lookahead_time_s.max(wc.tau_mod_s),
                v_rel,
            ))
        })
    }

    /// How near a pair that closes must pass, on straight lines, to hold
    /// the resume logic's avoidance on, m (D54): d_safe (or the protected
    /// radius, if larger), the threat range at zero relative speed. With
    /// well clear kept, any closing pair holds it (infinite): released
    /// at well clear's own reach, pairs lost well clear after the end.
    pub(crate) fn hold_range_m(&self, o: &ObstacleState) -> f64 {
        if self.config.well_clear.is_some() {
            f64::INFINITY
        } else {
            self.config.safe_distance_m.max(self.radius_m(o))
        }
    }

    /// The volume `c` as the VO about the apex of [`Self::apex_n`] must
    /// take it against `o`. With reciprocal responsibility the relative
    /// velocity about the mean apex is half the pair's own once both take
    /// their half (v′ − (v + v_o)/2 = (v′ − v_o′)/2 for the mirrored
    /// v_o′ = v_o − (v′ − v)), so a time term measured along it runs twice
    /// as long: τ_mod ≤ T on the pair's path is τ_mod ≤ 2T on the apex's.
    /// The cylinder itself, a set of positions, is the same.
    pub(crate) fn volume_about_apex(
        &self,
        o: &ObstacleState,
        mut c: quatvo_geometry::ProtectedCylinder,
    ) -> quatvo_geometry::ProtectedCylinder {
        if o.cooperative && self.config.responsibility == Responsibility::Reciprocal {
            c.tau_mod_s *= 2.0;
        }
        c
    }

    /// `o`'s well-clear VO for a UAV at `p`, if well clear is kept (and
    /// the inputs are in the geometry's domain).
    pub(crate) fn well_clear_vo(&self, p: DVec3, o: &ObstacleState) -> Option<VolumeVo> {
        let wc = self.config.well_clear?.grown(o.uncertainty_m);
        VolumeVo::new(p, o.p_n, o.v_n, wc).ok()
    }

    /// The radius of the cone that alerts on `o`, m: its sphere (its own,
    /// else r_ps) or, if larger, the bounding sphere of the protected
    /// cylinder, grown by its uncertainty.
    pub(crate) fn radius_m(&self, o: &ObstacleState) -> f64 {
        self.config.protected_radius_for_m(self.sphere_m(o)) + o.uncertainty_m
    }

    /// `o`'s protected sphere, m: its own, else r_ps.
    pub(crate) fn sphere_m(&self, o: &ObstacleState) -> f64 {
        o.protected_radius_m
            .unwrap_or(self.config.protected_radius_m)
    }

    /// The positions the cone is built from: the UAV's and `o`'s after the
    /// response delay `d` (s) on their current velocities (now, without
    /// one, or if they would then be in conflict).
    pub(crate) fn cone_positions(
        &self,
        p: DVec3,
        v: DVec3,
        o: &ObstacleState,
        d: f64,
    ) -> (DVec3, DVec3) {
        let (p2, o2) = (p + v * d, o.p_n + o.v_n * d);
        if d > 0.0 && (o2 - p2).length() > self.radius_m(o) {
            (p2, o2)
        } else {
            (p, o.p_n)
        }
    }

    /// `o`'s velocity obstacle for a UAV at `p`, `v` for a turn by α
    /// (rad): the apex of [`Self::apex_n`], the positions of
    /// [`Self::cone_positions`] after δ(α).
    pub(crate) fn cone(
        &self,
        p: DVec3,
        v: DVec3,
        o: &ObstacleState,
        alpha: f64,
    ) -> Result<VoCone, GeometryError> {
        let d = self.config.response.delay_for_s(alpha);
        let (p2, o2) = self.cone_positions(p, v, o, d);
        let r = self.radius_m(o) + self.turn_buffer_m(alpha, v);
        VoCone::new(p2, o2, self.apex_n(v, o), r)
    }

    /// What every protected radius grows by for a turn by α at velocity
    /// `v` ([`GuidanceConfig::turn_buffer`]), m.
    pub(crate) fn turn_buffer_m(&self, alpha: f64, v: DVec3) -> f64 {
        if self.config.turn_buffer {
            self.config.response.turn_gap_m(alpha, v.length())
        } else {
            0.0
        }
    }

    pub(crate) fn assess(&self, p: DVec3, v: DVec3, i: usize, o: &ObstacleState) -> Assessment {
        let distance_m = (o.p_n - p).length();
        let cone = self.cone(p, v, o, 0.0).ok();
        // Well clear, when kept, alerts as its own VO does.
        let wc_hit = self
            .well_clear_vo(p, o)
            .and_then(|vo| vo.first_violation_s(v));
        let hit_time_s = cone
            .and_then(|c| c.hit_time_s(v, f64::MAX))
            .unwrap_or(if cone.is_none() { 0.0 } else { f64::INFINITY });
        Assessment {
            index: i,
            distance_m,
            gate_m: self.gate_m(v, o),
            in_vo: cone.is_none_or(|c| c.contains(v)) || wc_hit.is_some(),
            lambda_rad: lambda_rad(p, v, o.p_n, o.v_n),
            hit_time_s: wc_hit.map_or(hit_time_s, |t| t.min(hit_time_s)),
        }
    }

    /// The command after a step's decisions.
    pub(crate) fn command(
        &mut self,
        t_s: f64,
        state: &KinematicState,
        chosen: Option<&Assessment>,
        reason: ModeReason,
        plane: Option<PlaneChoice>,
        in_conflict: bool,
    ) -> GuidanceCommand {
        let (desired, destination, avoidance) = self.desired(t_s, state);
        let active = self.avoidance.active;
        GuidanceCommand {
            t_s,
            avoiding: active,
            reason,
            obstacle: chosen.map(|a| a.index),
            distance_m: chosen.map(|a| a.distance_m),
            lambda_rad: chosen.map(|a| a.lambda_rad),
            in_conflict,
            avoidance_started_s: self.started_s,
            v_avo_n: active.then_some(self.avoidance.velocity_n),
            p_avo_n: active.then(|| self.avoidance.point_at(t_s)),
            plane: if active { plane } else { None },
            desired,
            destination,
            avoidance,
        }
    }

    /// The velocity towards the goal at the UAV's speed (`None` at the
    /// goal or at zero speed).
    pub(crate) fn goal_velocity(&self, state: &KinematicState) -> Option<DVec3> {
        let u = (self.destination.goal_n - state.p_n).try_normalize()?;
        let speed = state.v_n.length();
        (speed > 0.0).then_some(u * speed)
    }

    pub(crate) fn stop_avoidance(&mut self) {
        self.resuming = false;
        self.avoidance.active = false;
        self.obstacle = None;
        self.started_s = None;
        self.entry_z_m = None;
    }

    pub(crate) fn start_avoidance(&mut self, t_s: f64, p_n: DVec3, v_avo_n: DVec3) {
        self.started_s = Some(t_s);
        self.entry_z_m.get_or_insert(p_n.z);
        self.avoidance = AvoidanceTask {
            active: true,
            point_n: p_n + v_avo_n * self.config.period_s,
            velocity_n: v_avo_n,
            t_ref_s: t_s,
        };
    }
}
