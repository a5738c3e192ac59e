//! What one UAV's actuators were asked for: the largest applied thrust and
//! surface deflection, and how long a command was clipped at a limit (any,
//! the thrust, some surface), counted in whole plant steps.

use crate::{Observer, SimConfig, SimError, StepView};

/// One UAV's actuator use. An [`Observer`] of that UAV alone.
#[derive(Clone, Debug)]
pub struct Saturation {
    uav: usize,
    dt_s: f64,
    max_thrust_n: f64,
    max_deflection_rad: f64,
    /// Time clipped: any command, the thrust, some surface, s.
    clipped_s: [f64; 3],
}

impl Saturation {
    /// The actuator use of UAV `uav` of `config`.
    #[must_use]
    pub fn new(config: &SimConfig, uav: usize) -> Self {
        Self {
            uav,
            dt_s: config.time().spec.plant_step_s,
            max_thrust_n: 0.0,
            max_deflection_rad: 0.0,
            clipped_s: [0.0; 3],
        }
    }

    /// The largest applied thrust so far, N.
    #[must_use]
    pub fn max_thrust_n(&self) -> f64 {
        self.max_thrust_n
    }

    /// The largest applied surface deflection so far, rad.
    #[must_use]
    pub fn max_deflection_rad(&self) -> f64 {
        self.max_deflection_rad
    }

    /// Time with any command clipped, with the thrust clipped, and with
    /// some surface clipped, s.
    #[must_use]
    pub fn clipped_s(&self) -> [f64; 3] {
        self.clipped_s
    }
}

impl Observer for Saturation {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        // The last step's inputs are never applied.
        if v.uav != self.uav || v.last {
            return Ok(());
        }
        let applied = &v.applied.applied;
        self.max_thrust_n = self.max_thrust_n.max(applied.thrust_n);
        self.max_deflection_rad = self
            .max_deflection_rad
            .max(applied.surfaces_rad.abs().max_element());
        let s = &v.applied.saturation;
        let surf = s.surfaces.iter().any(|c| *c);
        for (acc, on) in self
            .clipped_s
            .iter_mut()
            .zip([s.thrust || surf, s.thrust, surf])
        {
            if on {
                *acc += self.dt_s;
            }
        }
        Ok(())
    }
}
