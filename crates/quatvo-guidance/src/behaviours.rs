//! The paper's two behaviours (§4.1 and §4.2) as subtasks.

use crate::task::{
    LineOfSightFrame, Subtask, TaskContext, TaskFrame, TaskOutput, line_of_sight_task, point_task,
};
use glam::{DQuat, DVec3, EulerRot};

/// Behaviour 1, destination tracking (eqs. 26–33): the e-frame, whose x-axis
/// points at the destination p_d.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DestinationTask {
    /// Destination p_d^n, m.
    pub goal_n: DVec3,
    /// How the e-frame is built from the line of sight (the paper's
    /// shortest arc, or level).
    pub frame: LineOfSightFrame,
}

impl Subtask for DestinationTask {
    fn boxed_clone(&self) -> Option<Box<dyn Subtask + Send>> {
        Some(Box::new(*self))
    }

    fn name(&self) -> &'static str {
        "destination"
    }

    fn evaluate(&mut self, ctx: &TaskContext, above: &TaskFrame) -> TaskOutput {
        line_of_sight_task(ctx, above, self.goal_n, DVec3::ZERO, self.frame)
    }
}

/// Behaviour 2, obstacle avoidance (eqs. 25, 34–38): the a-frame, whose
/// x-axis points at the avoidance point, which moves at v_avo (eq. 25).
/// Inactive, it is the identity (Algorithm 1, line 20).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AvoidanceTask {
    /// Whether avoidance mode is on.
    pub active: bool,
    /// The avoidance point p_avo^n at time `t_ref_s`, m.
    pub point_n: DVec3,
    /// The avoidance velocity v_avo^n, m/s.
    pub velocity_n: DVec3,
    /// The time at which `point_n` holds, s.
    pub t_ref_s: f64,
}

impl AvoidanceTask {
    /// The avoidance point at time `t_s` (eq. 25 with v_avo held since
    /// `t_ref_s`), m.
    #[must_use]
    pub fn point_at(&self, t_s: f64) -> DVec3 {
        self.point_n + self.velocity_n * (t_s - self.t_ref_s)
    }

    /// Moves the reference time to `t_s` and switches to a new avoidance
    /// velocity: eq. 25's integral with a piecewise-constant v_avo.
    pub fn update_velocity(&mut self, t_s: f64, velocity_n: DVec3) {
        self.point_n = self.point_at(t_s);
        self.t_ref_s = t_s;
        self.velocity_n = velocity_n;
    }
}

impl Subtask for AvoidanceTask {
    fn boxed_clone(&self) -> Option<Box<dyn Subtask + Send>> {
        Some(Box::new(*self))
    }

    fn name(&self) -> &'static str {
        "avoidance"
    }

    fn evaluate(&mut self, ctx: &TaskContext, above: &TaskFrame) -> TaskOutput {
        if !self.active {
            return TaskOutput::IDENTITY;
        }
        point_task(ctx, above, self.point_at(ctx.t_s), self.velocity_n)
    }
}

/// A floor above flat ground: while the UAV is lower than
/// `floor_height_m` above the ground (NED z `ground_z_m`), the desired
/// direction climbs at least `climb_deg_per_m` per metre of deficit (at
/// most 20°), keeping its heading. Above the floor it is the identity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AltitudeFloor {
    /// The ground's NED z, m (altitude is −z).
    pub ground_z_m: f64,
    /// The floor's height above the ground, m.
    pub floor_height_m: f64,
    /// Climb angle per metre below the floor, degrees per m.
    pub climb_deg_per_m: f64,
    /// The all-threats decision's horizon for the floor, s: no candidate
    /// velocity whose straight path reaches the floor within it
    /// ([`quatvo_geometry::Floor`]); 0: the decision ignores the floor,
    /// which this subtask's climb alone keeps.
    pub decision_horizon_s: f64,
}

impl AltitudeFloor {
    /// The floor as the decision keeps it, if it does.
    #[must_use]
    pub fn decision_floor(&self) -> Option<quatvo_geometry::Floor> {
        (self.decision_horizon_s > 0.0).then_some(quatvo_geometry::Floor {
            z_n_m: self.ground_z_m - self.floor_height_m,
            horizon_s: self.decision_horizon_s,
        })
    }
}

/// The steepest climb an [`AltitudeFloor`] asks for, rad (20°).
pub const FLOOR_MAX_CLIMB_RAD: f64 = 20.0 * core::f64::consts::PI / 180.0;

impl Subtask for AltitudeFloor {
    fn boxed_clone(&self) -> Option<Box<dyn Subtask + Send>> {
        Some(Box::new(*self))
    }

    fn name(&self) -> &'static str {
        "altitude-floor"
    }

    fn evaluate(&mut self, ctx: &TaskContext, above: &TaskFrame) -> TaskOutput {
        let height = self.ground_z_m - ctx.p_n.z;
        let deficit = self.floor_height_m - height;
        if deficit <= 0.0 {
            return TaskOutput::IDENTITY;
        }
        let gamma_min = (self.climb_deg_per_m.to_radians() * deficit).min(FLOOR_MAX_CLIMB_RAD);
        climb_at_least(above, gamma_min)
    }
}

/// The rotation that lifts `above`'s x-axis to the climb angle `gamma_min`
/// (rad, positive up), keeping its heading; the identity if it already
/// climbs at least that steeply. For floors and terrain subtasks, inside
/// this crate or outside it.
#[must_use]
pub fn climb_at_least(above: &TaskFrame, gamma_min: f64) -> TaskOutput {
    let x = above.q_n * DVec3::X;
    if (-x.z).clamp(-1.0, 1.0).asin() >= gamma_min {
        return TaskOutput::IDENTITY;
    }
    let heading = x.y.atan2(x.x);
    let (sg, cg) = gamma_min.sin_cos();
    let lifted = DVec3::new(cg * heading.cos(), cg * heading.sin(), -sg);
    let Ok(arc_n) = quatvo_math::shortest_arc(x, lifted, DVec3::Z) else {
        return TaskOutput::IDENTITY;
    };
    TaskOutput {
        q: above.q_n.inverse() * arc_n * above.q_n,
        w: DVec3::ZERO,
    }
}

/// Bank-to-turn: the desired attitude of a coordinated turn towards the
/// direction of the tasks below it. The heading error Δψ between that
/// direction and the velocity asks for a turn rate ω = Δψ/τ, limited to
/// the rate of the bank limit, ω_max = g·tan φ_max / V; the bank is the
/// coordinated one, tan φ = V·ω/g. The nose keeps the body's own heading
/// (the airflow, not the command, yaws it: β → 0) and the direction's
/// elevation, rolled to φ, and the frame turns at ω about the vertical.
/// Frames: n (NED); a positive φ is right wing down, turning right.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BankToTurn {
    /// The bank limit φ_max, rad, in (0, 90°).
    pub max_bank_rad: f64,
    /// The heading time constant τ, s.
    pub heading_time_s: f64,
    /// Gravity g, m/s².
    pub gravity_m_s2: f64,
}

impl BankToTurn {
    /// The commanded turn rate, rad/s (positive turning right), and bank,
    /// rad, for a heading error `dpsi` (rad, in [−π, π]) at speed `v` (m/s).
    #[must_use]
    pub fn turn(&self, dpsi: f64, v: f64) -> (f64, f64) {
        let g = self.gravity_m_s2;
        let w_max = g * self.max_bank_rad.tan() / v;
        let w = (dpsi / self.heading_time_s).clamp(-w_max, w_max);
        (w, (v * w / g).atan())
    }
}

impl Subtask for BankToTurn {
    fn boxed_clone(&self) -> Option<Box<dyn Subtask + Send>> {
        Some(Box::new(*self))
    }

    fn name(&self) -> &'static str {
        "bank-to-turn"
    }

    fn evaluate(&mut self, ctx: &TaskContext, above: &TaskFrame) -> TaskOutput {
        let u = above.q_n * DVec3::X;
        let v = ctx.v_n;
        let nose = ctx.q_nb * DVec3::X;
        // Squared, not `hypot`: three libm calls fewer at every control step
        // for guards against a vertical or stopped frame.
        let h2 = |a: DVec3| a.x * a.x + a.y * a.y;
        if h2(v) < 1.0 || h2(u) < 1e-12 || h2(nose) < 1e-12 {
            return TaskOutput::IDENTITY;
        }
        let psi_v = v.y.atan2(v.x);
        let dpsi = quatvo_math::wrap_pi(u.y.atan2(u.x) - psi_v);
        let (_, bank) = self.turn(dpsi, v.length());
        let theta = (-u.z).clamp(-1.0, 1.0).asin();
        let q_nd = DQuat::from_euler(EulerRot::ZYX, nose.y.atan2(nose.x), theta, bank);
        // The frame turns about the vertical (n's z, down) at the rate of a
        // coordinated turn at the bank flown now, g·tan φ / V: the heading
        // follows the roll as it builds up and decays.
        let roll = quatvo_math::roll_zyx_rad(ctx.q_nb);
        let limit = self.max_bank_rad;
        let w = self.gravity_m_s2 * roll.clamp(-limit, limit).tan() / v.length();
        let w_d = q_nd.inverse() * DVec3::new(0.0, 0.0, w);
        let q = (above.q_n.inverse() * q_nd).normalize();
        TaskOutput {
            q,
            w: w_d - q.inverse() * above.w,
        }
    }
}
