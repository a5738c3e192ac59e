//! The decision when some intruder keeps a [`ProtectedCylinder`]
//! (`Intruder::volume`): in each half-plane a walk from α = 0 past every
//! blocked piece that holds α, a sphere's arc (as [`crate::search`] walks
//! spheres alone) or a volume's piece ([`VolumeVo::exit`]), until none
//! holds it. The choice is the paper's
//! rule over the half-planes, as in [`crate::search`]: the smallest |α|,
//! ties within [`TIE_RAD`] to the earliest plane, and in it +α. Each
//! half-plane after the first is walked only as far as the best |α| so
//! far. Used only when a volume is given.
//!
//! Conventions: n-frame, m/s, rad. No allocation.

use crate::cone::VoCone;
use crate::cones::{Cones, TIE_RAD};
use crate::plane::{AvoidancePlane, SFrame};
use crate::velocity::{
    blocked_arcs, blocks, boundary_quartic, direction_t, exit_from, root_toward, step_outside,
};
use crate::volume::{MAX_POLYS, VolumeVo};
use glam::DVec3;

/// The intruders' volume VOs, and the spheres' cones.
pub(crate) struct Obstacles<'a> {
    /// Every intruder's sphere cone.
    pub(crate) cones: &'a Cones,
    /// The volumes of the intruders that keep one.
    pub(crate) volumes: &'a [VolumeVo],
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
    }

    /// Time to the first conflict at `v`, s (∞ if none).
    pub(crate) fn time_to_conflict(&self, v: DVec3) -> f64 {
        self.volumes
            .iter()
            .filter_map(|vo| vo.first_violation_s(v))
            .fold(self.cones.time_to_conflict(v), f64::min)
    }
}

/// The smallest free |α| over `planes` for the s-frame `frame` at
/// `speed`: `(δ, α, velocity)`, or `None` when no half-plane has a free α
/// within ±α_max. Each half-plane after the first is searched only below
/// the best |α| so far (less [`TIE_RAD`]), which is all the rule can use.
pub(crate) fn best_free_union(
    obstacles: &Obstacles<'_>,
    frame: &SFrame,
    speed: f64,
    planes: &[f64],
    alpha_max: f64,
) -> Option<(f64, f64, DVec3)> {
    let mut best: Option<(f64, f64, DVec3)> = None;
    for &delta in planes {
        let plane = AvoidancePlane::new(frame, delta);
        for dir in [1.0, -1.0] {
            let limit = best.map_or(alpha_max, |(_, b, _)| alpha_max.min(b.abs() - TIE_RAD));
            if !(limit > 0.0) {
                continue;
            }
            let Some(alpha) = first_free(obstacles, &plane, speed, dir, limit) else {
                continue;
            };
            if best.is_none_or(|(_, b, _)| alpha.abs() < b.abs() - TIE_RAD) {
                best = Some((delta, alpha, plane.velocity(alpha, speed)));
            }
        }
    }
    best
}

/// The first α from 0 in direction `dir` (±1) that no VO holds, below
/// |α| = `limit`: a walk in t = tan(α/2) from 0, past the blocked piece of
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
    limit: f64,
) -> Option<f64> {
    let t_max = (0.5 * limit).tan();
    let mut t = 0.0;
    // The obstacle that moved t last: known to be left at t.
    let mut left = usize::MAX;
    let cones = obstacles.cones.len();
    // Every pass moves t past at least one piece; bounded for safety.
    for _ in 0..4 * (cones + obstacles.volumes.len() * 6 * MAX_POLYS) + 8 {
        let mut moved = false;
        for (i, c) in obstacles.cones.iter().enumerate() {
            let v = direction_t(plane, t).0 * speed;
            if i != left && blocks(c, v) {
                let end = sphere_exit(c, plane, speed, t, dir, t_max)?;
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
