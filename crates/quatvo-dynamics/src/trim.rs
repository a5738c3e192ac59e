//! Trim: the angle of attack, surface deflections and thrust for steady,
//! straight, wings-level flight at a given airspeed and flight-path angle.

use crate::aero::AircraftModel;
use crate::error::DynamicsError;
use crate::plant::{AircraftState, Controls};
use glam::{DQuat, DVec3, EulerRot};

/// A trimmed flight condition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trim {
    /// Airspeed V, m/s.
    pub airspeed_m_s: f64,
    /// Flight-path angle γ, rad, positive climbing.
    pub gamma_rad: f64,
    /// Angle of attack α, rad.
    pub alpha_rad: f64,
    /// Pitch angle θ = α + γ, rad.
    pub theta_rad: f64,
    /// The trim inputs (thrust in N, surfaces in rad), inside the limits.
    pub controls: Controls,
}

impl Trim {
    /// The trimmed state at position `p_n` (NED, m) flying on heading
    /// `heading_rad` (yaw from north, rad), wings level, no rates.
    #[must_use]
    pub fn state(&self, p_n: DVec3, heading_rad: f64) -> AircraftState {
        let (s, c) = self.alpha_rad.sin_cos();
        AircraftState {
            p_n,
            v_b: DVec3::new(c, 0.0, s) * self.airspeed_m_s,
            q_nb: DQuat::from_euler(EulerRot::ZYX, heading_rad, self.theta_rad, 0.0),
            w_b: DVec3::ZERO,
        }
    }
}

/// Solves for the trim at airspeed `airspeed_m_s` and flight-path angle
/// `gamma_rad`, with sideslip and body rates zero.
///
/// The normal-force balance fixes α (bisection on the pre-stall range, where
/// lift grows with α), the pitching-moment balance fixes δe, the roll/yaw
/// balance fixes δa and δr, and the axial balance fixes T. Fails with
/// [`DynamicsError::TrimInfeasible`] when no α below stall carries the
/// weight, or the thrust or a deflection would leave its limit.
pub fn trim(
    model: &AircraftModel,
    airspeed_m_s: f64,
    gamma_rad: f64,
) -> Result<Trim, DynamicsError> {
    quatvo_math::require::positive(airspeed_m_s).map_err(|v| DynamicsError::InvalidArgument {
        name: "airspeed_m_s",
        problem: v.to_string(),
    })?;
    if !(gamma_rad.abs() < std::f64::consts::FRAC_PI_2) {
        return Err(DynamicsError::InvalidArgument {
            name: "gamma_rad",
            problem: format!("must lie strictly between -90 and 90 degrees, got {gamma_rad} rad"),
        });
    }
    let a22 = |v_b: DVec3| model.control_effectiveness(v_b).y_axis.y;
    // Body-frame force and pitch moment residuals at α with δe trimmed.
    let balance = |alpha: f64| {
        let (s, c) = alpha.sin_cos();
        let v_b = DVec3::new(c, 0.0, s) * airspeed_m_s;
        let q_nb = DQuat::from_rotation_y(alpha + gamma_rad);
        let pitch = model.moment_at_b(DVec3::ZERO, v_b).y;
        let elevator = if a22(v_b) != 0.0 {
            -pitch / a22(v_b)
        } else {
            0.0
        };
        let u2 = DVec3::new(0.0, elevator, 0.0);
        let f = model.force_ag_b(v_b, q_nb) + model.control_force_b(v_b, u2);
        (f, elevator, v_b)
    };
    let lo0 = -model.params.aero.stall_alpha_rad;
    let hi0 = model.params.aero.stall_alpha_rad;
    let (f_lo, f_hi) = (balance(lo0).0.z, balance(hi0).0.z);
    // z is down: too little lift leaves a positive residual.
    if !(f_lo > 0.0 && f_hi < 0.0) {
        return Err(DynamicsError::TrimInfeasible {
            reason: format!(
                "no angle of attack below stall carries the weight at {airspeed_m_s} m/s and gamma = {:.2} deg",
                gamma_rad.to_degrees()
            ),
        });
    }
    let (mut lo, mut hi) = (lo0, hi0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if balance(mid).0.z > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let alpha = 0.5 * (lo + hi);
    let (f, elevator, v_b) = balance(alpha);
    let thrust = -f.x;
    let lim = &model.params.limits;
    if !(0.0..=lim.max_thrust_n).contains(&thrust) {
        return Err(DynamicsError::TrimInfeasible {
            reason: format!(
                "trim thrust {thrust:.2} N lies outside [0, {}] N",
                lim.max_thrust_n
            ),
        });
    }
    // Roll and yaw: solve A_lat [δa, δr] = −[l, n] (zero for a symmetric aircraft).
    let a = model.control_effectiveness(v_b);
    let mo = model.moment_at_b(DVec3::ZERO, v_b);
    let (a11, a13, a31, a33) = (a.x_axis.x, a.z_axis.x, a.x_axis.z, a.z_axis.z);
    let det = a11 * a33 - a13 * a31;
    let (aileron, rudder) = if det != 0.0 {
        (
            (-mo.x * a33 + mo.z * a13) / det,
            (-mo.z * a11 + mo.x * a31) / det,
        )
    } else {
        (0.0, 0.0)
    };
    let surfaces = DVec3::new(aileron, elevator, rudder);
    if surfaces.abs().max_element() > lim.max_deflection_rad {
        return Err(DynamicsError::TrimInfeasible {
            reason: format!(
                "trim deflections [{:.2}, {:.2}, {:.2}] deg exceed +-{:.1} deg",
                aileron.to_degrees(),
                elevator.to_degrees(),
                rudder.to_degrees(),
                lim.max_deflection_rad.to_degrees()
            ),
        });
    }
    Ok(Trim {
        airspeed_m_s,
        gamma_rad,
        alpha_rad: alpha,
        theta_rad: alpha + gamma_rad,
        controls: Controls {
            thrust_n: thrust,
            surfaces_rad: surfaces,
        },
    })
}
