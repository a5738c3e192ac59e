//! One avoidance decision against every intruder ([`avoid`]): per plane,
//! the blocked α set is the union of every intruder's blocked arcs; the
//! choice is the smallest |α| that is free in any plane (the paper's rule,
//! over the union). When no plane has a free α within ±α_max, the least-bad
//! choice is the candidate with the largest time to the first conflict.
//!
//! Conventions: n-frame (NED), m and m/s, angles in rad. No allocation:
//! up to [`MAX_INTRUDERS`] intruders, beyond that a typed error. The result
//! does not depend on the order of the intruders.

use crate::cone::VoCone;
use crate::error::{GeometryError, check_vec};
use crate::plane::{AvoidancePlane, SFrame};
use crate::select::{PAPER_PLANES_RAD, PlaneSource, REFINED_PLANES_RAD};
use crate::velocity::{
    blocked_arcs, blocks, boundary_quartic, check_alpha_max, direction_t, exit_from, roots_around,
    step_outside,
};
use arrayvec::ArrayVec;
use glam::DVec3;

/// The most intruders one decision takes.
pub const MAX_INTRUDERS: usize = 64;

/// Two |α| closer than this are a tie, rad (10⁻⁹): the tie goes to +α,
/// then to the earlier plane. Without it, two mirror-image UAVs (head-on)
/// could break an exact tie by rounding in opposite ways and turn to the
/// same side of the world.
pub const TIE_RAD: f64 = 1e-9;

/// Step of the least-bad sweep over α, rad (0.01°).
pub const LEAST_BAD_STEP_RAD: f64 = 0.01 * core::f64::consts::PI / 180.0;

/// The UAV that avoids: position and velocity (n-frame) and its s-frame,
/// whose x axis lies along the velocity and whose roll fixes the planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ownship {
    /// Position p_UAV^n, m.
    pub p_n: DVec3,
    /// Velocity v_UAV^n, m/s.
    pub v_n: DVec3,
    /// The s-frame (its x axis along `v_n`).
    pub frame: SFrame,
}

impl Ownship {
    /// An ownship with a wings-level s-frame ([`SFrame::from_velocity`]).
    pub fn new(p_n: DVec3, v_n: DVec3) -> Result<Self, GeometryError> {
        check_vec("p_n", p_n)?;
        Ok(Self {
            p_n,
            v_n,
            frame: SFrame::from_velocity(v_n)?,
        })
    }
}

/// An intruder: position and velocity (n-frame) and its protected radius
/// (`r_UAV + r_OBS` of eq. 10), m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intruder {
    /// Position p_OBS^n, m.
    pub p_n: DVec3,
    /// Velocity v_OBS^n, m/s.
    pub v_n: DVec3,
    /// Protected radius r_ps, m.
    pub protected_radius_m: f64,
}

/// The decision's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AvoidConfig<'a> {
    /// The plane set 𝒜𝒢, rad (the refined set is tried when none is free).
    pub planes_rad: &'a [f64],
    /// The turn limit α_max, rad, in (0, π).
    pub alpha_max_rad: f64,
    /// Whether the refined plane set is tried when no configured plane has
    /// a free α (false keeps a fixed plane fixed).
    pub refine: bool,
}

impl Default for AvoidConfig<'static> {
    /// The paper's planes, α_max = 90° (Table 1), refinement on.
    fn default() -> Self {
        Self {
            planes_rad: &PAPER_PLANES_RAD,
            alpha_max_rad: core::f64::consts::FRAC_PI_2,
            refine: true,
        }
    }
}

/// How the velocity was chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AvoidOutcome {
    /// v_UAV is outside every VO: keep it (α = 0).
    Clear,
    /// A free α: the smallest |α| outside every VO, from the configured
    /// planes or, when none had one, the refined planes.
    Free {
        /// Which set the plane came from.
        source: PlaneSource,
    },
    /// No plane has a free α within ±α_max: the candidate with the largest
    /// time to the first conflict (swept at [`LEAST_BAD_STEP_RAD`] over the
    /// configured planes).
    LeastBad {
        /// Time to the first conflict at the chosen velocity, s.
        time_to_conflict_s: f64,
    },
}

/// The decision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Avoidance {
    /// The avoidance velocity v_avo, n-frame, m/s (the UAV's speed).
    pub velocity_n: DVec3,
    /// The plane δ, rad.
    pub delta_rad: f64,
    /// The rotation α of eq. 22, rad.
    pub alpha_rad: f64,
    /// How it was chosen.
    pub outcome: AvoidOutcome,
}

/// The cones of the intruders, in a canonical order (not the intruders').
/// Stack storage without initialising the unused slots.
#[derive(Default)]
struct Cones {
    cones: ArrayVec<VoCone, MAX_INTRUDERS>,
    /// Whether each cone [`blocks`] the candidate at α = 0, x̂_s·speed (the
    /// same vector in every plane).
    at_zero: ArrayVec<bool, MAX_INTRUDERS>,
}

impl Cones {
    /// Fills the (empty) set with the intruders' cones, in place.
    fn fill(&mut self, own: &Ownship, intruders: &[Intruder]) -> Result<(), GeometryError> {
        if intruders.len() > MAX_INTRUDERS {
            return Err(GeometryError::TooManyIntruders {
                given: intruders.len(),
                max: MAX_INTRUDERS,
            });
        }
        for i in intruders {
            self.cones
                .push(VoCone::new(own.p_n, i.p_n, i.v_n, i.protected_radius_m)?);
        }
        // A canonical order, so that the walk below (whose last digits can
        // depend on the order it meets the cones in) gives one answer for
        // every order of the intruders.
        let key = |c: &VoCone| {
            let (r, o) = (c.relative_position_m, c.apex_m_s);
            [r.x, r.y, r.z, o.x, o.y, o.z, c.protected_radius_m]
        };
        self.cones.sort_unstable_by(|a, b| {
            key(a)
                .iter()
                .zip(key(b).iter())
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(core::cmp::Ordering::Equal)
        });
        let v0 = own.frame.x * own.v_n.length();
        for c in &self.cones {
            self.at_zero.push(blocks(c, v0));
        }
        Ok(())
    }

    fn iter(&self) -> impl Iterator<Item = &VoCone> {
        self.cones.iter()
    }

    /// Whether some cone holds `v` beyond the boundary's tolerance
    /// ([`blocks`]: the same test as the walk's and the arcs' ends').
    fn blocks(&self, v: DVec3) -> bool {
        self.iter().any(|c| blocks(c, v))
    }

    /// Time to the first conflict at velocity `v`, s (∞ if none).
    fn time_to_conflict(&self, v: DVec3) -> f64 {
        self.iter()
            .map(|c| hit_time(c, v))
            .fold(f64::INFINITY, f64::min)
    }
}

/// First time the UAV at `v` touches `c`'s sphere: the smaller root of
/// ‖r + w t‖² = r_ps² with r the UAV-from-obstacle position, w = v − v_OBS.
fn hit_time(c: &VoCone, v: DVec3) -> f64 {
    let r = -c.relative_position_m;
    let w = v - c.apex_m_s;
    let (a, b) = (w.length_squared(), r.dot(w));
    let cc = r.length_squared() - c.protected_radius_m * c.protected_radius_m;
    let disc = b * b - a * cc;
    if !(a > 0.0) || b >= 0.0 || disc < 0.0 {
        return f64::INFINITY;
    }
    ((-b - disc.sqrt()) / a).max(0.0)
}

/// The first t (= tan(α/2)) from 0 in direction `dir` (±1) that no cone
/// blocks: from t = 0 (blocked), each cone that blocks the current t moves
/// it to the end of its blocked arc (the nearest root of its quartic that
/// way), until none blocks. Every point passed is blocked by the cone that
/// moved past it, so no free point is skipped; only cones that block a
/// point on the way are solved, and only for their nearest roots. Returns
/// `Err(())` if a quartic vanishes or the walk does not settle (then the
/// full union is computed instead), `Ok(None)` if the walk reaches ±α_max.
fn walk_out(
    cones: &Cones,
    solved: &mut ArrayVec<Option<Solved>, MAX_INTRUDERS>,
    plane: &AvoidancePlane,
    speed: f64,
    dir: f64,
    t_max: f64,
) -> Result<Option<f64>, ()> {
    let mut t = 0.0;
    for _ in 0..4 * cones.cones.len() + 8 {
        let mut moved = false;
        for (i, c) in cones.iter().enumerate() {
            // At t = 0 every plane's candidate is x̂_s·speed: known per cone.
            let blocked = if t == 0.0 {
                cones.at_zero[i]
            } else {
                blocks(c, direction_t(plane, t).0 * speed)
            };
            if !blocked {
                continue;
            }
            let s = match solved[i] {
                Some(s) => s,
                None => {
                    let p = boundary_quartic(c, plane, speed).ok_or(())?;
                    let s = Solved {
                        p,
                        at_zero: roots_around(&p, 0.0, t_max),
                    };
                    solved[i] = Some(s);
                    s
                }
            };
            // The roots around 0 serve both directions' first step.
            let (below, above) = if t == 0.0 {
                s.at_zero
            } else {
                roots_around(&s.p, t, t_max)
            };
            let root = if dir > 0.0 { above } else { below };
            match exit_from(c, plane, speed, root, t, dir, t_max) {
                Some(e) => t = e,
                None => return Ok(None),
            }
            moved = true;
        }
        if !moved {
            return Ok(Some(t));
        }
    }
    Err(())
}

/// A cone's boundary quartic in one plane and its roots around α = 0.
#[derive(Clone, Copy)]
struct Solved {
    p: [f64; 5],
    at_zero: (Option<f64>, Option<f64>),
}

/// The free α nearest 0 in one plane, or `None`: [`walk_out`] both ways,
/// else the full union ([`free_in_plane_by_union`]).
fn free_in_plane(cones: &Cones, plane: &AvoidancePlane, speed: f64, alpha_max: f64) -> Option<f64> {
    let t_max = (0.5 * alpha_max).tan();
    let mut solved = ArrayVec::<Option<Solved>, MAX_INTRUDERS>::new();
    for _ in cones.iter() {
        solved.push(None);
    }
    let below = walk_out(cones, &mut solved, plane, speed, -1.0, t_max);
    let above = walk_out(cones, &mut solved, plane, speed, 1.0, t_max);
    let (Ok(below), Ok(above)) = (below, above) else {
        return free_in_plane_by_union(cones, plane, speed, alpha_max);
    };
    let alpha = |t: f64| 2.0 * t.atan();
    nearer_to_zero(below.map(alpha), above.map(alpha))
}

/// Of a free α below 0 and one above, the one nearer 0; a tie within
/// [`TIE_RAD`] goes to +α.
fn nearer_to_zero(below: Option<f64>, above: Option<f64>) -> Option<f64> {
    match (below, above) {
        (Some(l), Some(h)) => Some(if -l < h - TIE_RAD { l } else { h }),
        (l, h) => l.or(h),
    }
}

/// The free α nearest 0 in one plane from the union of every cone's
/// blocked arcs, or `None`.
fn free_in_plane_by_union(
    cones: &Cones,
    plane: &AvoidancePlane,
    speed: f64,
    alpha_max: f64,
) -> Option<f64> {
    const MAX_ARCS: usize = 3 * MAX_INTRUDERS;
    let mut arcs: ArrayVec<(f64, f64), MAX_ARCS> = ArrayVec::new();
    for c in cones.iter() {
        for &a in blocked_arcs(c, plane, speed, alpha_max).as_slice() {
            // At most three arcs per cone: never full.
            let _ = arcs.try_push(a);
        }
    }
    let arcs = arcs.as_mut_slice();
    arcs.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
    // Merge the sorted arcs; keep the merged interval that contains α = 0.
    let mut component = None;
    let mut current: Option<(f64, f64)> = None;
    for &(a, b) in arcs.iter() {
        current = match current {
            Some((l, h)) if a <= h => Some((l, h.max(b))),
            done => {
                component = component.or(done.filter(|&(l, h)| l <= 0.0 && 0.0 <= h));
                Some((a, b))
            }
        };
    }
    component = component.or(current.filter(|&(l, h)| l <= 0.0 && 0.0 <= h));
    // None: the arcs missed v_UAV by a rounding; leave from α = 0 itself.
    let (lo, hi) = component.unwrap_or((0.0, 0.0));
    let below = (lo > -alpha_max).then_some(lo);
    let above = (hi < alpha_max).then_some(hi);
    let outside = |a: f64, dir: f64| leave_all(cones, plane, speed, a, dir, alpha_max);
    nearer_to_zero(
        below.and_then(|a| outside(a, -1.0)),
        above.and_then(|a| outside(a, 1.0)),
    )
}

/// `alpha` if its velocity is outside every cone; else the first point
/// outside in direction `dir` (±1, away from α = 0), by
/// [`step_outside`] (the arcs' ends are polished roots, which can sit a
/// hair inside). `None` beyond ±α_max.
fn leave_all(
    cones: &Cones,
    plane: &AvoidancePlane,
    speed: f64,
    alpha: f64,
    dir: f64,
    alpha_max: f64,
) -> Option<f64> {
    // A hair of slack so that α = ±α_max itself can be the answer.
    let limit = alpha_max * (1.0 + 1e-15) + f64::MIN_POSITIVE;
    step_outside(alpha, dir, limit, |a| {
        cones.blocks(plane.velocity(a, speed))
    })
}

/// The smallest free |α| over `planes`: `(δ, α)`, ties ([`TIE_RAD`]) to the
/// earlier plane.
fn best_free(cones: &Cones, own: &Ownship, planes: &[f64], alpha_max: f64) -> Option<(f64, f64)> {
    let speed = own.v_n.length();
    let mut best: Option<(f64, f64)> = None;
    for &d in planes {
        let plane = AvoidancePlane::new(&own.frame, d);
        if let Some(a) = free_in_plane(cones, &plane, speed, alpha_max)
            && best.is_none_or(|(_, b)| a.abs() < b.abs() - TIE_RAD)
        {
            best = Some((d, a));
        }
    }
    best
}

/// The candidate with the largest time to the first conflict, swept at
/// [`LEAST_BAD_STEP_RAD`] over `planes` (ties to smaller |α|, then the
/// earlier plane): `(δ, α, time)`.
fn least_bad(cones: &Cones, own: &Ownship, planes: &[f64], alpha_max: f64) -> (f64, f64, f64) {
    let speed = own.v_n.length();
    let steps = (alpha_max / LEAST_BAD_STEP_RAD).floor() as i64;
    let mut best = (0.0, 0.0, cones.time_to_conflict(own.v_n));
    for &d in planes {
        let plane = AvoidancePlane::new(&own.frame, d);
        for k in 0..=steps + 1 {
            let mag = (k as f64 * LEAST_BAD_STEP_RAD).min(alpha_max);
            for a in [mag, -mag] {
                let t = cones.time_to_conflict(plane.velocity(a, speed));
                if t > best.2 {
                    best = (d, a, t);
                }
            }
        }
    }
    best
}

/// One avoidance decision for `own` against every intruder (eqs. 22–23 over
/// the union of the VOs, Algorithm 1's plane rule).
///
/// Errors: non-finite or out-of-domain input, α_max outside (0, π), zero
/// speed, more than [`MAX_INTRUDERS`] intruders, and
/// [`GeometryError::InConflict`] when the UAV is already inside an
/// intruder's protected sphere.
pub fn avoid(
    own: &Ownship,
    intruders: &[Intruder],
    cfg: &AvoidConfig<'_>,
) -> Result<Avoidance, GeometryError> {
    check_vec("v_uav_n", own.v_n)?;
    check_alpha_max(cfg.alpha_max_rad)?;
    if own.v_n.length() == 0.0 {
        return Err(GeometryError::ZeroSpeed);
    }
    check_vec("own.p_n", own.p_n)?;
    if cfg.planes_rad.iter().any(|d| !d.is_finite()) {
        return Err(GeometryError::InvalidArgument {
            name: "planes_rad",
            problem: "must be finite",
        });
    }
    let frame_ok = [own.frame.x, own.frame.y, own.frame.z]
        .iter()
        .all(|a| a.is_finite())
        && own.frame.x.dot(own.v_n.normalize()) >= 1.0 - 1e-9;
    if !frame_ok {
        return Err(GeometryError::InvalidArgument {
            name: "own.frame",
            problem: "must be finite, its x axis along the velocity",
        });
    }
    let mut cones = Cones::default();
    cones.fill(own, intruders)?;
    if !cones.blocks(own.v_n) {
        return Ok(Avoidance {
            velocity_n: own.v_n,
            delta_rad: cfg.planes_rad.first().copied().unwrap_or(0.0),
            alpha_rad: 0.0,
            outcome: AvoidOutcome::Clear,
        });
    }
    let speed = own.v_n.length();
    let refined: &[f64] = if cfg.refine { &REFINED_PLANES_RAD } else { &[] };
    let found = [
        (cfg.planes_rad, PlaneSource::Configured),
        (refined, PlaneSource::Refined),
    ]
    .into_iter()
    .find_map(|(planes, source)| {
        best_free(&cones, own, planes, cfg.alpha_max_rad).map(|(d, a)| (d, a, source))
    });
    let (delta, alpha, outcome) = match found {
        Some((d, a, source)) => (d, a, AvoidOutcome::Free { source }),
        None => {
            let planes = if cfg.planes_rad.is_empty() {
                &PAPER_PLANES_RAD[..]
            } else {
                cfg.planes_rad
            };
            let (d, a, t) = least_bad(&cones, own, planes, cfg.alpha_max_rad);
            (
                d,
                a,
                AvoidOutcome::LeastBad {
                    time_to_conflict_s: t,
                },
            )
        }
    };
    Ok(Avoidance {
        velocity_n: AvoidancePlane::new(&own.frame, delta).velocity(alpha, speed),
        delta_rad: delta,
        alpha_rad: alpha,
        outcome,
    })
}
