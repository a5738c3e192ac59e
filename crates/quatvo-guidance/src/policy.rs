//! Decision policies: how one guidance step turns the obstacles into the
//! mode and the avoidance velocity. Each policy is a file of its own
//! (`most_urgent.rs`, `all_threats.rs`, `by_source.rs`), working on the
//! guidance's shared state ([`Core`]); a new baseline is one more.

use crate::shared::Core;
use crate::state::{GuidanceCommand, KinematicState, ObstacleState};

/// One guidance step's decision (Algorithm 1, lines 4–21, or a
/// baseline's): it updates `core`'s mode and avoidance task and returns
/// the command.
pub(crate) trait DecisionPolicy: Send {
    /// The step at `t_s` for `state` against `obstacles` (n-frame).
    fn step(
        &mut self,
        core: &mut Core,
        t_s: f64,
        state: &KinematicState,
        obstacles: &[ObstacleState],
    ) -> GuidanceCommand;
}
