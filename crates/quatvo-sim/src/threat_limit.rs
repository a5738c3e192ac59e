//! Whether one UAV's threats were physically avoidable: at each warning
//! (its avoidance mode just entered), the physical limit
//! ([`crate::limit::best_miss_m`]) of every intruder not yet assessed that
//! is on a conflict course (straight-line closest approach below its
//! protected radius), and the smallest margin over them all.

use crate::{Observer, SimConfig, SimError, StepView};

/// One UAV's threats against its load-factor limit. An [`Observer`] of
/// that UAV alone.
#[derive(Clone, Debug)]
pub struct ThreatLimit {
    uav: usize,
    r_ps_m: f64,
    model: quatvo_dynamics::AircraftModel,
    /// Whether each obstacle, then each UAV, has been assessed.
    assessed: Vec<bool>,
    /// The smallest best-possible miss minus the protected radius so far, m.
    margin_m: Option<f64>,
}

impl ThreatLimit {
    /// The threat assessment of UAV `uav` of `config`.
    #[must_use]
    pub fn new(config: &SimConfig, uav: usize) -> Self {
        let (n, m) = (config.obstacles().len(), config.uavs().len());
        let u = config.uavs().get(uav);
        Self {
            uav,
            r_ps_m: u.map_or(0.0, |u| u.guidance().protected_radius_m),
            model: config.uavs()[uav.min(m - 1)].model().clone(),
            assessed: vec![false; n + m],
            margin_m: None,
        }
    }

    /// The smallest best-possible miss over the threats assessed, minus
    /// the protected radius, m (negative: physically unavoidable by that
    /// much; `None` if it was never warned of one).
    #[must_use]
    pub fn margin_m(&self) -> Option<f64> {
        self.margin_m
    }

    /// Whether every threat assessed was avoidable.
    #[must_use]
    pub fn avoidable(&self) -> Option<bool> {
        self.margin_m.map(|m| m >= 0.0)
    }

    fn assess(&mut self, v: &StepView<'_>) {
        let (p, vel) = (v.state.p_n, v.state.v_n());
        let Ok(limits) = self.model.manoeuvre_limits(v.state.v_b.length()) else {
            return;
        };
        let r_ps = self.r_ps_m;
        let obstacles = v
            .obstacle_states
            .iter()
            .map(|s| Some((s.p_n, s.v_n, s.protected_radius_m.unwrap_or(r_ps))));
        let uavs = v.uav_positions_n.iter().zip(v.uav_velocities_n).enumerate();
        let uavs = uavs.map(|(j, (p, w))| {
            p.zip(*w)
                .filter(|_| j != self.uav)
                .map(|(p, w)| (p, w, r_ps))
        });
        for (k, other) in obstacles.chain(uavs).enumerate() {
            let Some((p_o, v_o, r)) = other else { continue };
            if self.assessed[k] || crate::limit::cpa_m(p, vel, p_o, v_o) >= r {
                continue;
            }
            self.assessed[k] = true;
            let m = crate::limit::best_miss_m(&limits, p, vel, p_o, v_o) - r;
            self.margin_m = Some(self.margin_m.map_or(m, |x| x.min(m)));
        }
    }
}

impl Observer for ThreatLimit {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav != self.uav {
            return Ok(());
        }
        if let Some(c) = v.command
            && c.t_s == v.t_s
            && c.reason == quatvo_guidance::ModeReason::Entered
        {
            self.assess(v);
        }
        Ok(())
    }
}
