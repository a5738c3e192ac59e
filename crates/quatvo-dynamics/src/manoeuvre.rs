//! What the aircraft can do at a speed: [`ManoeuvreLimits`], from the model
//! alone (its lift curve, wing, roll derivatives and structural limit).
//!
//! - C_L,max: the largest C_L(α) of the lift model over 0 ≤ α ≤ 45° (a
//!   scan every 0.01°, made once when the model is built).
//! - n_max = min(structural limit, ½ρV²S·C_L,max/(m g)) (the stall limit).
//! - Level coordinated turn at n_max: lateral acceleration g√(n²−1) and
//!   turn rate ω = g√(n²−1)/V (Beard & McLain 2012, §9.2).
//! - Roll-in: the bank φ = acos(1/n) at the steady full-aileron roll rate
//!   p = (2V/b)·|C_ℓδa δa,max / C_ℓp| (the one-degree-of-freedom roll mode,
//!   Beard & McLain §5.4).
//!
//! Units: SI, angles in rad, speeds the airspeed in m/s.

use crate::aero::AircraftModel;
use crate::error::DynamicsError;

/// The manoeuvring limits of an aircraft at one airspeed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ManoeuvreLimits {
    /// The airspeed they hold at, m/s.
    pub speed_m_s: f64,
    /// C_L,max of the lift model.
    pub c_lift_max: f64,
    /// Load factor n_max: the structural limit or the stall limit, whichever
    /// is lower.
    pub load_factor: f64,
    /// Lateral acceleration of the level turn at n_max, g√(n²−1), m/s².
    pub lateral_accel_m_s2: f64,
    /// Turn rate of that turn, rad/s.
    pub turn_rate_rad_s: f64,
    /// Steady roll rate at full aileron, rad/s.
    pub roll_rate_rad_s: f64,
    /// Time to roll into the bank of that turn, s.
    pub roll_in_s: f64,
}

impl AircraftModel {
    /// The manoeuvring limits at airspeed `speed_m_s` (m/s, positive).
    ///
    /// Errors: a speed that is not positive and finite, or one too slow to
    /// turn at all (n_max ≤ 1.001, the stall limit below level flight).
    pub fn manoeuvre_limits(&self, speed_m_s: f64) -> Result<ManoeuvreLimits, DynamicsError> {
        let p = &self.params;
        let bad = |problem: String| DynamicsError::InvalidParameter {
            origin: p.name.clone(),
            field: "speed".into(),
            problem,
        };
        if !(speed_m_s > 0.0 && speed_m_s.is_finite()) {
            return Err(bad(format!("must be positive and finite, got {speed_m_s}")));
        }
        let c_lift_max = self.c_lift_max();
        let g = p.environment.gravity_m_s2;
        let qbar = 0.5 * p.environment.air_density_kg_m3 * speed_m_s * speed_m_s;
        let stall_n = qbar * p.geometry.wing_area_m2 * c_lift_max / (p.mass.mass_kg * g);
        let load_factor = p.limits.max_load_factor.min(stall_n);
        if !(load_factor > 1.001) {
            return Err(bad(format!(
                "{speed_m_s} m/s is too slow to turn: the stall limits the load factor to \
                 {stall_n:.3}"
            )));
        }
        let lateral_accel_m_s2 = g * (load_factor * load_factor - 1.0).sqrt();
        let a = &p.aero;
        let roll_rate_rad_s = 2.0 * speed_m_s / p.geometry.span_m
            * (a.c_ell_delta_a * p.limits.max_deflection_rad / a.c_ell_p).abs();
        Ok(ManoeuvreLimits {
            speed_m_s,
            c_lift_max,
            load_factor,
            lateral_accel_m_s2,
            turn_rate_rad_s: lateral_accel_m_s2 / speed_m_s,
            roll_rate_rad_s,
            roll_in_s: (1.0_f64 / load_factor).acos() / roll_rate_rad_s,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AircraftParams;

    /// The level-turn relations (ω = a/V, tan φ = √(n²−1)) and the stall
    /// limit ½ρV²S·C_L,max = n m g, checked for the built-in aircraft.
    #[test]
    fn level_turn_and_stall_limit_relations_hold() {
        let m = AircraftModel::new(AircraftParams::builtin("paper-uav").unwrap());
        let p = m.params.clone();
        let fast = m.manoeuvre_limits(40.0).unwrap();
        assert_eq!(fast.load_factor, p.limits.max_load_factor, "{fast:?}");
        assert!((fast.turn_rate_rad_s * 40.0 - fast.lateral_accel_m_s2).abs() < 1e-12);
        let phi = (1.0 / fast.load_factor).acos();
        assert!((phi.tan() * 9.81 - fast.lateral_accel_m_s2).abs() < 1e-9);
        let slow = m.manoeuvre_limits(20.0).unwrap();
        let lift = 0.5 * 1.2682 * 400.0 * p.geometry.wing_area_m2 * slow.c_lift_max;
        assert!((lift - slow.load_factor * p.mass.mass_kg * 9.81).abs() < 1e-9 * lift);
        assert!(m.manoeuvre_limits(5.0).is_err(), "too slow to turn");
        assert!(m.manoeuvre_limits(f64::NAN).is_err());
    }

    /// C_L,max of the Aerosonde lift model is near its linear lift at the
    /// stall angle (C_L0 + C_Lα·α₀, the blend's knee).
    #[test]
    fn c_lift_max_is_near_the_linear_lift_at_stall() {
        let m = AircraftModel::new(AircraftParams::builtin("paper-uav").unwrap());
        let a = m.params.aero;
        let knee = a.c_lift_0 + a.c_lift_alpha * a.stall_alpha_rad;
        let c = m.manoeuvre_limits(40.0).unwrap().c_lift_max;
        assert!(c > 0.8 * knee && c < 1.1 * knee, "{c} vs {knee}");
    }
}
