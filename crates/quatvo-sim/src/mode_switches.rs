//! One UAV's avoidance mode over time: how often it switched, the
//! intervals it was on, and the time from the end of the last one until
//! the attitude error re-converged (below [`RECONVERGED_RAD`]).

use crate::{Observer, SimError, StepView};
use quatvo_guidance::GuidanceCommand;

/// Attitude error below which the loop counts as re-converged, rad (2°).
pub const RECONVERGED_RAD: f64 = 2.0 * core::f64::consts::PI / 180.0;

/// One UAV's mode switches. An [`Observer`] of that UAV alone; it keeps
/// one interval per avoidance episode.
#[derive(Clone, Debug)]
pub struct ModeSwitches {
    uav: usize,
    switches: u32,
    was_avoiding: bool,
    intervals_s: Vec<[f64; 2]>,
    open_since_s: Option<f64>,
    reconvergence_s: Option<f64>,
    t_last_s: f64,
}

impl ModeSwitches {
    /// The mode switches of UAV `uav`.
    #[must_use]
    pub fn new(uav: usize) -> Self {
        Self {
            uav,
            switches: 0,
            was_avoiding: false,
            intervals_s: Vec::new(),
            open_since_s: None,
            reconvergence_s: None,
            t_last_s: 0.0,
        }
    }

    /// How often the avoidance mode switched on or off.
    #[must_use]
    pub fn count(&self) -> u32 {
        self.switches
    }

    /// The avoidance intervals, [start, end] s; one still open ends at the
    /// last step seen.
    #[must_use]
    pub fn intervals_s(&self) -> Vec<[f64; 2]> {
        let mut intervals = self.intervals_s.clone();
        if let Some(start) = self.open_since_s {
            intervals.push([start, self.t_last_s]);
        }
        intervals
    }

    /// The time from the end of the last interval until the attitude error
    /// first fell below [`RECONVERGED_RAD`], s.
    #[must_use]
    pub fn reconvergence_s(&self) -> Option<f64> {
        self.reconvergence_s
    }
}

impl Observer for ModeSwitches {
    fn on_guidance(&mut self, uav: usize, g: &GuidanceCommand) {
        if uav != self.uav {
            return;
        }
        if g.avoiding != self.was_avoiding {
            self.switches += 1;
            self.was_avoiding = g.avoiding;
        }
        match (self.open_since_s, g.avoiding) {
            (None, true) => self.open_since_s = Some(g.t_s),
            (Some(start), false) => {
                self.intervals_s.push([start, g.t_s]);
                self.open_since_s = None;
                self.reconvergence_s = None;
            }
            _ => {}
        }
    }

    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav != self.uav {
            return Ok(());
        }
        if let (Some(a), None, Some(last)) =
            (v.attitude, self.open_since_s, self.intervals_s.last())
            && self.reconvergence_s.is_none()
            && a.error_angle_rad < RECONVERGED_RAD
        {
            self.reconvergence_s = Some(v.t_s - last[1]);
        }
        self.t_last_s = v.t_s;
        Ok(())
    }
}
