//! The paper's two behaviours (§4.1 and §4.2) as subtasks.

use crate::task::{
    LineOfSightFrame, Subtask, TaskContext, TaskFrame, TaskOutput, line_of_sight_task, point_task,
};
use glam::DVec3;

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
