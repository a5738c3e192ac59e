//! Algorithm 1, lines 4–21: the guidance step.

use crate::behaviours::{AltitudeFloor, AvoidanceTask, BankToTurn, DestinationTask};
use crate::error::{GuidanceError, param};
use crate::mode::{ModeInputs, ModeLogic, ModeReason, enters, lambda_rad, next_mode};
use crate::task::{LineOfSightFrame, Subtask, TaskContext, TaskFrame, TaskOutput, compose};
use glam::{DQuat, DVec3};
use quatvo_geometry::{
    AvoidConfig, AvoidOutcome, Avoidance, AvoidanceCase, AvoidancePlane, ConicShape, GeometryError,
    Intruder, MAX_PLANES, Ownship, PlaneSolution, PlaneSource, SFrame, VoCone, avoid,
    select_avoidance, solve_plane,
};
use quatvo_math::shortest_arc_from_x;

/// Which avoidance plane is used (Simulations 1 and 2).
#[derive(Clone, Debug, PartialEq)]
pub enum PlanePolicy {
    /// Simulation 1: every guidance period, the smallest |α| over these
    /// planes (δ, rad), with the fallback of `quatvo_geometry::select_avoidance`.
    Updated {
        /// The plane set 𝒜𝒢, rad.
        planes_rad: Vec<f64>,
    },
    /// Simulation 2: always the one plane δ, rad, whatever its section.
    Fixed {
        /// δ, rad.
        delta_rad: f64,
    },
}

/// How one guidance step treats several obstacles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Decision {
    /// Every obstacle within d_safe enters one decision over the union of
    /// their VOs (`quatvo_geometry::avoid`); the mode ends when no obstacle
    /// within d_safe is still closing (λ > λ* for none).
    #[default]
    AllThreats,
    /// The paper's: one obstacle at a time (the latched one, else the most
    /// urgent), with Algorithm 1's plane selection and eq. 19's test.
    MostUrgent,
}

/// Who takes the avoidance against a cooperative intruder (another UAV
/// that runs the same guidance).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Responsibility {
    /// Each UAV avoids every other as if it did not avoid at all (the VO of
    /// its current velocity). The safe default: it needs nothing of the
    /// other.
    #[default]
    Full,
    /// Each takes half (the reciprocal velocity obstacle of van den Berg,
    /// Lin and Manocha, ICRA 2008): the cone's apex is the mean of the two
    /// velocities, so a velocity is chosen that leaves the VO once the other
    /// has done its half.
    Reciprocal,
}

/// The aircraft's response to a new velocity, as an equivalent delay: a
/// rotation of the velocity by α is flown like the old velocity for
/// `δ(α) = delay_s + tan(|α|/2)/turn_rate` followed by the new one at once
/// (the delay-then-switch asymptote of the acceleration-velocity obstacle
/// of van den Berg, Snape, Guy and Manocha, ICRA 2011; docs/deviations.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    /// The part that does not depend on the turn (half the roll-in), s.
    pub delay_s: f64,
    /// The turn rate, rad/s (0: no turn term).
    pub turn_rate_rad_s: f64,
}

impl Response {
    /// The paper's: the new velocity at once.
    pub const INSTANT: Self = Self {
        delay_s: 0.0,
        turn_rate_rad_s: 0.0,
    };

    /// Checks both terms: zero or positive, and at most 10³.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        use quatvo_math::require::{bounded, non_negative};
        param(
            "response.delay_s",
            non_negative(self.delay_s).and_then(|_| bounded(&[self.delay_s], 1e3)),
        )?;
        param(
            "response.turn_rate_rad_s",
            non_negative(self.turn_rate_rad_s).and_then(|_| bounded(&[self.turn_rate_rad_s], 1e3)),
        )?;
        Ok(())
    }

    /// δ(α), s.
    #[must_use]
    pub fn delay_for_s(&self, alpha_rad: f64) -> f64 {
        let turn = if self.turn_rate_rad_s > 0.0 {
            (0.5 * alpha_rad.abs().min(3.1)).tan() / self.turn_rate_rad_s
        } else {
            0.0
        };
        self.delay_s + turn
    }
}

/// The guidance parameters (Table 1 and Algorithm 1, line 1).
#[derive(Clone, Debug, PartialEq)]
pub struct GuidanceConfig {
    /// Destination p_d^n, m.
    pub goal_n: DVec3,
    /// Whether obstacles are avoided at all.
    pub avoidance_enabled: bool,
    /// r_ps, m.
    pub protected_radius_m: f64,
    /// d_safe, m.
    pub safe_distance_m: f64,
    /// λ*, rad.
    pub lambda_star_rad: f64,
    /// α_max, rad, in (0, π).
    pub alpha_max_rad: f64,
    /// The plane policy.
    pub plane_policy: PlanePolicy,
    /// How eq. 15 is evaluated.
    pub mode_logic: ModeLogic,
    /// How several obstacles are treated.
    pub decision: Decision,
    /// Who avoids a cooperative intruder.
    pub responsibility: Responsibility,
    /// How the destination task's e-frame is built (eqs. 27–28 or level).
    pub destination_frame: LineOfSightFrame,
    /// Look-ahead time T, s (0: none, the paper's range gate only). An
    /// obstacle is also a threat within `r_ps + T·‖v_UAV − v_OBS‖`: at the
    /// current relative speed it could reach the protected sphere within T.
    pub lookahead_time_s: f64,
    /// How long the UAV takes to reach a new velocity ([`Response`]; the
    /// paper's VO: [`Response::INSTANT`]).
    pub response: Response,
    /// The guidance period τ, s: the avoidance point starts v_avo·τ ahead of
    /// the UAV, so its line of sight is never zero.
    pub period_s: f64,
    /// An altitude floor above flat ground (`None`: no ground).
    pub altitude_floor: Option<AltitudeFloor>,
    /// Bank-to-turn on top of every other task (`None`: the composed
    /// frame's own roll, as in the paper).
    pub bank_to_turn: Option<BankToTurn>,
}

impl GuidanceConfig {
    /// Checks every field: each against its own range, then d_safe > r_ps.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        use quatvo_math::require::{bounded, in_open_range, in_range, non_negative, positive};
        param("goal_n", bounded(&self.goal_n.to_array(), MAX_POSITION_M))?;
        param("protected_radius_m", positive(self.protected_radius_m))?;
        param("safe_distance_m", positive(self.safe_distance_m))?;
        param("period_s", positive(self.period_s))?;
        param(
            "lookahead_time_s",
            non_negative(self.lookahead_time_s)
                .and_then(|_| bounded(&[self.lookahead_time_s], 1e4)),
        )?;
        self.response.validate()?;
        let pi = core::f64::consts::PI;
        param("lambda_star_rad", in_range(self.lambda_star_rad, 0.0, pi))?;
        param("alpha_max_rad", in_open_range(self.alpha_max_rad, 0.0, pi))?;
        match &self.plane_policy {
            PlanePolicy::Updated { planes_rad } => {
                if planes_rad.is_empty() {
                    return Err(GuidanceError::Inconsistent {
                        name: "planes_rad",
                        problem: "must list at least one plane",
                    });
                }
                const _: () = assert!(MAX_PLANES == 32, "the message below says 32");
                if planes_rad.len() > MAX_PLANES {
                    return Err(GuidanceError::Inconsistent {
                        name: "planes_rad",
                        problem: "must list at most 32 planes (one decision's limit)",
                    });
                }
                param("planes_rad", bounded(planes_rad, 2.0 * pi))?;
            }
            PlanePolicy::Fixed { delta_rad } => {
                param("delta_rad", bounded(&[*delta_rad], 2.0 * pi))?;
            }
        }
        if let Some(f) = &self.altitude_floor {
            param(
                "altitude_floor.ground_z_m",
                bounded(&[f.ground_z_m], MAX_POSITION_M),
            )?;
            param(
                "altitude_floor.floor_height_m",
                non_negative(f.floor_height_m).and_then(|_| bounded(&[f.floor_height_m], 1e4)),
            )?;
            param(
                "altitude_floor.climb_deg_per_m",
                positive(f.climb_deg_per_m).and_then(|_| bounded(&[f.climb_deg_per_m], 90.0)),
            )?;
        }
        if let Some(b) = &self.bank_to_turn {
            param(
                "bank_to_turn.max_bank_rad",
                in_open_range(b.max_bank_rad, 0.0, 0.5 * pi),
            )?;
            param(
                "bank_to_turn.heading_time_s",
                positive(b.heading_time_s).and_then(|_| bounded(&[b.heading_time_s], 1e3)),
            )?;
            param(
                "bank_to_turn.gravity_m_s2",
                positive(b.gravity_m_s2).and_then(|_| bounded(&[b.gravity_m_s2], 1e3)),
            )?;
        }
        if self.safe_distance_m <= self.protected_radius_m {
            return Err(GuidanceError::Inconsistent {
                name: "safe_distance_m",
                problem: "must be larger than the protected radius r_ps",
            });
        }
        Ok(())
    }
}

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
fn response_fixed_point<T>(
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

/// The threat gate, m: the range within which an obstacle is a threat.
/// It is d_safe (the paper's range gate), or, with a look-ahead time T, the
/// range from which the obstacle could reach the protected sphere (radius
/// `protected_radius_m`) within T at the current relative speed, if that is
/// larger: `max(d_safe, r + T·‖v_UAV − v_OBS‖)`. The guidance's decision
/// and the campaign's early end both use this one function.
#[must_use]
pub fn threat_range_m(
    safe_distance_m: f64,
    protected_radius_m: f64,
    lookahead_time_s: f64,
    relative_speed_m_s: f64,
) -> f64 {
    safe_distance_m.max(protected_radius_m + lookahead_time_s * relative_speed_m_s)
}

/// The largest position coordinate the guidance accepts, m (10,000 km).
pub const MAX_POSITION_M: f64 = 1e7;

/// What the guidance may know of the UAV: kinematics only, never the plant
/// (n-frame, NED).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicState {
    /// Position p^n, m.
    pub p_n: DVec3,
    /// Velocity v^n, m/s.
    pub v_n: DVec3,
    /// Attitude q_nb (body FRD to n).
    pub q_nb: DQuat,
}

impl KinematicState {
    /// The velocity in the body frame, v^b = q_nb⁻¹ v^n, m/s.
    #[must_use]
    pub fn v_b(&self) -> DVec3 {
        self.q_nb.inverse() * self.v_n
    }
}

/// An obstacle as the guidance sees it at one instant (Assumption 3: exact
/// by default), n-frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleState {
    /// Position p_OBS^n, m.
    pub p_n: DVec3,
    /// Velocity v_OBS^n, m/s.
    pub v_n: DVec3,
    /// Whether it is another UAV running this guidance (it may then take
    /// its share of the avoidance, [`Responsibility`]).
    pub cooperative: bool,
    /// Its own protected radius, m (`None`: the configuration's r_ps).
    pub protected_radius_m: Option<f64>,
}

/// The plane the avoidance velocity came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneChoice {
    /// δ, rad.
    pub delta_rad: f64,
    /// α, rad.
    pub alpha_rad: f64,
    /// Fig. 5 case (one obstacle; `Clear` also when the union is clear).
    pub case: Option<AvoidanceCase>,
    /// Section shape (one obstacle).
    pub shape: Option<ConicShape>,
    /// Which step of the selection chose it (configured or refined planes,
    /// or least bad).
    pub source: Option<PlaneSource>,
    /// The outcome of the several-obstacle decision, if it was one.
    pub outcome: Option<AvoidOutcome>,
}

/// What one guidance step decided, and why (Algorithm 1, lines 4–21).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidanceCommand {
    /// Time, s.
    pub t_s: f64,
    /// The mode flag Y: avoidance on.
    pub avoiding: bool,
    /// Why the mode is what it is.
    pub reason: ModeReason,
    /// The obstacle acted on (index into the obstacle list), if any is near.
    pub obstacle: Option<usize>,
    /// Its separation, m.
    pub distance_m: Option<f64>,
    /// Its λ, rad.
    pub lambda_rad: Option<f64>,
    /// The UAV is inside the protected sphere (no VO cone exists); the last
    /// avoidance velocity is kept.
    pub in_conflict: bool,
    /// When the current avoidance began (t₀ of eq. 25), s.
    pub avoidance_started_s: Option<f64>,
    /// v_avo, n-frame, m/s (while avoiding).
    pub v_avo_n: Option<DVec3>,
    /// p_avo, n-frame, m (while avoiding).
    pub p_avo_n: Option<DVec3>,
    /// The plane used (while avoiding and a cone exists).
    pub plane: Option<PlaneChoice>,
    /// The desired frame d at `t_s`: q_nd and ω_nd^d (eq. 39).
    pub desired: TaskFrame,
    /// Task 1's output, q_ne and ω_ne^e.
    pub destination: TaskOutput,
    /// Task 2's output, q_ea and ω_ea^a (identity when not avoiding).
    pub avoidance: TaskOutput,
}

/// The guidance: holds the mode, the avoidance point and the obstacle acted
/// on between steps.
pub struct Guidance {
    config: GuidanceConfig,
    destination: DestinationTask,
    avoidance: AvoidanceTask,
    extra: Vec<Box<dyn Subtask + Send>>,
    obstacle: Option<usize>,
    started_s: Option<f64>,
    source: Option<Box<dyn VelocitySource>>,
}

/// Another way of choosing the avoidance velocity (a baseline such as
/// ORCA): while the mode is on, it replaces the VO decision; the mode
/// logic, the avoidance task and everything below stay quatvo's. Used with
/// `Decision::AllThreats`.
pub trait VelocitySource: Send {
    /// A short name, for records.
    fn name(&self) -> &'static str;
    /// The avoidance velocity for `state` against the intruders within
    /// range (n-frame, m/s), each with its protected radius; `None` keeps
    /// the last one.
    fn velocity(
        &mut self,
        state: &KinematicState,
        intruders: &[(ObstacleState, f64)],
    ) -> Option<DVec3>;
}

impl core::fmt::Debug for Guidance {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Guidance")
            .field("config", &self.config)
            .field("avoidance", &self.avoidance)
            .field(
                "extra",
                &self.extra.iter().map(|t| t.name()).collect::<Vec<_>>(),
            )
            .finish()
    }
}

struct Assessment {
    index: usize,
    distance_m: f64,
    /// The threat range of [`Guidance::gate_m`], m.
    gate_m: f64,
    in_vo: bool,
    lambda_rad: f64,
    hit_time_s: f64,
}

impl Assessment {
    fn inputs(&self) -> ModeInputs {
        ModeInputs {
            distance_m: self.distance_m,
            in_vo: self.in_vo,
            lambda_rad: self.lambda_rad,
        }
    }
}

impl Guidance {
    /// A guidance with the paper's two behaviours.
    pub fn new(config: GuidanceConfig) -> Result<Self, GuidanceError> {
        config.validate()?;
        Ok(Self {
            destination: DestinationTask {
                goal_n: config.goal_n,
                frame: config.destination_frame,
            },
            avoidance: AvoidanceTask::default(),
            extra: Vec::new(),
            source: None,
            obstacle: None,
            started_s: None,
            config,
        })
    }

    /// Appends a subtask after (that is, above) the paper's two: it is
    /// expressed in the a-frame and subsumes both.
    #[must_use]
    pub fn with_subtask(mut self, task: Box<dyn Subtask + Send>) -> Self {
        self.extra.push(task);
        self
    }

    /// Replaces the VO decision by `source` while avoiding (a baseline).
    pub fn set_velocity_source(&mut self, source: Box<dyn VelocitySource>) {
        self.source = Some(source);
    }

    /// Appends a subtask in place (see [`Self::with_subtask`]).
    pub fn push_subtask(&mut self, task: Box<dyn Subtask + Send>) {
        self.extra.push(task);
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &GuidanceConfig {
        &self.config
    }

    /// Whether avoidance mode is on.
    #[must_use]
    pub fn avoiding(&self) -> bool {
        self.avoidance.active
    }

    /// The desired frame at `t_s` for `state`, with the latest decisions
    /// (mode, v_avo) held: eqs. 25–39 re-evaluated between guidance steps.
    /// Returns q_nd with ω_nd^d, and the outputs of tasks 1 and 2.
    pub fn desired(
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

    /// The apex of `o`'s cone for a UAV at velocity `v`: `o`'s velocity, or
    /// with reciprocal responsibility for a cooperative `o`, the mean of the
    /// two velocities.
    fn apex_n(&self, v: DVec3, o: &ObstacleState) -> DVec3 {
        if o.cooperative && self.config.responsibility == Responsibility::Reciprocal {
            0.5 * (v + o.v_n)
        } else {
            o.v_n
        }
    }

    /// The range within which `o` is a threat, m ([`threat_range_m`]).
    fn gate_m(&self, v: DVec3, o: &ObstacleState) -> f64 {
        let c = &self.config;
        threat_range_m(
            c.safe_distance_m,
            self.radius_m(o),
            c.lookahead_time_s,
            (v - o.v_n).length(),
        )
    }

    /// `o`'s protected radius, m: its own, else r_ps.
    fn radius_m(&self, o: &ObstacleState) -> f64 {
        o.protected_radius_m
            .unwrap_or(self.config.protected_radius_m)
    }

    /// The positions the cone is built from: the UAV's and `o`'s after the
    /// response delay `d` (s) on their current velocities (now, without
    /// one, or if they would then be in conflict).
    fn cone_positions(&self, p: DVec3, v: DVec3, o: &ObstacleState, d: f64) -> (DVec3, DVec3) {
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
    fn cone(
        &self,
        p: DVec3,
        v: DVec3,
        o: &ObstacleState,
        alpha: f64,
    ) -> Result<VoCone, GeometryError> {
        let d = self.config.response.delay_for_s(alpha);
        let (p2, o2) = self.cone_positions(p, v, o, d);
        VoCone::new(p2, o2, self.apex_n(v, o), self.radius_m(o))
    }

    fn assess(&self, p: DVec3, v: DVec3, i: usize, o: &ObstacleState) -> Assessment {
        let distance_m = (o.p_n - p).length();
        let cone = self.cone(p, v, o, 0.0).ok();
        Assessment {
            index: i,
            distance_m,
            gate_m: self.gate_m(v, o),
            in_vo: cone.is_none_or(|c| c.contains(v)),
            lambda_rad: lambda_rad(p, v, o.p_n, o.v_n),
            hit_time_s: cone
                .and_then(|c| c.hit_time_s(v, f64::MAX))
                .unwrap_or(if cone.is_none() { 0.0 } else { f64::INFINITY }),
        }
    }

    /// The obstacle to act on: the latched one while avoiding; otherwise
    /// one for which eq. 15 holds, soonest hit first, else the nearest.
    fn choose(&self, p: DVec3, v: DVec3, obstacles: &[ObstacleState]) -> Option<Assessment> {
        let cfg = &self.config;
        if !cfg.avoidance_enabled || obstacles.is_empty() {
            return None;
        }
        let latched = self
            .obstacle
            .filter(|i| self.avoidance.active && *i < obstacles.len());
        if let Some(i) = latched {
            return Some(self.assess(p, v, i, &obstacles[i]));
        }
        let urgent = |x: &Assessment| enters(&x.inputs(), x.gate_m, cfg.lambda_star_rad);
        obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| self.assess(p, v, i, o))
            .min_by(|a, b| {
                urgent(b)
                    .cmp(&urgent(a))
                    .then(a.hit_time_s.total_cmp(&b.hit_time_s))
                    .then(a.distance_m.total_cmp(&b.distance_m))
            })
    }

    /// Eqs. 22–23 over the plane policy for `cone`.
    fn solve(
        &self,
        state: &KinematicState,
        cone: &VoCone,
    ) -> Result<(PlaneSolution, Option<PlaneSource>), GeometryError> {
        let cfg = &self.config;
        let q_ns = state.q_nb * shortest_arc_from_x(state.v_b()).unwrap_or(DQuat::IDENTITY);
        let frame = SFrame::from_quat(q_ns);
        let v = state.v_n;
        match &cfg.plane_policy {
            PlanePolicy::Updated { planes_rad } => {
                select_avoidance(cone, &frame, v, planes_rad, cfg.alpha_max_rad)
                    .map(|s| (s.solution, Some(s.source)))
            }
            PlanePolicy::Fixed { delta_rad } => solve_plane(
                cone,
                &AvoidancePlane::new(&frame, *delta_rad),
                v,
                cfg.alpha_max_rad,
            )
            .map(|s| (s, None)),
        }
    }

    /// Eqs. 22–23 for `o` with the response: solved on the cone after the
    /// delay of no turn, then again after the delay of the turn found, to
    /// the fixed point α = solve(δ(α)) (at most [`RESPONSE_ITERATIONS`];
    /// the last solution whose cone exists).
    fn solve_kinodynamic(
        &self,
        state: &KinematicState,
        o: &ObstacleState,
    ) -> Result<(PlaneSolution, Option<PlaneSource>), GeometryError> {
        let (p, v) = (state.p_n, state.v_n);
        let first = self.solve(state, &self.cone(p, v, o, 0.0)?)?;
        if self.config.response.turn_rate_rad_s == 0.0 {
            return Ok(first);
        }
        Ok(response_fixed_point(
            first,
            |s| s.0.alpha_rad,
            |s| s.1 == Some(PlaneSource::LeastBad),
            |alpha| {
                self.cone(p, v, o, alpha)
                    .and_then(|c| self.solve(state, &c))
                    .ok()
            },
        ))
    }

    /// Avoidance is on for obstacle `o`: a new v_avo (or the last one kept
    /// when no cone exists). Returns the plane used and whether the UAV is
    /// inside the protected sphere.
    fn avoid(
        &mut self,
        t_s: f64,
        state: &KinematicState,
        o: &ObstacleState,
        was: bool,
    ) -> (Option<PlaneChoice>, bool) {
        let (p, v) = (state.p_n, state.v_n);
        match self.solve_kinodynamic(state, o) {
            Err(e @ GeometryError::InConflict { .. }) => {
                if !was {
                    self.start_avoidance(t_s, p, v);
                }
                (None, matches!(e, GeometryError::InConflict { .. }))
            }
            Ok((s, source)) => {
                if was && self.config.mode_logic == ModeLogic::Latched {
                    self.avoidance.update_velocity(t_s, s.velocity_n);
                } else {
                    self.start_avoidance(t_s, p, s.velocity_n);
                }
                let choice = PlaneChoice {
                    delta_rad: s.delta_rad,
                    alpha_rad: s.alpha_rad,
                    case: Some(s.case),
                    shape: Some(s.section.shape),
                    source,
                    outcome: None,
                };
                (Some(choice), false)
            }
            // Zero speed: nothing to rotate; keep what we had.
            Err(_) => {
                if !was {
                    self.start_avoidance(t_s, p, v);
                }
                (None, false)
            }
        }
    }

    /// One guidance step (Algorithm 1, lines 4–21) at time `t_s`.
    ///
    /// Picks the obstacle to act on (the latched one while avoiding;
    /// otherwise the one that would be hit soonest, or the nearest),
    /// updates the mode (eq. 15), and while avoiding solves for v_avo
    /// (eqs. 22–23 over the plane policy), advances the avoidance point
    /// (eq. 25) and builds q_nd (eq. 39).
    pub fn step(
        &mut self,
        t_s: f64,
        state: &KinematicState,
        obstacles: &[ObstacleState],
    ) -> GuidanceCommand {
        if self.config.decision == Decision::AllThreats {
            return self.step_all(t_s, state, obstacles);
        }
        let cfg = &self.config;
        let chosen = self.choose(state.p_n, state.v_n, obstacles);
        let (mut reason, mut plane, mut in_conflict) = (ModeReason::Far, None, false);
        match &chosen {
            Some(a) => {
                let was = self.avoidance.active;
                let (on, why) = next_mode(
                    cfg.mode_logic,
                    was,
                    &a.inputs(),
                    a.gate_m,
                    cfg.lambda_star_rad,
                );
                reason = why;
                if on {
                    (plane, in_conflict) = self.avoid(t_s, state, &obstacles[a.index], was);
                    self.obstacle = Some(a.index);
                } else {
                    self.stop_avoidance();
                }
            }
            None => self.stop_avoidance(),
        }
        self.command(t_s, state, chosen.as_ref(), reason, plane, in_conflict)
    }

    /// The command after a step's decisions.
    fn command(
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

    /// The mode over every obstacle, by the one mode rule ([`next_mode`]):
    /// enter when one obstacle satisfies eq. 15; latched, stay while an
    /// obstacle within its threat range (d_safe, or the look-ahead's) is
    /// still closing (λ ≥ λ*).
    fn mode_all(&self, all: &[Assessment]) -> (bool, ModeReason) {
        let cfg = &self.config;
        let star = cfg.lambda_star_rad;
        // Eq. 15 on the one obstacle that decides it: one that enters; else
        // the most closing one within range (it keeps a latched mode on,
        // or says why the mode is off); else the nearest (out of range).
        let entering = all.iter().find(|a| enters(&a.inputs(), a.gate_m, star));
        let nearest_closing = all
            .iter()
            .filter(|a| a.distance_m <= a.gate_m)
            .max_by(|a, b| a.lambda_rad.total_cmp(&b.lambda_rad));
        let nearest = all
            .iter()
            .min_by(|a, b| a.distance_m.total_cmp(&b.distance_m));
        match entering.or(nearest_closing).or(nearest) {
            Some(a) => {
                let was = self.avoidance.active;
                next_mode(cfg.mode_logic, was, &a.inputs(), a.gate_m, star)
            }
            None => (false, ModeReason::Far),
        }
    }

    /// One guidance step with every obstacle within d_safe in one decision
    /// ([`Decision::AllThreats`]).
    fn step_all(
        &mut self,
        t_s: f64,
        state: &KinematicState,
        obstacles: &[ObstacleState],
    ) -> GuidanceCommand {
        let (p, v) = (state.p_n, state.v_n);
        if !self.config.avoidance_enabled || obstacles.is_empty() {
            self.stop_avoidance();
            return self.command(t_s, state, None, ModeReason::Far, None, false);
        }
        let all: Vec<Assessment> = obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| self.assess(p, v, i, o))
            .collect();
        // Reported: the one that would be hit soonest, else the nearest.
        let chosen = all.iter().min_by(|a, b| {
            a.hit_time_s
                .total_cmp(&b.hit_time_s)
                .then(a.distance_m.total_cmp(&b.distance_m))
        });
        let (on, reason) = self.mode_all(&all);
        if !on {
            self.stop_avoidance();
            return self.command(t_s, state, chosen, reason, None, false);
        }
        let was = self.avoidance.active;
        let (plane, in_conflict) = self.avoid_all(t_s, state, obstacles, was);
        self.command(t_s, state, chosen, reason, plane, in_conflict)
    }

    /// The intruders within range for a turn by α: each at its position
    /// relative to the UAV after δ(α) (only the relative position shapes a
    /// cone).
    fn intruders_at(
        &self,
        state: &KinematicState,
        obstacles: &[ObstacleState],
        alpha: f64,
    ) -> Vec<Intruder> {
        let (p, v) = (state.p_n, state.v_n);
        let d = self.config.response.delay_for_s(alpha);
        obstacles
            .iter()
            .filter(|o| (o.p_n - p).length() <= self.gate_m(v, o))
            .map(|o| {
                let (p2, o2) = self.cone_positions(p, v, o, d);
                Intruder {
                    p_n: p + (o2 - p2),
                    v_n: self.apex_n(v, o),
                    protected_radius_m: self.radius_m(o),
                }
            })
            .collect()
    }

    /// The decision over every intruder in range, with the response as in
    /// [`Self::solve_kinodynamic`].
    fn decide_all(
        &self,
        state: &KinematicState,
        obstacles: &[ObstacleState],
    ) -> Result<Avoidance, GeometryError> {
        let cfg = &self.config;
        let q_ns = state.q_nb * shortest_arc_from_x(state.v_b()).unwrap_or(DQuat::IDENTITY);
        let own = Ownship {
            p_n: state.p_n,
            v_n: state.v_n,
            frame: SFrame::from_quat(q_ns),
        };
        let fixed;
        let (planes, refine): (&[f64], bool) = match &cfg.plane_policy {
            PlanePolicy::Updated { planes_rad } => (planes_rad, true),
            PlanePolicy::Fixed { delta_rad } => {
                fixed = [*delta_rad];
                (&fixed, false)
            }
        };
        let ac = AvoidConfig {
            planes_rad: planes,
            alpha_max_rad: cfg.alpha_max_rad,
            refine,
        };
        let first = avoid(&own, &self.intruders_at(state, obstacles, 0.0), &ac)?;
        if cfg.response.turn_rate_rad_s == 0.0 {
            return Ok(first);
        }
        Ok(response_fixed_point(
            first,
            |a| a.alpha_rad,
            |a| matches!(a.outcome, AvoidOutcome::LeastBad { .. }),
            |alpha| avoid(&own, &self.intruders_at(state, obstacles, alpha), &ac).ok(),
        ))
    }

    /// v_avo from every obstacle within range; the last one is kept while
    /// the UAV is inside a protected sphere (or the speed is zero).
    fn avoid_all(
        &mut self,
        t_s: f64,
        state: &KinematicState,
        obstacles: &[ObstacleState],
        was: bool,
    ) -> (Option<PlaneChoice>, bool) {
        let (p, v) = (state.p_n, state.v_n);
        if self.source.is_some() {
            return self.avoid_by_source(t_s, state, obstacles, was);
        }
        let cfg = &self.config;
        match self.decide_all(state, obstacles) {
            Ok(a) => {
                if was && cfg.mode_logic == ModeLogic::Latched {
                    self.avoidance.update_velocity(t_s, a.velocity_n);
                } else {
                    self.start_avoidance(t_s, p, a.velocity_n);
                }
                let (case, source) = match a.outcome {
                    AvoidOutcome::Clear => (Some(AvoidanceCase::Clear), None),
                    AvoidOutcome::Free { source } => (None, Some(source)),
                    AvoidOutcome::LeastBad { .. } => (None, Some(PlaneSource::LeastBad)),
                };
                let choice = PlaneChoice {
                    delta_rad: a.delta_rad,
                    alpha_rad: a.alpha_rad,
                    case,
                    shape: None,
                    source,
                    outcome: Some(a.outcome),
                };
                (Some(choice), false)
            }
            Err(e) => {
                if !was {
                    self.start_avoidance(t_s, p, v);
                }
                (None, matches!(e, GeometryError::InConflict { .. }))
            }
        }
    }

    /// [`Self::avoid_all`] with the velocity from the source.
    fn avoid_by_source(
        &mut self,
        t_s: f64,
        state: &KinematicState,
        obstacles: &[ObstacleState],
        was: bool,
    ) -> (Option<PlaneChoice>, bool) {
        let (p, v) = (state.p_n, state.v_n);
        let near: Vec<(ObstacleState, f64)> = obstacles
            .iter()
            .filter(|o| (o.p_n - p).length() <= self.gate_m(v, o))
            .map(|o| (*o, self.radius_m(o)))
            .collect();
        let in_conflict = near.iter().any(|(o, r)| (o.p_n - p).length() < *r);
        let chosen = self.source.as_mut().and_then(|s| s.velocity(state, &near));
        match (chosen, was && self.config.mode_logic == ModeLogic::Latched) {
            (Some(vel), true) => self.avoidance.update_velocity(t_s, vel),
            (Some(vel), false) => self.start_avoidance(t_s, p, vel),
            (None, false) => self.start_avoidance(t_s, p, v),
            (None, true) => {}
        }
        (None, in_conflict)
    }

    fn stop_avoidance(&mut self) {
        self.avoidance.active = false;
        self.obstacle = None;
        self.started_s = None;
    }

    fn start_avoidance(&mut self, t_s: f64, p_n: DVec3, v_avo_n: DVec3) {
        self.started_s = Some(t_s);
        self.avoidance = AvoidanceTask {
            active: true,
            point_n: p_n + v_avo_n * self.config.period_s,
            velocity_n: v_avo_n,
            t_ref_s: t_s,
        };
    }
}
