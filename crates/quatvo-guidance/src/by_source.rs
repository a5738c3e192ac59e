//! Baselines that choose the avoidance velocity themselves
//! ([`VelocitySource`], such as ORCA): while the mode is on, the source's
//! velocity replaces the VO decision; the mode logic (that of
//! [`Decision::AllThreats`](crate::Decision)), the avoidance task and
//! everything below stay quatvo's.

use crate::all_threats::Avoided;
use crate::policy::DecisionPolicy;
use crate::shared::Core;
use crate::state::{GuidanceCommand, KinematicState, ObstacleState};
use glam::DVec3;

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

/// The decision of [`Decision::AllThreats`](crate::Decision) with the
/// velocity from a [`VelocitySource`].
pub(crate) struct BySource(pub(crate) Box<dyn VelocitySource>);

impl DecisionPolicy for BySource {
    fn step(
        &mut self,
        core: &mut Core,
        t_s: f64,
        state: &KinematicState,
        obstacles: &[ObstacleState],
    ) -> GuidanceCommand {
        let source = &mut *self.0;
        core.step_all(t_s, state, obstacles, |c, t, s, o, was| {
            c.avoid_by_source(source, t, s, o, was)
        })
    }
}

impl Core {
    /// [`Core::avoid_all`] with the velocity from `source`.
    fn avoid_by_source(
        &mut self,
        source: &mut dyn VelocitySource,
        t_s: f64,
        state: &KinematicState,
        obstacles: &[ObstacleState],
        was: bool,
    ) -> Avoided {
        let (p, v) = (state.p_n, state.v_n);
        let near: Vec<(ObstacleState, f64)> = obstacles
            .iter()
            .filter(|o| (o.p_n - p).length() <= self.gate_m(v, o))
            .map(|o| (*o, self.radius_m(o)))
            .collect();
        let in_conflict = near.iter().any(|(o, r)| (o.p_n - p).length() < *r);
        let chosen = source.velocity(state, &near);
        match (chosen, was && self.config.mode_logic.latches()) {
            (Some(vel), true) => self.avoidance.update_velocity(t_s, vel),
            (Some(vel), false) => self.start_avoidance(t_s, p, vel),
            (None, false) => self.start_avoidance(t_s, p, v),
            (None, true) => {}
        }
        (None, in_conflict)
    }
}
