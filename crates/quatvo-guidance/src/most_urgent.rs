//! The paper's decision, [`Decision::MostUrgent`](crate::Decision): one
//! obstacle at a time (the latched one, else the most urgent), its cone
//! solved over the plane policy (eqs. 22–23), with the response's fixed
//! point.

use crate::config::PlanePolicy;
use crate::mode::{ModeReason, enters, next_mode};
use crate::policy::DecisionPolicy;
use crate::shared::{Assessment, Core, response_fixed_point};
use crate::state::{GuidanceCommand, KinematicState, ObstacleState, PlaneChoice};
use glam::DVec3;
use quatvo_geometry::{
    AvoidancePlane, GeometryError, PlaneSolution, PlaneSource, VoCone, select_avoidance,
    solve_plane,
};

/// [`Decision::MostUrgent`](crate::Decision).
pub(crate) struct MostUrgent;

impl DecisionPolicy for MostUrgent {
    fn step(
        &mut self,
        core: &mut Core,
        t_s: f64,
        state: &KinematicState,
        obstacles: &[ObstacleState],
    ) -> GuidanceCommand {
        core.step_most_urgent(t_s, state, obstacles)
    }
}

impl Core {
    /// One step of the paper's decision (Algorithm 1, lines 4–21): picks
    /// the obstacle to act on (the latched one while avoiding; otherwise
    /// the one that would be hit soonest, or the nearest), updates the mode
    /// (eq. 15), and while avoiding solves for v_avo (eqs. 22–23 over the
    /// plane policy), advances the avoidance point (eq. 25) and builds q_nd
    /// (eq. 39).
    fn step_most_urgent(
        &mut self,
        t_s: f64,
        state: &KinematicState,
        obstacles: &[ObstacleState],
    ) -> GuidanceCommand {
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
        let (v, frame) = self.decision_frame(state);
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
                if was && self.config.mode_logic.latches() {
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
}
