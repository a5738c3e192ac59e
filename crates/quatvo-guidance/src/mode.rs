//! The avoidance mode of eq. 15 and the λ angle.
//!
//! **λ (quatvo's definition):** the angle between the obstacle-to-UAV
//! position `p_UAV − p_OBS` and the relative velocity `v_UAV − v_OBS`. It is
//! above 90° while the two close, exactly 90° at the closest point of
//! approach, and below 90° once they separate, which matches Fig. 3 with
//! λ* = 90°: (a) closing, (b) the critical state, (c) past the obstacle.
//! A zero relative velocity gives λ = 90° (neither closing nor opening).

use glam::DVec3;

/// λ, rad in [0, π] (see the module docs).
#[must_use]
pub fn lambda_rad(p_uav_n: DVec3, v_uav_n: DVec3, p_obs_n: DVec3, v_obs_n: DVec3) -> f64 {
    let r = p_uav_n - p_obs_n;
    let w = v_uav_n - v_obs_n;
    let (rl, wl) = (r.length(), w.length());
    if !(rl > 0.0 && wl > 0.0) {
        return core::f64::consts::FRAC_PI_2;
    }
    (r.dot(w) / (rl * wl)).clamp(-1.0, 1.0).acos()
}

/// The separation at the pair's straight-line closest approach from now
/// on, m: the least ‖(p_UAV + v_UAV·t) − (p_OBS + v_OBS·t)‖ over t ≥ 0, the
/// present separation where the pair opens or keeps its distance. Never
/// NaN: an input that is not finite gives 0, the most cautious miss.
#[must_use]
pub fn closest_approach_m(p_uav_n: DVec3, v_uav_n: DVec3, p_obs_n: DVec3, v_obs_n: DVec3) -> f64 {
    let r = p_uav_n - p_obs_n;
    let w = v_uav_n - v_obs_n;
    let ww = w.length_squared();
    let t = if ww > 0.0 {
        (-r.dot(w) / ww).max(0.0)
    } else {
        0.0
    };
    let m = (r + w * t).length();
    if m.is_finite() { m } else { 0.0 }
}

/// How eq. 15 is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ModeLogic {
    /// quatvo: enter when all three conditions of eq. 15 hold; then stay in
    /// avoidance until λ < λ* (the obstacle is passed) or d > d_safe. VO
    /// membership is not re-tested while in the mode.
    #[default]
    Latched,
    /// Eq. 15 literally, re-evaluated every guidance period.
    AsPrinted,
    /// [`Self::Latched`], but an avoidance that would end (the obstacle
    /// passed, or out of range) goes on while the velocity towards the goal
    /// is inside a threat's VO or a threat in range still closes (at that
    /// velocity or the present one), turning back towards it at the
    /// response's rate, once no threat in range closes, where that is
    /// clear; it ends once neither holds (docs/deviations.md D54).
    ResumeWhenClear,
}

impl ModeLogic {
    /// Whether an entered avoidance is latched (every logic but
    /// [`Self::AsPrinted`]).
    #[must_use]
    pub fn latches(self) -> bool {
        self != Self::AsPrinted
    }
}

/// The three quantities eq. 15 tests.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeInputs {
    /// Separation d_UO, m.
    pub distance_m: f64,
    /// Whether v_UAV lies inside the VO (eq. 14).
    pub in_vo: bool,
    /// λ, rad.
    pub lambda_rad: f64,
}

/// Why the mode is what it is after an update.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeReason {
    /// Off: the obstacle is farther than d_safe.
    Far,
    /// Off: v_UAV is outside the VO.
    OutsideVo,
    /// Off: λ ≤ λ*, the UAV is not closing on the obstacle.
    NotClosing,
    /// On: eq. 15 just became true.
    Entered,
    /// On: still avoiding.
    Continuing,
    /// Off: λ dropped below λ*, the obstacle is passed.
    ExitedPassed,
    /// Off: the obstacle moved beyond d_safe.
    ExitedFar,
}

/// Eq. 15's entry condition: near (d ≤ d_safe), inside the VO, and closing
/// (λ > λ*).
#[must_use]
pub fn enters(m: &ModeInputs, safe_distance_m: f64, lambda_star_rad: f64) -> bool {
    m.distance_m <= safe_distance_m && m.in_vo && m.lambda_rad > lambda_star_rad
}

/// One step of the mode logic: the new mode and the reason.
#[must_use]
pub fn next_mode(
    logic: ModeLogic,
    active: bool,
    m: &ModeInputs,
    safe_distance_m: f64,
    lambda_star_rad: f64,
) -> (bool, ModeReason) {
    let near = m.distance_m <= safe_distance_m;
    let closing = m.lambda_rad > lambda_star_rad;
    let enter = enters(m, safe_distance_m, lambda_star_rad);
    match (logic.latches(), active) {
        (true, true) => {
            if !near {
                (false, ModeReason::ExitedFar)
            } else if m.lambda_rad < lambda_star_rad {
                (false, ModeReason::ExitedPassed)
            } else {
                (true, ModeReason::Continuing)
            }
        }
        (_, was) => {
            if enter {
                (
                    true,
                    if was {
                        ModeReason::Continuing
                    } else {
                        ModeReason::Entered
                    },
                )
            } else if !near {
                (
                    false,
                    if was {
                        ModeReason::ExitedFar
                    } else {
                        ModeReason::Far
                    },
                )
            } else if !closing {
                (
                    false,
                    if was {
                        ModeReason::ExitedPassed
                    } else {
                        ModeReason::NotClosing
                    },
                )
            } else {
                (false, ModeReason::OutsideVo)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambda_is_obtuse_when_closing_and_right_at_closest_approach() {
        let p = DVec3::ZERO;
        let o = DVec3::new(500.0, 0.0, 0.0);
        assert!(lambda_rad(p, DVec3::new(40.0, 0.0, 0.0), o, DVec3::ZERO) > 3.1);
        let at_cpa = lambda_rad(
            DVec3::new(500.0, 120.0, 0.0),
            DVec3::new(40.0, 0.0, 0.0),
            o,
            DVec3::ZERO,
        );
        assert!((at_cpa - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(
            lambda_rad(
                DVec3::new(600.0, 120.0, 0.0),
                DVec3::new(40.0, 0.0, 0.0),
                o,
                DVec3::ZERO
            ) < 1.5
        );
    }

    #[test]
    fn latched_mode_ignores_vo_membership_until_passed() {
        let star = core::f64::consts::FRAC_PI_2;
        let inputs = |in_vo, lambda| ModeInputs {
            distance_m: 300.0,
            in_vo,
            lambda_rad: lambda,
        };
        let (on, r) = next_mode(ModeLogic::Latched, false, &inputs(true, 2.5), 500.0, star);
        assert!(on && r == ModeReason::Entered);
        // Out of the VO (the avoidance worked) but still closing: stays on.
        let (on, _) = next_mode(ModeLogic::Latched, true, &inputs(false, 2.0), 500.0, star);
        assert!(on);
        // The printed logic drops out here.
        let (on, _) = next_mode(ModeLogic::AsPrinted, true, &inputs(false, 2.0), 500.0, star);
        assert!(!on);
        let (on, r) = next_mode(ModeLogic::Latched, true, &inputs(false, 1.4), 500.0, star);
        assert!(!on && r == ModeReason::ExitedPassed);
        // The resume logic latches as the latch does (its hold on the way
        // to the goal is the decision's: all_threats.rs, tests/co_flying.rs).
        for (was, m) in [
            (false, inputs(true, 2.5)),
            (true, inputs(false, 2.0)),
            (true, inputs(false, 1.4)),
        ] {
            assert_eq!(
                next_mode(ModeLogic::ResumeWhenClear, was, &m, 500.0, star),
                next_mode(ModeLogic::Latched, was, &m, 500.0, star)
            );
        }
        assert!(ModeLogic::ResumeWhenClear.latches() && !ModeLogic::AsPrinted.latches());
    }
}
