//! The task hierarchy of §4: an ordered list of subtasks, each a rotation
//! (and its rate) relative to the frame composed from the tasks before it,
//! combined by quaternion multiplication (eq. 39, generalised).
//!
//! Order: the product runs from the first task to the last,
//! `q_nd = q_{n,1} ⊗ q_{1,2} ⊗ … ⊗ q_{k−1,k}`, so a later task is expressed
//! in the frame of the earlier ones and "subsumes" them: by Theorem 1 the
//! direction of the composite is set by the last task that is not the
//! identity. A finished or inactive subtask returns the identity and drops
//! out of the product.

use glam::{DQuat, DVec3};
use quatvo_math::shortest_arc_from_x;

/// What every subtask may look at: the UAV's position and velocity (n-frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskContext {
    /// Time, s.
    pub t_s: f64,
    /// UAV position p^n, m.
    pub p_n: DVec3,
    /// UAV velocity v^n, m/s.
    pub v_n: DVec3,
}

/// A frame of the hierarchy: its attitude relative to n and its rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskFrame {
    /// Frame vectors into n.
    pub q_n: DQuat,
    /// The frame's rate relative to n, in the frame's own coordinates, rad/s.
    pub w: DVec3,
}

impl TaskFrame {
    /// The n-frame itself.
    pub const INERTIAL: Self = Self {
        q_n: DQuat::IDENTITY,
        w: DVec3::ZERO,
    };

    /// This frame followed by a relative rotation `rel`: `q_n ⊗ rel.q`, with
    /// rate `R(rel.q)ᵀ w + rel.w` (eq. 39's second line).
    #[must_use]
    pub fn then(&self, rel: &TaskOutput) -> Self {
        Self {
            q_n: (self.q_n * rel.q).normalize(),
            w: rel.q.inverse() * self.w + rel.w,
        }
    }
}

/// One subtask's output, relative to the frame above it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskOutput {
    /// Rotation from the frame above to this task's frame (this task's
    /// vectors into the frame above).
    pub q: DQuat,
    /// This frame's rate relative to the frame above, in this frame, rad/s.
    pub w: DVec3,
}

impl TaskOutput {
    /// A finished or inactive subtask.
    pub const IDENTITY: Self = Self {
        q: DQuat::IDENTITY,
        w: DVec3::ZERO,
    };
}

/// A guidance behaviour. Implement this to add a subtask (an altitude floor,
/// a no-fly zone, …) without touching the rest of the hierarchy.
pub trait Subtask {
    /// A short name, for records.
    fn name(&self) -> &'static str;
    /// The task's rotation relative to `above`, the frame composed from the
    /// tasks before it.
    fn evaluate(&mut self, ctx: &TaskContext, above: &TaskFrame) -> TaskOutput;
}

/// Composes `tasks` in order (first = lowest priority) and returns the
/// desired frame d (`q_nd`, `ω_nd^d`). `outputs`, if given, receives each
/// task's own output (it must be at least as long as `tasks`).
pub fn compose(
    ctx: &TaskContext,
    tasks: &mut [&mut dyn Subtask],
    mut outputs: Option<&mut [TaskOutput]>,
) -> TaskFrame {
    let mut frame = TaskFrame::INERTIAL;
    for (i, task) in tasks.iter_mut().enumerate() {
        let out = task.evaluate(ctx, &frame);
        if let Some(o) = outputs.as_deref_mut()
            && i < o.len()
        {
            o[i] = out;
        }
        frame = frame.then(&out);
    }
    frame
}

/// The common geometry of both of the paper's behaviours: a frame whose
/// x-axis points from the UAV at a target point moving at `target_v_n`,
/// relative to `above` (eqs. 26–33 with `above = n` and a fixed target;
/// eqs. 34–38 with `above = e` and the avoidance point).
///
/// With `r^f` the line of sight in the frame above and
/// `ṙ^f = R_n^f (v_target − v_UAV) − ω × r^f`, the rotation is the shortest
/// arc from x to r^f (eqs. 27–28, 35–36) and the rate is the minimum-norm
/// solution `ω = S†(r)(−ṙ) = (r × ṙ)/‖r‖²` of eqs. 32–33 and 38, expressed in
/// the new frame. A zero line of sight gives the identity (the target is
/// reached).
#[must_use]
pub fn point_task(
    ctx: &TaskContext,
    above: &TaskFrame,
    target_p_n: DVec3,
    target_v_n: DVec3,
) -> TaskOutput {
    let to_f = above.q_n.inverse();
    let r = to_f * (target_p_n - ctx.p_n);
    let Ok(q) = shortest_arc_from_x(r) else {
        return TaskOutput::IDENTITY;
    };
    let r_dot = to_f * (target_v_n - ctx.v_n) - above.w.cross(r);
    let w_f = r.cross(r_dot) / r.length_squared();
    TaskOutput {
        q,
        w: q.inverse() * w_f,
    }
}
