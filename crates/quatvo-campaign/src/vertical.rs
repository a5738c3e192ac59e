//! The `tcas-like` arm: the simplest vertical rule the field knows. At the
//! first warning it predicts the closest approach of the most urgent
//! intruder on straight lines and picks the vertical sense that opens the
//! vertical miss there (climb if the intruder will be below or level,
//! descend if above), then climbs or descends at a fixed rate, keeping its
//! heading and speed, until the threat is gone; the sense is kept through
//! the encounter, as TCAS keeps its resolution advisory. The rate is a
//! TCAS II climb advisory's, 1,500 ft/min.
//!
//! Near the ground it inhibits descents, as TCAS II does (Descend RAs
//! below 1,100 ft): with a floor (the scenario's `[terrain]`, the same
//! [`quatvo_geometry::Floor`] quatvo's decision keeps, D58), it climbs
//! where the descent at its rate would reach the floor within the floor's
//! horizon, and a descent under way is slowed to what the floor allows.

use glam::DVec3;
use quatvo_guidance::{KinematicState, ObstacleState, VelocitySource};

/// A TCAS climb advisory's vertical rate, m/s (1,500 ft/min).
pub const TCAS_RATE_M_S: f64 = 7.62;

/// The vertical rule as a [`VelocitySource`].
#[derive(Clone, Copy, Debug)]
pub struct VerticalRule {
    /// The vertical rate flown, m/s.
    pub rate_m_s: f64,
    /// The floor whose descents it inhibits (`None`: no ground).
    pub floor: Option<quatvo_geometry::Floor>,
    /// The sense chosen (−1: climb, +1: descend, NED), kept once chosen.
    sense: Option<f64>,
}

impl Default for VerticalRule {
    fn default() -> Self {
        Self {
            rate_m_s: TCAS_RATE_M_S,
            floor: None,
            sense: None,
        }
    }
}

impl VerticalRule {
    /// The rule with the descent inhibit of `floor`.
    #[must_use]
    pub fn with_floor(floor: Option<quatvo_geometry::Floor>) -> Self {
        Self {
            floor,
            ..Self::default()
        }
    }
}

/// The time of the straight-line closest approach of `o` to the UAV (≥ 0),
/// s, and the intruder's height above the UAV there, m.
fn cpa(state: &KinematicState, o: &ObstacleState) -> (f64, f64) {
    let (r, w) = (o.p_n - state.p_n, o.v_n - state.v_n);
    let t = if w.length_squared() > 0.0 {
        (-r.dot(w) / w.length_squared()).max(0.0)
    } else {
        0.0
    };
    (t, -(r.z + w.z * t))
}

impl VelocitySource for VerticalRule {
    fn name(&self) -> &'static str {
        "tcas-like"
    }

    fn velocity(
        &mut self,
        state: &KinematicState,
        intruders: &[(ObstacleState, f64)],
    ) -> Option<DVec3> {
        let speed = state.v_n.length();
        let first = intruders
            .iter()
            .map(|(o, _)| cpa(state, o))
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        let allowed = (self.floor).map_or(f64::INFINITY, |f| f.max_descent_m_s(state.p_n.z));
        let rate = self.rate_m_s.min(speed);
        // Above (positive height): descend, unless the floor inhibits it;
        // below or level: climb.
        let down = first.1 > 0.0 && rate <= allowed;
        let sense = *self.sense.get_or_insert(if down { 1.0 } else { -1.0 });
        let horizontal = DVec3::new(state.v_n.x, state.v_n.y, 0.0).try_normalize()?;
        let rate = if sense > 0.0 { rate.min(allowed) } else { rate };
        let level = (speed * speed - rate * rate).max(0.0).sqrt();
        Some(horizontal * level + DVec3::new(0.0, 0.0, sense * rate))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    fn intruder(up_m: f64) -> ObstacleState {
        ObstacleState {
            p_n: DVec3::new(1000.0, 0.0, -up_m),
            v_n: DVec3::new(-40.0, 0.0, 0.0),
            cooperative: false,
            protected_radius_m: None,
            uncertainty_m: 0.0,
            turn_rate_rad_s: 0.0,
            climb_accel_m_s2: 0.0,
        }
    }

    /// By hand: north at 40 m/s, an intruder 1 km ahead coming south. 20 m
    /// below at the CPA: climb at 7.62 m/s; 20 m above: descend; the speed
    /// is kept (√(40² − 7.62²) level), and the sense, once chosen, stays.
    #[test]
    fn the_sense_opens_the_vertical_miss_at_the_cpa_by_hand() {
        let state = KinematicState {
            p_n: DVec3::ZERO,
            v_n: DVec3::new(40.0, 0.0, 0.0),
            q_nb: DQuat::IDENTITY,
        };
        let mut rule = VerticalRule::default();
        let v = rule.velocity(&state, &[(intruder(-20.0), 100.0)]).unwrap();
        assert!((v.z + 7.62).abs() < 1e-12, "climb: {v}");
        assert!((v.x - (40.0f64 * 40.0 - 7.62 * 7.62).sqrt()).abs() < 1e-12);
        assert!((v.length() - 40.0).abs() < 1e-12);
        let again = rule.velocity(&state, &[(intruder(20.0), 100.0)]).unwrap();
        assert_eq!(again, v, "the sense is kept");
        let mut fresh = VerticalRule::default();
        let down = fresh.velocity(&state, &[(intruder(20.0), 100.0)]).unwrap();
        assert!((down.z - 7.62).abs() < 1e-12, "descend: {down}");
    }

    /// With a floor 100 m below and a horizon of 25 s (4 m/s allowed, under
    /// the rate of 7.62 m/s), an intruder above makes it climb; 500 m below
    /// (20 m/s), descend. A descent under way 50 m above the floor slows to
    /// 2 m/s, whose straight path reaches the floor in exactly 25 s.
    #[test]
    fn near_the_floor_it_climbs_instead_and_a_descent_slows_to_the_floors_allowance() {
        let at = |z: f64| KinematicState {
            p_n: DVec3::new(0.0, 0.0, z),
            v_n: DVec3::new(40.0, 0.0, 0.0),
            q_nb: DQuat::IDENTITY,
        };
        let floor = quatvo_geometry::Floor {
            z_n_m: 0.0,
            horizon_s: 25.0,
        };
        let above = |z: f64| ObstacleState {
            p_n: DVec3::new(1000.0, 0.0, z - 20.0),
            ..intruder(0.0)
        };
        let mut near = VerticalRule::with_floor(Some(floor));
        let v = near
            .velocity(&at(-100.0), &[(above(-100.0), 100.0)])
            .unwrap();
        assert!((v.z + 7.62).abs() < 1e-12, "climb: {v}");
        let mut far = VerticalRule::with_floor(Some(floor));
        let v = far
            .velocity(&at(-500.0), &[(above(-500.0), 100.0)])
            .unwrap();
        assert!((v.z - 7.62).abs() < 1e-12, "descend: {v}");
        let v = far.velocity(&at(-50.0), &[(above(-50.0), 100.0)]).unwrap();
        assert!(
            (v.z - 2.0).abs() < 1e-12 && (v.length() - 40.0).abs() < 1e-12,
            "{v}"
        );
        assert!((50.0 / v.z - 25.0).abs() < 1e-9);
    }
}
