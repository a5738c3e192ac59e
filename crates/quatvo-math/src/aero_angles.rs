//! Angle of attack and sideslip from body velocity, and Euler angles for
//! reporting.

use glam::{DQuat, DVec3, EulerRot};

/// Angle of attack and sideslip, radians (Beard & McLain §2.4 definitions).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AeroAngles {
    /// Airspeed ‖v^b‖, m/s.
    pub airspeed_m_s: f64,
    /// Angle of attack α = atan2(w, u), rad, in (−π, π].
    pub alpha_rad: f64,
    /// Sideslip β = asin(v/V), rad, in [−π/2, π/2].
    pub beta_rad: f64,
}

/// α, β and airspeed from the body-frame (FRD) air-relative velocity `v_b`
/// in m/s (no wind, Assumption 5, so this is the ground velocity).
///
/// At zero airspeed the angles are defined as 0.
#[inline]
#[must_use]
pub fn aero_angles(v_b: DVec3) -> AeroAngles {
    let airspeed = v_b.length();
    if !(airspeed > 0.0) {
        return AeroAngles {
            airspeed_m_s: 0.0,
            alpha_rad: 0.0,
            beta_rad: 0.0,
        };
    }
    AeroAngles {
        airspeed_m_s: airspeed,
        alpha_rad: v_b.z.atan2(v_b.x),
        beta_rad: (v_b.y / airspeed).clamp(-1.0, 1.0).asin(),
    }
}

/// Aerospace Euler angles (yaw ψ, pitch θ, roll φ; z-y-x sequence), radians.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EulerZyx {
    /// Roll φ, rad.
    pub roll_rad: f64,
    /// Pitch θ, rad.
    pub pitch_rad: f64,
    /// Yaw ψ, rad.
    pub yaw_rad: f64,
}

/// Euler angles of `q_nb` (body FRD to NED), for reports only: nothing in the
/// loop uses them, so their singularity at θ = ±90° does no harm.
#[inline]
#[must_use]
pub fn euler_zyx(q_nb: DQuat) -> EulerZyx {
    let (yaw, pitch, roll) = q_nb.to_euler(EulerRot::ZYX);
    EulerZyx {
        roll_rad: roll,
        pitch_rad: pitch,
        yaw_rad: yaw,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_beta_signs() {
        // Nose above the velocity: w > 0 in FRD gives positive α.
        let a = aero_angles(DVec3::new(30.0, 3.0, 2.0));
        assert!(a.alpha_rad > 0.0 && a.beta_rad > 0.0);
        assert!((a.alpha_rad - (2.0f64 / 30.0).atan()).abs() < 1e-15);
    }

    #[test]
    fn zero_speed_gives_zero_angles() {
        assert_eq!(aero_angles(DVec3::ZERO), AeroAngles::default());
    }

    #[test]
    fn euler_round_trip() {
        let q = DQuat::from_euler(EulerRot::ZYX, 0.5, -0.2, 0.3);
        let e = euler_zyx(q);
        assert!((e.yaw_rad - 0.5).abs() < 1e-12);
        assert!((e.pitch_rad + 0.2).abs() < 1e-12);
        assert!((e.roll_rad - 0.3).abs() < 1e-12);
    }
}
