//! The decision when some intruder keeps a [`ProtectedCylinder`]
//! (`Intruder::volume`): per plane, the union of every intruder's blocked
//! arcs, the sphere's ([`blocked_arcs`]) and the volume's
//! ([`VolumeVo::blocked_arcs`]), and in each half-plane the first α past
//! the arc that holds α = 0, stepped until no VO holds it. The choice is
//! the paper's rule over the half-planes, as in [`crate::search`]: the
//! smallest |α|, ties within [`TIE_RAD`] to the earliest plane, and in it
//! +α. Slower than the lazy walk of spheres alone, but with the same
//! answer's meaning; used only when a volume is given.
//!
//! Conventions: n-frame, m/s, rad. No allocation.

use crate::arcs::ArcSet;
use crate::cones::{Cones, TIE_RAD};
use crate::plane::{AvoidancePlane, SFrame};
use crate::velocity::{blocked_arcs, step_outside};
use crate::volume::VolumeVo;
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

    /// The union of every VO's blocked arcs in `plane`.
    fn arcs(&self, plane: &AvoidancePlane, speed: f64, alpha_max: f64) -> ArcSet {
        let mut arcs = ArcSet::new();
        for c in self.cones.iter() {
            arcs.union_with(&blocked_arcs(c, plane, speed, alpha_max));
        }
        for vo in self.volumes {
            arcs.union_with(&vo.blocked_arcs(plane, speed, alpha_max));
        }
        arcs
    }
}

/// The smallest free |α| over `planes` for the s-frame `frame` at
/// `speed`: `(δ, α, velocity)`, or `None` when no half-plane has a free α
/// within ±α_max.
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
        let arcs = obstacles.arcs(&plane, speed, alpha_max);
        for dir in [1.0, -1.0] {
            let Some(alpha) = first_free(obstacles, &arcs, &plane, speed, dir, alpha_max) else {
                continue;
            };
            if best.is_none_or(|(_, b, _)| alpha.abs() < b.abs() - TIE_RAD) {
                best = Some((delta, alpha, plane.velocity(alpha, speed)));
            }
        }
    }
    best
}

/// The first α from 0 in direction `dir` (±1) that no VO holds: the end
/// of the arc of `arcs` that holds α = 0, stepped outside
/// ([`step_outside`]) until [`Obstacles::blocks`] agrees (a root's
/// rounding, or an arc a root left out). `None` past α_max.
fn first_free(
    obstacles: &Obstacles<'_>,
    arcs: &ArcSet,
    plane: &AvoidancePlane,
    speed: f64,
    dir: f64,
    alpha_max: f64,
) -> Option<f64> {
    let inside = |a: f64| obstacles.blocks(plane.velocity(a, speed));
    let end = arcs
        .containing(0.0)
        .map_or(0.0, |(lo, hi)| if dir > 0.0 { hi } else { lo });
    if end.abs() >= alpha_max {
        return None;
    }
    step_outside(end, dir, alpha_max, inside)
}
