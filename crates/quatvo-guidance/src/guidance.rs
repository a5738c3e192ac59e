//! Algorithm 1, lines 4–21: the guidance step ([`Guidance`]), which holds
//! the guidance's state ([`Core`], `shared.rs`) and hands each step to its
//! decision policy (`policy.rs`: most urgent, all threats, or a velocity
//! source).

use crate::all_threats::AllThreats;
use crate::behaviours::{AvoidanceTask, DestinationTask};
use crate::by_source::{BySource, VelocitySource};
use crate::config::{Decision, GuidanceConfig};
use crate::error::GuidanceError;
use crate::intent::Intent;
use crate::most_urgent::MostUrgent;
use crate::mvp::{Mvp, MvpSettings};
use crate::policy::DecisionPolicy;
use crate::shared::Core;
use crate::state::{GuidanceCommand, KinematicState, ObstacleState};
use crate::task::{Subtask, TaskFrame, TaskOutput};

/// The guidance: holds the mode, the avoidance point and the obstacle acted
/// on between steps, and the decision policy of its configuration.
pub struct Guidance {
    core: Core,
    policy: Box<dyn DecisionPolicy>,
    /// The obstacles as the decision takes them under
    /// [`crate::Intent::Turn`] (kept to reuse).
    predicted: Vec<ObstacleState>,
}

impl core::fmt::Debug for Guidance {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Guidance")
            .field("config", &self.core.config)
            .field("avoidance", &self.core.avoidance)
            .field(
                "extra",
                &self.core.extra.iter().map(|t| t.name()).collect::<Vec<_>>(),
            )
            .finish()
    }
}

impl Guidance {
    /// A guidance with the paper's two behaviours.
    pub fn new(config: GuidanceConfig) -> Result<Self, GuidanceError> {
        config.validate()?;
        let policy = policy_for(&config);
        Ok(Self {
            core: Core {
                destination: DestinationTask {
                    goal_n: config.goal_n,
                    frame: config.destination_frame,
                },
                avoidance: AvoidanceTask::default(),
                extra: Vec::new(),
                obstacle: None,
                started_s: None,
                entry_z_m: None,
                resuming: false,
                config,
            },
            policy,
            predicted: Vec::new(),
        })
    }

    /// This guidance's state under `config`, for a flight that branches
    /// into arms that differ only in how they avoid: the destination task,
    /// the goal and the avoidance switch are this one's, the decision
    /// policy is made anew for `config` (a velocity source is set on the
    /// branch afterwards). `None` while avoiding (the branch would not be
    /// the arm's own flight) or when an added subtask cannot be copied
    /// ([`Subtask::boxed_clone`]).
    ///
    /// # Errors
    /// `config`'s own validation.
    pub fn branch(&self, mut config: GuidanceConfig) -> Result<Option<Self>, GuidanceError> {
        config.validate()?;
        config.goal_n = self.core.config.goal_n;
        config.avoidance_enabled = self.core.config.avoidance_enabled;
        Ok(self.branch_valid(config))
    }

    /// A copy of this guidance that has not yet avoided ([`Self::branch`]
    /// under its own configuration, validated already).
    #[must_use]
    pub fn fork(&self) -> Option<Self> {
        self.branch_valid(self.core.config.clone())
    }

    fn branch_valid(&self, config: GuidanceConfig) -> Option<Self> {
        if self.core.avoidance.active {
            return None;
        }
        let mut g = Self {
            policy: policy_for(&config),
            core: Core {
                destination: self.core.destination,
                avoidance: self.core.avoidance,
                extra: Vec::with_capacity(self.core.extra.len()),
                obstacle: self.core.obstacle,
                started_s: self.core.started_s,
                entry_z_m: self.core.entry_z_m,
                resuming: self.core.resuming,
                config,
            },
            predicted: Vec::new(),
        };
        for t in &self.core.extra {
            g.core.extra.push(t.boxed_clone()?);
        }
        Some(g)
    }

    /// Appends a subtask after (that is, above) the paper's two: it is
    /// expressed in the a-frame and subsumes both.
    #[must_use]
    pub fn with_subtask(mut self, task: Box<dyn Subtask + Send>) -> Self {
        self.core.extra.push(task);
        self
    }

    /// Replaces the VO decision by `source` while avoiding (a baseline),
    /// with the mode logic of [`Decision::AllThreats`] (replacing MVP's
    /// with [`Decision::Mvp`]); a guidance with [`Decision::MostUrgent`]
    /// keeps its own decision.
    pub fn set_velocity_source(&mut self, source: Box<dyn VelocitySource>) {
        if matches!(
            self.core.config.decision,
            Decision::AllThreats | Decision::Mvp
        ) {
            self.policy = Box::new(BySource(source));
        }
    }

    /// Appends a subtask in place (see [`Self::with_subtask`]).
    pub fn push_subtask(&mut self, task: Box<dyn Subtask + Send>) {
        self.core.extra.push(task);
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &GuidanceConfig {
        &self.core.config
    }

    /// Sends the UAV to a new destination from the next guidance step.
    ///
    /// # Errors
    /// Names `goal_n` when a coordinate is not finite or beyond
    /// [`crate::MAX_POSITION_M`].
    pub fn set_goal(&mut self, goal_n: glam::DVec3) -> Result<(), GuidanceError> {
        crate::error::param(
            "goal_n",
            "goal.position_n_m",
            quatvo_math::require::bounded(&goal_n.to_array(), crate::MAX_POSITION_M),
        )?;
        self.core.config.goal_n = goal_n;
        self.core.destination.goal_n = goal_n;
        Ok(())
    }

    /// Switches obstacle avoidance on or off from the next guidance step
    /// (off ends an avoidance in progress there, as a file's
    /// `avoidance.enabled = false` would from the start).
    pub fn set_avoidance(&mut self, enabled: bool) {
        self.core.config.avoidance_enabled = enabled;
    }

    /// Whether avoidance mode is on.
    #[must_use]
    pub fn avoiding(&self) -> bool {
        self.core.avoidance.active
    }

    /// The desired frame at `t_s` for `state`, with the latest decisions
    /// (mode, v_avo) held: eqs. 25–39 re-evaluated between guidance steps.
    /// Returns q_nd with ω_nd^d, and the outputs of tasks 1 and 2.
    pub fn desired(
        &mut self,
        t_s: f64,
        state: &KinematicState,
    ) -> (TaskFrame, TaskOutput, TaskOutput) {
        self.core.desired(t_s, state)
    }

    /// One guidance step (Algorithm 1, lines 4–21) at time `t_s`, by the
    /// decision policy: with [`Decision::MostUrgent`], the obstacle to act
    /// on (the latched one while avoiding; otherwise the one that would be
    /// hit soonest, or the nearest), its mode (eq. 15) and, while avoiding,
    /// v_avo (eqs. 22–23 over the plane policy); with
    /// [`Decision::AllThreats`], one decision over every obstacle in range.
    /// Then the avoidance point (eq. 25) and q_nd (eq. 39).
    pub fn step(
        &mut self,
        t_s: f64,
        state: &KinematicState,
        obstacles: &[ObstacleState],
    ) -> GuidanceCommand {
        // With no manoeuvring intruder the prediction is the obstacles
        // themselves: no copy (an airspace's flights are all cooperative).
        let straight = self.core.config.intent == Intent::Straight;
        if straight || !obstacles.iter().any(crate::intent::manoeuvring) {
            return self.policy.step(&mut self.core, t_s, state, obstacles);
        }
        let horizon_s = self.core.config.lookahead_time_s.max(10.0);
        let mut taken = core::mem::take(&mut self.predicted);
        let own = (state.p_n, state.v_n);
        crate::intent::predicted(own, obstacles, horizon_s, &mut taken);
        let command = self.policy.step(&mut self.core, t_s, state, &taken);
        self.predicted = taken;
        command
    }
}

/// The decision policy of `config`.
fn policy_for(config: &GuidanceConfig) -> Box<dyn DecisionPolicy> {
    match config.decision {
        Decision::MostUrgent => Box::new(MostUrgent),
        Decision::AllThreats => Box::new(AllThreats),
        Decision::Mvp => Box::new(BySource(Box::new(Mvp {
            settings: MvpSettings::with_look_ahead(config.lookahead_time_s.max(10.0)),
            level: config.plane_frame == crate::config::PlaneFrame::Level,
        }))),
    }
}
