//! Angle of attack and sideslip from body velocity, and Euler angles for
//! reporting.

use glam::{DMat3, DQuat, DVec3, EulerRot};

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

/// Euler angles of `q_nb` (body FRD to NED), for reports. Only the roll
/// reaches the loop ([`roll_zyx_rad`]), whose singularity at θ = ±90° gives
/// 0 there.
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

/// The roll φ of [`euler_zyx`] alone, bit for bit the same, without the
/// yaw and pitch it also takes (two inverse functions fewer; the bank-to-turn
/// task needs φ at every control step). As glam extracts z-y-x angles from
/// the attitude matrix R of `q_nb`: φ = atan2(R₃₂, R₃₃) while
/// cos θ = √(R₃₃² + R₃₂²) > 16ε, else 0 (gimbal lock, where glam puts the
/// whole rotation about z into the yaw).
#[inline]
#[must_use]
pub fn roll_zyx_rad(q_nb: DQuat) -> f64 {
    let m = DMat3::from_quat(q_nb);
    let (r32, r33) = (m.y_axis.z, m.z_axis.z);
    let cos_theta = (r33 * r33 + r32 * r32).sqrt();
    if cos_theta > 16.0 * f64::EPSILON {
        r32.atan2(r33)
    } else {
        0.0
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

    /// The oracle is glam's own `to_euler(ZYX)`: the roll alone is the same
    /// bits on 10⁵ seeded quaternions, every attitude at gimbal lock
    /// (θ = ±90°, where glam takes φ = 0) and beside it, and the
    /// non-finite ones.
    #[test]
    fn the_roll_alone_is_glams_zyx_roll_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut next = || rng.random_range(-1.0..1.0);
        let mut qs: Vec<DQuat> = (0..100_000)
            .map(|_| DQuat::from_xyzw(next(), next(), next(), next()).normalize())
            .collect();
        for k in 0..64 {
            let (yaw, roll) = (f64::from(k) * 0.1 - 3.2, f64::from(k) * -0.05 + 1.6);
            for pitch in [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2] {
                for d in [
                    0.0, 1e-17, 1e-15, 5e-15, 1e-14, 1e-13, 1e-12, 1e-8, -1e-15, -1e-13,
                ] {
                    qs.push(DQuat::from_euler(EulerRot::ZYX, yaw, pitch + d, roll));
                }
            }
        }
        qs.extend([
            DQuat::from_xyzw(f64::NAN, 0.0, 0.0, 1.0),
            DQuat::from_xyzw(0.0, f64::INFINITY, 0.0, 1.0),
            DQuat::IDENTITY,
        ]);
        for q in qs {
            let want = euler_zyx(q).roll_rad;
            let got = roll_zyx_rad(q);
            assert!(
                got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                "{q:?}: {got} against glam's {want}"
            );
        }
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
