//! The decision when some intruder keeps a [`ProtectedCylinder`]
//! (`Intruder::volume`): in each half-plane a walk from α = 0 past every
//! blocked piece that holds α, a sphere's arc (by [`crate::search`]'s fast
//! exit, or its quartic's roots isolated in full where that fails), a
//! volume's piece ([`VolumeVo::exit`]) or a floor's
//! ([`crate::floor::FloorVo::exit`]), until none holds it. The choice is
//! the paper's rule over the half-planes, as in [`crate::search`]: the
//! smallest |α|, ties within [`TIE_RAD`] to the earliest plane, and in it
//! +α. The search is also that module's: half-planes in the order of
//! first-order estimates, and each after the first either shown beaten
//! (held out past the best |α| so far: a sphere's Bernstein bound, or
//! [`crate::cover`]'s pieces, each held by a sphere or by a cylinder's
//! convex VO) or walked only as far as the best |α| so far (plus
//! 1.5·[`TIE_RAD`]). Used only when a volume or a floor is given.
//!
//! Conventions: n-frame, m/s, rad. No allocation.

use crate::cone::VoCone;
use crate::cones::{Cones, MAX_INTRUDERS, TIE_RAD, margin_gradient};
use crate::cover::{Cover, sphere_leads};
use crate::floor::FloorVo;
use crate::plane::{AvoidancePlane, SFrame};
use crate::search::{MAX_PLANES, beaten, fast_exit, order_of, side};
use crate::velocity::{
    blocked_arcs, blocks, boundary_quartic, direction_t, exit_from, root_toward, step_outside,
};
use crate::volume::{MAX_POLYS, VolumeVo};
use arrayvec::ArrayVec;
use glam::DVec3;

/// The intruders' volume VOs, the spheres' cones, and a floor's.
pub(crate) struct Obstacles<'a> {
    /// Every intruder's sphere cone.
    pub(crate) cones: &'a Cones,
    /// The volumes of the intruders that keep one.
    pub(crate) volumes: &'a [VolumeVo],
    /// The floor's half-space, when the decision keeps one.
    pub(crate) floor: Option<FloorVo>,
}

impl Obstacles<'_> {
    /// Whether some VO holds `v` (the spheres with [`Cones::blocks`]'s
    /// tolerance).
    pub(crate) fn blocks(&self, v: DVec3) -> bool {
        self.cones.blocks(v)
            || self
                .volumes
                .iter()
                .any(|vo| vo.first_violation_s(v).is_some())
            || self.floor.is_some_and(|f| f.blocks(v))
    }

    /// Time to the first conflict at `v`, s (∞ if none).
    pub(crate) fn time_to_conflict(&self, v: DVec3) -> f64 {
        self.volumes
            .iter()
            .filter_map(|vo| vo.first_violation_s(v))
            .chain(self.floor.and_then(|f| f.time_to_conflict(v)))
            .fold(self.cones.time_to_conflict(v), f64::min)
    }
}

/// The smallest free |α| over `planes` (at most [`MAX_PLANES`]) for the
/// s-frame `frame` at `speed`: `(δ, α, velocity)`, or `None` when no
/// half-plane has a free α within ±α_max. As in [`crate::search`], the
/// half-planes are taken in the order of their first-order estimates
/// ([`union_order`]), and each after the first is either shown beaten
/// (the VOs hold it out past the best |α| so far: [`shown_beaten`]) or
/// walked, only as far as the best |α| so far plus 1.5·[`TIE_RAD`]: a
/// value past that cannot come within [`TIE_RAD`] of the smallest, so
/// the rule never needs it.
pub(crate) fn best_free_union(
    obstacles: &Obstacles<'_>,
    frame: &SFrame,
    speed: f64,
    planes: &[f64],
    alpha_max: f64,
) -> Option<(f64, f64, DVec3)> {
    let mut built: ArrayVec<AvoidancePlane, MAX_PLANES> = ArrayVec::new();
    for &d in planes.iter().take(MAX_PLANES) {
        built.push(AvoidancePlane::new(frame, d));
    }
    let order = union_order(obstacles, frame, &built, speed);
    let (mut shown, mut walked) = ([false; 2 * MAX_PLANES], [false; 2 * MAX_PLANES]);
    let mut visited = [false; MAX_PLANES];
    let mut best = f64::INFINITY;
    // The walk's limit, best + 1.5·TIE_RAD, and its tan(α/2).
    let mut limit = (alpha_max, (0.5 * alpha_max).tan());
    let mut found: ArrayVec<(usize, f64), { 2 * MAX_PLANES }> = ArrayVec::new();
    for &i in &order[..2 * built.len()] {
        let (i, k) = (i as usize, i as usize / 2);
        if best.is_finite() && !visited[k] {
            // Both sides at once: a bound shown now holds for any later,
            // smaller best.
            visited[k] = true;
            let open = [!walked[2 * k], !walked[2 * k + 1]];
            let b = shown_beaten(obstacles, &built[k], speed, limit.1, open);
            (shown[2 * k], shown[2 * k + 1]) = (b[0], b[1]);
        }
        if shown[i] {
            continue;
        }
        walked[i] = true;
        if let Some(alpha) = first_free(obstacles, &built[k], speed, side(i), limit) {
            if alpha.abs() < best {
                best = alpha.abs();
                let a = alpha_max.min(best + 1.5 * TIE_RAD);
                limit = (a, (0.5 * a).tan());
            }
            found.push((i, alpha));
        }
    }
    // The earliest half-plane within TIE_RAD of the smallest |α|.
    found
        .iter()
        .filter(|(_, a)| a.abs() < best + TIE_RAD)
        .min_by_key(|(i, _)| *i)
        .map(|&(i, a)| (planes[i / 2], a, built[i / 2].velocity(a, speed)))
}

/// For the two half-planes of `plane` (α > 0, α < 0) that are `open`:
/// whether each is shown held by the VOs from α = 0 out to t = ±`t_end`,
/// by a sphere that blocks α = 0 ([`beaten`]), else piece by piece
/// ([`Cover`]).
fn shown_beaten(
    obstacles: &Obstacles<'_>,
    plane: &AvoidancePlane,
    speed: f64,
    t_end: f64,
    open: [bool; 2],
) -> [bool; 2] {
    let mut b = beaten(obstacles.cones, plane, t_end, open);
    if b != open {
        let mut leads = ArrayVec::new();
        sphere_leads(obstacles.cones, plane, &mut leads);
        let cover = Cover::new(&leads, (obstacles.volumes, obstacles.floor), plane, speed);
        for ((s, o), t) in b.iter_mut().zip(open).zip([t_end, -t_end]) {
            *s = *s || (o && cover.holds(0.0, t));
        }
    }
    b
}

/// The half-planes of `planes` (`2k`: plane k's α > 0, `2k + 1`: its
/// α < 0) in the order of first-order estimates of their values, which
/// only order the search: the spheres' ([`Cones::estimates`]) and, for
/// each volume whose bounding sphere's cone blocks α = 0, that cone's
/// margin over its rate of decrease along the plane. Ties to the lower
/// index; only the first `2·planes.len()` entries are meaningful.
fn union_order(
    obstacles: &Obstacles<'_>,
    frame: &SFrame,
    planes: &[AvoidancePlane],
    speed: f64,
) -> [u8; 2 * MAX_PLANES] {
    let v0 = frame.x * speed;
    // Each such cone's margin and its gradient at α = 0 (n-frame).
    let mut bounding: ArrayVec<(f64, DVec3), MAX_INTRUDERS> = ArrayVec::new();
    for vo in obstacles.volumes {
        let r = vo.volume.bounding_radius_m();
        if let Ok(c) = VoCone::new(DVec3::ZERO, vo.relative_position_m, vo.apex_m_s, r) {
            if blocks(&c, v0) {
                bounding.push((c.margin(v0), margin_gradient(&c, v0) * speed));
            }
        }
    }
    let mut est: ArrayVec<f64, { 2 * MAX_PLANES }> = ArrayVec::new();
    for plane in planes {
        let (mut up, mut down) = obstacles.cones.estimates(plane, speed);
        for &(m, g) in &bounding {
            let rate = -g.dot(plane.y);
            let e = |rate: f64| if rate > 0.0 { m / rate } else { f64::INFINITY };
            (up, down) = (up.max(e(rate)), down.max(e(-rate)));
        }
        est.push(up);
        est.push(down);
    }
    order_of(&est)
}

/// The first α from 0 in direction `dir` (±1) that no VO holds, below
/// |α| = `limit` (given with its tan(α/2)): a walk in t = tan(α/2) from 0, past the blocked piece of
/// each VO that holds t (a sphere's by its quartic's nearest root, a
/// volume's by [`VolumeVo::exit`]), until none holds it; then stepped
/// outside ([`step_outside`]) until [`Obstacles::blocks`] agrees (a
/// root's rounding). Every point passed is held by the VO that moved past
/// it, so no free point is skipped. `None` when that point is not below
/// `limit`.
fn first_free(
    obstacles: &Obstacles<'_>,
    plane: &AvoidancePlane,
    speed: f64,
    dir: f64,
    (limit, t_max): (f64, f64),
) -> Option<f64> {
    let mut t = 0.0;
    // The obstacle that moved t last: known to be left at t.
    let mut left = usize::MAX;
    let cones = obstacles.cones.len();
    let floor = cones + obstacles.volumes.len();
    // Every pass moves t past at least one piece; bounded for safety.
    for _ in 0..4 * (floor + 1 + obstacles.volumes.len() * 6 * MAX_POLYS) + 8 {
        let mut moved = false;
        for (i, c) in obstacles.cones.iter().enumerate() {
            let v = direction_t(plane, t).0 * speed;
            let blocked = if t == 0.0 {
                obstacles.cones.at_zero(i)
            } else {
                i != left && blocks(c, v)
            };
            if blocked {
                let lead = if t == 0.0 {
                    obstacles.cones.lead_of(i)
                } else {
                    None
                };
                let end = match fast_exit(c, lead, plane, speed, t, dir, t_max) {
                    Some(e) => e,
                    None => sphere_exit(c, plane, speed, t, dir, t_max)?,
                };
                (t, left, moved) = (end, i, true);
            }
        }
        for (k, vo) in obstacles.volumes.iter().enumerate() {
            let v = direction_t(plane, t).0 * speed;
            if cones + k != left && vo.first_violation_s(v).is_some() {
                let end = vo.exit(plane, speed, t, dir, t_max)?;
                if end != t {
                    (t, left, moved) = (end, cones + k, true);
                }
            }
        }
        if let Some(f) = obstacles.floor {
            let v = direction_t(plane, t).0 * speed;
            if floor != left && f.blocks(v) {
                let end = f.exit(plane, speed, t, dir, t_max)?;
                (t, left, moved) = (end, floor, true);
            }
        }
        if !moved {
            break;
        }
    }
    step_outside(2.0 * t.atan(), dir, limit, |a| {
        obstacles.blocks(plane.velocity(a, speed))
    })
}

/// The end of the blocked arc of sphere cone `c` that holds t, walking in
/// direction `dir`: its quartic's nearest root, polished and stepped
/// outside; from its blocked arcs where the quartic vanishes. `None` when
/// not left within |t| < `t_max`.
fn sphere_exit(
    c: &VoCone,
    plane: &AvoidancePlane,
    speed: f64,
    t: f64,
    dir: f64,
    t_max: f64,
) -> Option<f64> {
    if let Some(p) = boundary_quartic(c, plane, speed) {
        return exit_from(
            c,
            plane,
            speed,
            root_toward(&p, t, dir, t_max),
            t,
            dir,
            t_max,
        );
    }
    let limit = 2.0 * t_max.atan();
    let (lo, hi) = blocked_arcs(c, plane, speed, limit).containing(2.0 * t.atan())?;
    let end = if dir > 0.0 { hi } else { lo };
    (end.abs() < limit).then(|| (0.5 * end).tan())
}
