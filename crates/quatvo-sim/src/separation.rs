//! Separation of one UAV, step by step: its smallest distance from each
//! obstacle and each other UAV (and when), the first time one of them was
//! inside its protected radius, and, with terrain, its smallest height
//! above the ground. Also [`PairSeparation`], one UAV pair's, which the
//! run's [`crate::Metrics`] takes once per step for both UAVs.
//!
//! Distances are between centres, in the n-frame, m, on the true states.

use crate::{Observer, SimConfig, SimError, StepView};

/// One UAV's separations. An [`Observer`] of that UAV alone; memory does
/// not grow with the duration.
#[derive(Clone, Debug)]
pub struct Separation {
    uav: usize,
    r_ps_m: f64,
    /// Smallest distance from each obstacle, m, and when, s.
    min_obstacle_m: Vec<f64>,
    min_obstacle_t_s: Vec<f64>,
    /// Smallest distance from each UAV (∞ for itself), m, and when, s.
    min_uav_m: Vec<f64>,
    min_uav_t_s: Vec<f64>,
    /// Whether the UAV separations are taken elsewhere, each pair once
    /// ([`PairSeparation`], filled in by [`Separation::take_pair`]).
    pairs_elsewhere: bool,
    first_conflict_s: Option<f64>,
    /// The ground's NED z, m (with terrain), and the smallest height above
    /// it so far, m.
    ground_z_m: Option<f64>,
    min_height_m: f64,
}

impl Separation {
    /// The separations of UAV `uav` of `config`.
    #[must_use]
    pub fn new(config: &SimConfig, uav: usize) -> Self {
        let n = config.obstacles().len();
        let m = config.uavs().len();
        let u = config.uavs().get(uav);
        Self {
            uav,
            r_ps_m: u.map_or(0.0, |u| u.guidance().protected_radius_m),
            min_obstacle_m: vec![f64::INFINITY; n],
            min_obstacle_t_s: vec![0.0; n],
            min_uav_m: vec![f64::INFINITY; m],
            min_uav_t_s: vec![0.0; m],
            pairs_elsewhere: false,
            first_conflict_s: None,
            ground_z_m: u.and_then(|u| u.guidance().altitude_floor.map(|f| f.ground_z_m)),
            min_height_m: f64::INFINITY,
        }
    }

    /// Its protected radius r_ps, m (an obstacle may have its own).
    #[must_use]
    pub fn protected_radius_m(&self) -> f64 {
        self.r_ps_m
    }

    /// The smallest separation from any obstacle or UAV so far, m, and
    /// when, s (the earliest of equal ones; obstacles first).
    #[must_use]
    pub fn closest(&self) -> Option<(f64, f64)> {
        let obs = self.min_obstacle_m.iter().zip(&self.min_obstacle_t_s);
        let uav = self.min_uav_m.iter().zip(&self.min_uav_t_s);
        obs.chain(uav)
            .filter(|(d, _)| d.is_finite())
            .map(|(d, t)| (*d, *t))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)))
    }

    /// The smallest separation from each obstacle so far, m, in file order.
    #[must_use]
    pub fn per_obstacle_m(&self) -> &[f64] {
        &self.min_obstacle_m
    }

    /// The first time any obstacle or UAV was inside its protected radius
    /// (an obstacle's own, else r_ps), s.
    #[must_use]
    pub fn first_conflict_s(&self) -> Option<f64> {
        self.first_conflict_s
    }

    /// With terrain, the smallest height above the ground so far, m.
    #[must_use]
    pub fn min_height_m(&self) -> Option<f64> {
        self.ground_z_m.map(|_| self.min_height_m)
    }

    /// Leave the UAV separations to [`PairSeparation`]s.
    pub(crate) fn take_pairs_elsewhere(&mut self) {
        self.pairs_elsewhere = true;
    }

    /// The separation from UAV `j` as its pair found it: the smallest,
    /// when, and the first time inside this UAV's r_ps.
    pub(crate) fn take_pair(&mut self, j: usize, pair: &PairSeparation, first_s: Option<f64>) {
        self.min_uav_m[j] = pair.min_m;
        self.min_uav_t_s[j] = pair.min_t_s;
        self.first_conflict_s = match (self.first_conflict_s, first_s) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
    }

    fn note_obstacles(&mut self, v: &StepView<'_>) {
        for (i, o) in v.obstacle_states.iter().enumerate() {
            let d = (v.state.p_n - o.p_n).length();
            if d < self.min_obstacle_m[i] {
                self.min_obstacle_m[i] = d;
                self.min_obstacle_t_s[i] = v.t_s;
            }
            let r = o.protected_radius_m.unwrap_or(self.r_ps_m);
            if d < r && self.first_conflict_s.is_none() {
                self.first_conflict_s = Some(v.t_s);
            }
        }
    }

    fn note_uavs(&mut self, v: &StepView<'_>) {
        for (j, p) in v.uav_positions_n.iter().enumerate() {
            let Some(p) = p.filter(|_| j != self.uav) else {
                continue;
            };
            let d = (v.state.p_n - p).length();
            if d < self.min_uav_m[j] {
                self.min_uav_m[j] = d;
                self.min_uav_t_s[j] = v.t_s;
            }
            if d < self.r_ps_m && self.first_conflict_s.is_none() {
                self.first_conflict_s = Some(v.t_s);
            }
        }
    }
}

impl Observer for Separation {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav != self.uav {
            return Ok(());
        }
        self.note_obstacles(v);
        if !self.pairs_elsewhere {
            self.note_uavs(v);
        }
        if let Some(z) = self.ground_z_m {
            self.min_height_m = self.min_height_m.min(z - v.state.p_n.z);
        }
        Ok(())
    }
}

/// One pair of UAVs (a < b): their smallest separation so far, m, and
/// when, s, and the first time it was below each one's r_ps, s.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PairSeparation {
    min_m: f64,
    min_t_s: f64,
    r_a_m: f64,
    r_b_m: f64,
    pub(crate) first_a_s: Option<f64>,
    pub(crate) first_b_s: Option<f64>,
}

impl PairSeparation {
    /// A pair whose UAVs have protected radii `r_a_m` and `r_b_m`, m.
    pub(crate) fn new(r_a_m: f64, r_b_m: f64) -> Self {
        Self {
            min_m: f64::INFINITY,
            min_t_s: 0.0,
            r_a_m,
            r_b_m,
            first_a_s: None,
            first_b_s: None,
        }
    }

    /// Their separation `d_m` (m) at `t_s` (s), with the same tests as
    /// [`Separation`] makes for each of the two.
    #[inline]
    pub(crate) fn note(&mut self, d_m: f64, t_s: f64) {
        if d_m < self.min_m {
            self.min_m = d_m;
            self.min_t_s = t_s;
        }
        if d_m < self.r_a_m && self.first_a_s.is_none() {
            self.first_a_s = Some(t_s);
        }
        if d_m < self.r_b_m && self.first_b_s.is_none() {
            self.first_b_s = Some(t_s);
        }
    }
}
