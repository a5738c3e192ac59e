//! The Modified Voltage Potential (MVP; Eby 1994; Hoekstra, van Gent &
//! Ruigrok 2002), the reference resolution of high-density CD&R research
//! and of TU Delft's BlueSky.
//!
//! MVP is state-based. A pair is in conflict when the straight-line
//! prediction puts the intruder inside a cylinder (radius R, half-height
//! H) about the ownship within the look-ahead. For each conflict the
//! ownship's velocity changes by the displacement that moves the predicted
//! horizontal closest point of approach (CPA) out to the zone's edge (R
//! times a margin), spread over the time to the CPA; the changes of all
//! conflicts are summed. The displacement points from the intruder's CPA
//! position away, so it is the "repulsion" of the voltage potential.
//!
//! Conventions: n is NED; relative vectors are the intruder's minus the
//! ownship's; the resolution is horizontal (BlueSky's default), so only
//! the north and east components change. Details the descriptions leave
//! open follow BlueSky 1.1.1, our oracle (python/tests/test_mvp_bluesky.py,
//! docs/deviations.md D43): the head-on rule (a CPA miss of at most 10 m
//! is taken as 10 m to the right of the line of sight), the geometric
//! correction that keeps the new track from grazing the zone (the
//! "erratum" factor cos(asin(R/d) − asin(d_cpa/d))), the floor on the
//! relative speed (10⁻³ m/s) and on the vertical rate (10⁻⁶ m/s).
//!
//! Two guards BlueSky does not have keep every output finite: a horizontal
//! range of zero takes the line of sight along the ownship's track (north
//! if it has none), and the time to the CPA is floored at
//! [`MIN_TIME_TO_CPA_S`].

use crate::by_source::VelocitySource;
use crate::error::{GuidanceError, param};
use crate::state::{KinematicState, ObstacleState};
use glam::DVec3;
use quatvo_math::require::positive;

/// The miss distance below which a conflict is taken as head-on, m.
pub const HEAD_ON_MISS_M: f64 = 10.0;

/// The floor on |t_cpa| in the displacement, s (one plant step).
pub const MIN_TIME_TO_CPA_S: f64 = 0.01;

/// The floor on the squared horizontal relative speed, m²/s².
const MIN_REL_SPEED_SQ: f64 = 1e-6;

/// The floor on the vertical relative rate, m/s.
const MIN_REL_RATE: f64 = 1e-6;

/// A conflict as MVP's state-based detection finds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MvpConflict {
    /// The time of the horizontal CPA, s (negative once past it).
    pub t_cpa_s: f64,
    /// The time the zone is entered (negative: already inside), s.
    pub t_in_s: f64,
    /// The predicted horizontal miss at the CPA, m.
    pub miss_m: f64,
}

/// MVP's settings: the look-ahead of its detection and the factor on the
/// zone's radius that the resolution aims for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MvpSettings {
    /// Conflicts entered later than this are ignored, s.
    pub look_ahead_s: f64,
    /// The resolution moves the CPA out to R × this (BlueSky's `RFACH`;
    /// 1.05 in BlueSky 1.1.1's shipped settings).
    pub margin: f64,
}

impl MvpSettings {
    /// BlueSky 1.1.1's shipped margin on the zone radius (`asas_marh`).
    pub const BLUESKY_MARGIN: f64 = 1.05;

    /// Settings with BlueSky's margin and `look_ahead_s`.
    #[must_use]
    pub fn with_look_ahead(look_ahead_s: f64) -> Self {
        Self {
            look_ahead_s,
            margin: Self::BLUESKY_MARGIN,
        }
    }

    /// Validated settings: both positive and finite.
    ///
    /// # Errors
    /// Names `look_ahead_s` or `margin` when it is not.
    pub fn new(look_ahead_s: f64, margin: f64) -> Result<Self, GuidanceError> {
        Ok(Self {
            look_ahead_s: param("look_ahead_s", "look_ahead_s", positive(look_ahead_s))?,
            margin: param("margin", "margin", positive(margin))?,
        })
    }
}

/// The horizontal parts of a relative vector (north, east).
fn horizontal(v: DVec3) -> DVec3 {
    DVec3::new(v.x, v.y, 0.0)
}

/// MVP's state-based detection of one intruder at `rel_p_n` moving at
/// `rel_v_n` relative to the ownship (both intruder minus ownship, NED),
/// against a zone of `radius_m` and `half_height_m`: `None` when the
/// straight lines do not meet the zone within `look_ahead_s`.
#[must_use]
pub fn detect(
    rel_p_n: DVec3,
    rel_v_n: DVec3,
    radius_m: f64,
    half_height_m: f64,
    look_ahead_s: f64,
) -> Option<MvpConflict> {
    let (dp, dv) = (horizontal(rel_p_n), horizontal(rel_v_n));
    let speed_sq = dv.length_squared().max(MIN_REL_SPEED_SQ);
    let t_cpa_s = -dp.dot(dv) / speed_sq;
    let miss_sq = (dp.length_squared() - t_cpa_s * t_cpa_s * speed_sq).abs();
    let r_sq = radius_m * radius_m;
    if miss_sq >= r_sq {
        return None;
    }
    let half_s = (r_sq - miss_sq).max(0.0).sqrt() / speed_sq.sqrt();
    // Heights up, as the zone's: the intruder's above the ownship.
    let (h, rate) = (-rel_p_n.z, -rel_v_n.z);
    let rate = if rate.abs() < MIN_REL_RATE {
        MIN_REL_RATE
    } else {
        rate
    };
    let (a, b) = ((-half_height_m - h) / rate, (half_height_m - h) / rate);
    let t_in_s = a.min(b).max(t_cpa_s - half_s);
    let t_out_s = a.max(b).min(t_cpa_s + half_s);
    (t_in_s <= t_out_s && t_out_s > 0.0 && t_in_s < look_ahead_s).then_some(MvpConflict {
        t_cpa_s,
        t_in_s,
        miss_m: miss_sq.sqrt(),
    })
}

/// The line of sight's horizontal direction, with the guard for a range
/// of zero: along `v_own_n`'s track, else north.
fn line_of_sight(rel_p_n: DVec3, v_own_n: DVec3) -> (DVec3, f64) {
    let d = horizontal(rel_p_n);
    let range = d.length();
    let u = d
        .try_normalize()
        .or_else(|| horizontal(v_own_n).try_normalize())
        .unwrap_or(DVec3::X);
    (u, range)
}

/// The velocity change MVP asks of the ownship for one conflict, n-frame,
/// m/s (horizontal; the vertical component is zero). `radius_m` is the
/// zone's radius before the margin.
#[must_use]
pub fn displacement(
    rel_p_n: DVec3,
    rel_v_n: DVec3,
    v_own_n: DVec3,
    conflict: &MvpConflict,
    radius_m: f64,
    margin: f64,
) -> DVec3 {
    let r = radius_m * margin;
    let (los, range) = line_of_sight(rel_p_n, v_own_n);
    let mut cpa = horizontal(rel_p_n + rel_v_n * conflict.t_cpa_s);
    let mut miss = cpa.length();
    let intrusion = r - miss;
    if miss <= HEAD_ON_MISS_M {
        // To the right of the line of sight (north → east), 10 m out.
        miss = HEAD_ON_MISS_M;
        cpa = DVec3::new(-los.y, los.x, 0.0) * miss;
    }
    let t = conflict.t_cpa_s.abs().max(MIN_TIME_TO_CPA_S);
    let push = if r < range && miss < range {
        let erratum = ((r / range).asin() - (miss / range).asin()).cos();
        r / erratum - miss
    } else {
        intrusion
    };
    // The ownship moves away from the intruder's CPA position.
    -cpa * (push / (t * miss))
}

/// MVP's resolution against every intruder, as `(p_n, v_n, radius_m,
/// half_height_m)`: the ownship's new velocity (its velocity plus the
/// summed displacements, the vertical rate kept) and how many intruders
/// were in conflict.
#[must_use]
pub fn resolve<I>(
    p_own_n: DVec3,
    v_own_n: DVec3,
    intruders: I,
    settings: &MvpSettings,
) -> (DVec3, usize)
where
    I: IntoIterator<Item = (DVec3, DVec3, f64, f64)>,
{
    let mut dv = DVec3::ZERO;
    let mut conflicts = 0;
    for (p_n, v_n, radius_m, half_height_m) in intruders {
        let (rel_p, rel_v) = (p_n - p_own_n, v_n - v_own_n);
        let found = detect(rel_p, rel_v, radius_m, half_height_m, settings.look_ahead_s);
        if let Some(c) = found {
            dv += displacement(rel_p, rel_v, v_own_n, &c, radius_m, settings.margin);
            conflicts += 1;
        }
    }
    (v_own_n + dv, conflicts)
}

/// `velocity_n`'s track at `v_own_n`'s horizontal speed and vertical rate:
/// a heading-only resolution (BlueSky's `RMETHH HDG`), what a fixed-wing
/// aircraft that holds its airspeed can fly. `v_own_n` if the track is
/// undefined.
#[must_use]
pub fn heading_only(velocity_n: DVec3, v_own_n: DVec3) -> DVec3 {
    let speed = horizontal(v_own_n).length();
    horizontal(velocity_n)
        .try_normalize()
        .map_or(v_own_n, |u| u * speed + DVec3::new(0.0, 0.0, v_own_n.z))
}

/// MVP as a [`VelocitySource`] (the campaigns' `mvp` arm): heading-only,
/// the intruders' zones cylinders of their protected radius, that radius
/// high (the cylinder about the protected sphere). With no conflict it
/// keeps the current velocity, as BlueSky's resolution does until the CPA
/// is passed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mvp {
    /// The detection's look-ahead and the margin.
    pub settings: MvpSettings,
    /// Fly the resolution level, at the UAV's speed, instead of keeping its
    /// vertical rate: what the VO gets with `plane_frame = "level"` (D48),
    /// so that in an altitude band MVP keeps its level too.
    pub level: bool,
}

impl VelocitySource for Mvp {
    fn name(&self) -> &'static str {
        "mvp"
    }

    fn velocity(
        &mut self,
        state: &KinematicState,
        intruders: &[(ObstacleState, f64)],
    ) -> Option<DVec3> {
        let zones = intruders.iter().map(|(o, r)| (o.p_n, o.v_n, *r, *r));
        let (v, _) = resolve(state.p_n, state.v_n, zones, &self.settings);
        let track = heading_only(v, state.v_n);
        if self.level {
            let level = DVec3::new(track.x, track.y, 0.0);
            return Some(
                level
                    .try_normalize()
                    .map_or(track, |u| u * state.v_n.length()),
            );
        }
        Some(track)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// By hand: an intruder 2 km north coming south at 40 m/s with the
    /// ownship north at 40 m/s, `offset_m` east of the line: the CPA is at
    /// t = 25 s with the miss `offset_m`, and the zone of 100 m (half-height
    /// 100 m) is entered at 25 − √(100² − offset²)/80 s.
    #[test]
    fn detection_matches_the_straight_line_cpa_by_hand() {
        let (p, v) = (DVec3::new(2000.0, 30.0, 0.0), DVec3::new(-80.0, 0.0, 0.0));
        let c = detect(p, v, 100.0, 100.0, 60.0).unwrap();
        assert!((c.t_cpa_s - 25.0).abs() < 1e-12);
        assert!((c.miss_m - 30.0).abs() < 1e-9);
        let t_in = 25.0 - (100.0f64 * 100.0 - 30.0 * 30.0).sqrt() / 80.0;
        assert!((c.t_in_s - t_in).abs() < 1e-9);
        assert!(
            detect(p, v, 100.0, 100.0, 20.0).is_none(),
            "beyond the look-ahead"
        );
        assert!(detect(p + DVec3::new(0.0, 0.0, -150.0), v, 100.0, 100.0, 60.0).is_none());
        assert!(detect(DVec3::new(2000.0, 130.0, 0.0), v, 100.0, 100.0, 60.0).is_none());
    }

    /// Geometry: the erratum makes the new relative track tangent to the
    /// zone (its normal turns by asin(R/d) − asin(m/d), so it meets the CPA
    /// ray at R / cos of that). So after one displacement the straight-line
    /// miss is R·margin; where the head-on rule replaced a miss m ≤ 10 m by
    /// 10 m to the right, it is short by at most 10 + m. The ownship moves
    /// away from the intruder's side (left, head-on).
    #[test]
    fn the_new_track_is_tangent_to_the_zone_by_geometry() {
        let own_v = DVec3::new(40.0, 0.0, 0.0);
        let settings = MvpSettings::with_look_ahead(120.0);
        for offset in [-60.0, -20.0, -5.0, 0.0, 5.0, 35.0, 80.0] {
            let p = DVec3::new(2000.0, offset, 0.0);
            let v = DVec3::new(-40.0, 0.0, 0.0);
            let (new_v, n) = resolve(DVec3::ZERO, own_v, [(p, v, 100.0, 50.0)], &settings);
            assert_eq!(n, 1);
            let w = v - new_v;
            let t = -p.dot(w) / w.length_squared();
            let miss = (p + w * t).length();
            let f64_offset: f64 = offset;
            if f64_offset.abs() > HEAD_ON_MISS_M {
                assert!((miss - 105.0).abs() < 1e-6, "offset {offset}: miss {miss}");
                assert_eq!(new_v.y.signum(), -f64_offset.signum(), "away from it");
            } else {
                let short = HEAD_ON_MISS_M + f64_offset.abs();
                assert!(miss >= 105.0 - short - 1e-6, "offset {offset}: miss {miss}");
                assert!(new_v.y < 0.0, "head-on: the CPA is taken right, so left");
            }
        }
    }

    /// The guards: coincident positions, a zero relative velocity, a CPA
    /// now: every output finite.
    #[test]
    fn degenerate_geometry_gives_finite_velocities() {
        let v = DVec3::new(40.0, 0.0, 0.0);
        let s = MvpSettings::with_look_ahead(60.0);
        for (p, w) in [
            (DVec3::ZERO, v),
            (DVec3::new(50.0, 0.0, 0.0), v),
            (DVec3::new(0.0, 50.0, 0.0), DVec3::new(40.0, 0.0, 0.0)),
            (DVec3::ZERO, DVec3::ZERO),
        ] {
            let (nv, _) = resolve(DVec3::ZERO, v, [(p, w, 100.0, 100.0)], &s);
            assert!(nv.is_finite(), "{p} {w}: {nv}");
            assert!(heading_only(nv, v).is_finite());
        }
        assert!(heading_only(DVec3::ZERO, DVec3::ZERO).is_finite());
    }

    /// A descending UAV (40 m/s north, 5 m/s down) against a head-on
    /// intruder 20 m east: the level MVP's velocity has no vertical
    /// component and the UAV's speed (the oracle: the geometry of a level
    /// vector), and the same track as the heading-only one.
    #[test]
    fn level_mvp_flies_its_track_level_at_the_uavs_speed() {
        let state = KinematicState {
            p_n: DVec3::ZERO,
            v_n: DVec3::new(40.0, 0.0, 5.0),
            q_nb: glam::DQuat::IDENTITY,
        };
        let o = ObstacleState {
            p_n: DVec3::new(1000.0, 20.0, 0.0),
            v_n: DVec3::new(-40.0, 0.0, 0.0),
            cooperative: false,
            protected_radius_m: None,
            uncertainty_m: 0.0,
            turn_rate_rad_s: 0.0,
            climb_accel_m_s2: 0.0,
        };
        let settings = MvpSettings::with_look_ahead(25.0);
        let mut kept = Mvp {
            settings,
            level: false,
        };
        let mut level = Mvp {
            settings,
            level: true,
        };
        let k = kept.velocity(&state, &[(o, 152.4)]).unwrap();
        let l = level.velocity(&state, &[(o, 152.4)]).unwrap();
        assert_eq!(k.z, 5.0);
        assert_eq!(l.z, 0.0);
        assert!((l.length() - state.v_n.length()).abs() < 1e-9);
        assert!(k.y.abs() > 0.1, "it resolves: {k}");
        let track = |v: DVec3| v.y.atan2(v.x);
        assert!((track(k) - track(l)).abs() < 1e-12);
    }
}
