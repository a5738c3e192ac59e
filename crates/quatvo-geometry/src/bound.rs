//! The safe-distance bound of eq. 24.

use crate::error::GeometryError;

/// Eq. 24's bound and its time T.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SafeDistanceBound {
    /// d_min, m: choose `d_safe ≥ d_min`.
    pub d_min_m: f64,
    /// T of eq. 24, s (positive).
    pub t_s: f64,
}

/// Eq. 24 (with `r_pz` read as `r_ps`):
///
/// `T = (τ/α_max)·atan2(2√(‖v_UAV‖ r_ps τ α_max), ‖v_UAV‖τ − α_max r_ps)`,
/// `d_min = √((2√(‖v_UAV‖ r_ps τ/α_max) + ‖v_OBS‖ T)² + r_ps²)`.
///
/// The printed arctan of the ratio gives a negative T whenever
/// `‖v_UAV‖τ < α_max r_ps` (as for Table 1); `atan2` takes the branch with
/// `T > 0` (docs/deviations.md). Speeds in m/s, `r_ps` in m, `τ` in s,
/// `α_max` in rad.
pub fn safe_distance_bound(
    v_uav_m_s: f64,
    protected_radius_m: f64,
    tau_s: f64,
    alpha_max_rad: f64,
    v_obs_m_s: f64,
) -> Result<SafeDistanceBound, GeometryError> {
    let positive = [
        ("v_uav_m_s", v_uav_m_s),
        ("protected_radius_m", protected_radius_m),
        ("tau_s", tau_s),
        ("alpha_max_rad", alpha_max_rad),
    ];
    for (name, x) in positive {
        crate::error::check_positive(name, x)?;
    }
    if !(v_obs_m_s >= 0.0 && v_obs_m_s.is_finite()) {
        return Err(GeometryError::InvalidArgument {
            name: "v_obs_m_s",
            problem: "must be non-negative and finite",
        });
    }
    let (v, r, tau, a) = (v_uav_m_s, protected_radius_m, tau_s, alpha_max_rad);
    let t = tau / a * (2.0 * (v * r * tau * a).sqrt()).atan2(v * tau - a * r);
    let lateral = 2.0 * (v * r * tau / a).sqrt() + v_obs_m_s * t;
    Ok(SafeDistanceBound {
        d_min_m: (lateral * lateral + r * r).sqrt(),
        t_s: t,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 1: v = 40 m/s (v_d), r_ps = 100 m, τ = 0.5 s, α_max = 90°,
    /// ‖v_OBS‖ = 40 m/s. By hand: √(v r τ α) = √(3141.59) = 56.050, so the
    /// arctan's arguments are (112.10, 20 − 157.08 = −137.08), an angle of
    /// π − 0.68566 = 2.45593 rad, and T = (0.5/1.5708)·2.45593 = 0.78175 s.
    /// √(v r τ/α) = √(1273.24) = 35.682, so the lateral term is
    /// 71.364 + 40·0.78175 = 102.634 and d_min = √(102.634² + 100²) = 143.30 m.
    #[test]
    fn table_1_bound_by_hand() {
        let b = safe_distance_bound(40.0, 100.0, 0.5, core::f64::consts::FRAC_PI_2, 40.0).unwrap();
        assert!((b.t_s - 0.78175).abs() < 1e-4, "T = {}", b.t_s);
        assert!((b.d_min_m - 143.30).abs() < 0.01, "d_min = {}", b.d_min_m);
        assert!(
            b.d_min_m < 500.0,
            "Table 1's d_safe = 500 m satisfies the bound"
        );
    }

    #[test]
    fn bad_input_is_typed() {
        assert!(safe_distance_bound(f64::NAN, 100.0, 0.5, 1.0, 40.0).is_err());
        assert!(safe_distance_bound(40.0, 100.0, 0.5, 1.0, -1.0).is_err());
    }
}
