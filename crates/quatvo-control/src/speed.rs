//! The backstepping speed law of eqs. 40–44.

use crate::error::{ControlError, MAX_SPEED_M_S, gain, positive_at_most};
use crate::options::LawOptions;
use quatvo_dynamics::{AircraftModel, AircraftState};
use quatvo_math::require::Param;

/// Eqs. 40–44: a thrust T_x that drives the speed v = ‖v^b‖ to v_d.
///
/// With `x₁ = ∫(v − v_d) dt`, `x₂ = v − v_d`, `z = x₂ + k₁x₁`:
/// `T_x = (m v / v_x)(−vᵀF_ag/(m v) − k₁x₂ − x₁ − k₂z)` (eq. 44), which gives
/// `V̇₂ = −k₁x₁² − k₂z²` (eq. 45) while the thrust is not saturated.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedLaw {
    /// k₁ > 0.
    pub k1: f64,
    /// k₂ > 0.
    pub k2: f64,
    /// Desired speed v_d, m/s.
    pub speed_m_s: f64,
    /// Options (anti-windup, v_x guard).
    pub options: LawOptions,
    x1: f64,
}

/// One evaluation of the speed law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpeedOutput {
    /// Thrust command after clipping to [0, T_max], N.
    pub thrust_n: f64,
    /// Eq. 44 before clipping, N.
    pub thrust_unclipped_n: f64,
    /// x₁ = ∫(v − v_d) dt, m.
    pub x1_m: f64,
    /// x₂ = v − v_d, m/s.
    pub x2_m_s: f64,
}

impl SpeedLaw {
    /// A law with gains `k1`, `k2` (> 0) holding `speed_m_s` (> 0).
    pub fn new(
        k1: f64,
        k2: f64,
        speed_m_s: f64,
        options: LawOptions,
    ) -> Result<Self, ControlError> {
        Ok(Self {
            k1: gain(Param::new("k1", "control.k1"), k1)?,
            k2: gain(Param::new("k2", "control.k2"), k2)?,
            speed_m_s: positive_at_most(
                Param::new("speed", "goal.speed_m_s"),
                speed_m_s,
                MAX_SPEED_M_S,
            )?,
            options,
            x1: 0.0,
        })
    }

    /// The thrust for `state`, and the integrator advanced by `dt_s`.
    pub fn update(
        &mut self,
        model: &AircraftModel,
        state: &AircraftState,
        dt_s: f64,
    ) -> Result<SpeedOutput, ControlError> {
        if !state.v_b.is_finite() || !state.q_nb.is_finite() {
            return Err(ControlError::NonFinite { name: "state" });
        }
        let m = model.mass_kg();
        let v = state.v_b.length();
        let x2 = v - self.speed_m_s;
        let f = model.force_ag_b(state.v_b, state.q_nb);
        let along = if v > 0.0 {
            state.v_b.dot(f) / (m * v)
        } else {
            0.0
        };
        let vx = state.v_b.x.max(self.options.min_vx_m_s);
        let thrust_for = |x1: f64| {
            let z = x2 + self.k1 * x1;
            m * v / vx * (-along - self.k1 * x2 - x1 - self.k2 * z)
        };
        let unclipped = thrust_for(self.x1);
        let max = model.params.limits.max_thrust_n;
        let thrust = unclipped.clamp(0.0, max);
        // Conditional integration: x₁ enters T with a negative sign, so a
        // negative x₂ pushes T up and a positive x₂ pushes it down.
        let winding = (unclipped > max && x2 < 0.0) || (unclipped < 0.0 && x2 > 0.0);
        if !(self.options.anti_windup && winding) {
            self.x1 += x2 * dt_s;
        }
        Ok(SpeedOutput {
            thrust_n: thrust,
            thrust_unclipped_n: unclipped,
            x1_m: self.x1,
            x2_m_s: x2,
        })
    }
}
