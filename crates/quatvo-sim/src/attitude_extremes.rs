//! The largest bank |φ| and sideslip |β| one UAV flew, sampled every
//! control period and at its last step (a roll or β reached and left
//! within one control period is not a manoeuvre).

use crate::{Observer, SimConfig, SimError, StepView};

/// One UAV's largest bank and sideslip. An [`Observer`] of that UAV alone.
#[derive(Clone, Debug)]
pub struct AttitudeExtremes {
    uav: usize,
    /// Plant steps per control period (the sampling).
    steps_per_control: u64,
    /// The largest |φ| and |β| so far, rad.
    max_bank_rad: f64,
    max_beta_rad: f64,
    /// cos of `max_bank_rad` and sin of `max_beta_rad` (the tests that
    /// skip the inverse functions, [`AttitudeExtremes::sample`]).
    cos_max_bank: f64,
    sin_max_beta: f64,
}

impl AttitudeExtremes {
    /// The attitude extremes of UAV `uav` of `config`.
    #[must_use]
    pub fn new(config: &SimConfig, uav: usize) -> Self {
        Self {
            uav,
            steps_per_control: config.time().steps_per_control,
            max_bank_rad: 0.0,
            max_beta_rad: 0.0,
            cos_max_bank: 1.0,
            sin_max_beta: 0.0,
        }
    }

    /// The largest bank |φ| so far, rad.
    #[must_use]
    pub fn max_bank_rad(&self) -> f64 {
        self.max_bank_rad
    }

    /// The largest sideslip |β| (relative to the air) so far, rad.
    #[must_use]
    pub fn max_beta_rad(&self) -> f64 {
        self.max_beta_rad
    }

    /// The bank |φ| (of `euler_zyx`) and sideslip |β| (of `aero_angles`)
    /// into their maxima. Each inverse function is skipped when a test
    /// shows, with a margin of 10⁻⁹ rad, that its angle is below the
    /// maximum so far (so the maxima are the same, bit for bit):
    /// - φ = atan2(R₃₂, R₃₃) of the attitude matrix away from gimbal lock
    ///   (√(R₃₂² + R₃₃²) = cos θ > 10⁻³), and |φ| < M ⟺ cos φ > cos M; a
    ///   change of 10⁻⁹ in cos is one of at least 10⁻⁹ rad;
    /// - β = asin(v/V) and asin is increasing with slope ≥ 1, so
    ///   |v/V| < sin M − 10⁻⁹ gives |β| < M − 10⁻⁹.
    fn sample(&mut self, v: &StepView<'_>) {
        const MARGIN: f64 = 1e-9;
        let q = v.state.q_nb;
        let r32 = 2.0 * (q.y * q.z + q.w * q.x);
        let r33 = 1.0 - 2.0 * (q.x * q.x + q.y * q.y);
        let r = r32.hypot(r33);
        if !(r > 1e-3 && r33 / r > self.cos_max_bank + MARGIN) {
            let bank = quatvo_math::euler_zyx(q).roll_rad.abs();
            if bank > self.max_bank_rad {
                self.max_bank_rad = bank;
                self.cos_max_bank = bank.cos();
            }
        }
        let air = quatvo_dynamics::air_velocity_b(v.state, v.wind_n);
        if !((air.y / air.length()).abs() < self.sin_max_beta - MARGIN) {
            let beta = quatvo_math::aero_angles(air).beta_rad.abs();
            if beta > self.max_beta_rad {
                self.max_beta_rad = beta;
                self.sin_max_beta = beta.sin();
            }
        }
    }
}

impl Observer for AttitudeExtremes {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav == self.uav && (v.step % self.steps_per_control == 0 || v.last) {
            self.sample(v);
        }
        Ok(())
    }
}
