//! Plane selection (Algorithm 1, lines 7–15).
//!
//! Over the configured plane set, keep the planes whose section is an
//! ellipse (eq. 19, `feasibleSection(δ)`) and take the velocity with the
//! smallest |α|. Algorithm 1 leaves the empty case open ("AG needs to be
//! extended"). quatvo extends it in two steps:
//! 1. **Refined:** the same rule over a finer set, every 15° of δ in
//!    (−90°, 90°] (δ and δ + 180° are the same plane);
//! 2. **Least bad:** if still no plane is feasible, ignore eq. 19: over all
//!    planes evaluated, the smallest |α| among real boundary crossings
//!    (Fig. 5a/b); failing that (all Fig. 5c), the plane whose ±α_max
//!    velocity is angularly closest to leaving the cone.

use crate::cone::VoCone;
use crate::error::{GeometryError, check_vec};
use crate::plane::{AvoidancePlane, PAPER_PLANES_RAD, REFINED_PLANES_RAD, SFrame};
use crate::section::classify;
use crate::velocity::{
    AvoidanceCase, Candidates, PlaneSolution, check_alpha_max, solve_inside, solve_plane,
};
use glam::DVec3;

/// Where the chosen plane came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum PlaneSource {
    /// A feasible plane of the configured set (Algorithm 1 as printed).
    Configured,
    /// A feasible plane of the refined set (no configured plane was feasible).
    Refined,
    /// No plane was feasible: the least-bad plane (see the module docs).
    LeastBad,
}

/// The outcome of plane selection.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Selection {
    /// The chosen plane's solution (`case == Clear` when v_UAV is outside
    /// the VO; then α = 0 and the velocity is v_UAV).
    pub solution: PlaneSolution,
    /// Where the plane came from.
    pub source: PlaneSource,
    /// How many configured planes were feasible (eq. 19).
    pub feasible_configured: u32,
}

/// The better of two feasible solutions: the smaller |α|, the earlier on a tie.
fn better_feasible(best: Option<PlaneSolution>, s: PlaneSolution) -> Option<PlaneSolution> {
    match best {
        Some(b) if b.alpha_rad.abs() <= s.alpha_rad.abs() => Some(b),
        _ => Some(s),
    }
}

/// Algorithm 1, lines 7–15, for one cone: the avoidance velocity over the
/// planes `planes_rad` (δ values, rad; an empty list means the paper's set)
/// of the s-frame `frame`, for the UAV velocity `v_uav_n` (n-frame, m/s, along
/// `frame.x`) and the turn limit `alpha_max_rad` ∈ (0, π).
pub fn select_avoidance(
    cone: &VoCone,
    frame: &SFrame,
    v_uav_n: DVec3,
    planes_rad: &[f64],
    alpha_max_rad: f64,
) -> Result<Selection, GeometryError> {
    check_vec("v_uav_n", v_uav_n)?;
    check_alpha_max(alpha_max_rad)?;
    if v_uav_n == DVec3::ZERO {
        return Err(GeometryError::ZeroSpeed);
    }
    if planes_rad.iter().any(|d| !d.is_finite()) {
        return Err(GeometryError::InvalidArgument {
            name: "planes_rad",
            problem: "must be finite",
        });
    }
    let planes = if planes_rad.is_empty() {
        &PAPER_PLANES_RAD[..]
    } else {
        planes_rad
    };
    let plane = |delta: f64| AvoidancePlane::new(frame, delta);
    let candidates = Candidates::new(v_uav_n, alpha_max_rad);
    let solve = |delta: f64| solve_plane(cone, &plane(delta), v_uav_n, alpha_max_rad);

    if !cone.contains(v_uav_n) {
        let solution = solve(planes[0])?;
        return Ok(Selection {
            solution,
            source: PlaneSource::Configured,
            feasible_configured: 0,
        });
    }
    // Only planes with an elliptic section can be chosen, so the others are
    // classified but not solved (they matter only for the least-bad case).
    let best_feasible =
        |set: &[f64], count: &mut u32| -> Result<Option<PlaneSolution>, GeometryError> {
            let mut best = None;
            for &delta in set {
                let pl = plane(delta);
                let section = classify(cone, &pl);
                if section.feasible() {
                    *count += 1;
                    best = better_feasible(best, solve_inside(cone, &pl, section, &candidates));
                }
            }
            Ok(best)
        };
    let mut feasible_configured = 0;
    if let Some(solution) = best_feasible(planes, &mut feasible_configured)? {
        return Ok(Selection {
            solution,
            source: PlaneSource::Configured,
            feasible_configured,
        });
    }
    if let Some(solution) = best_feasible(&REFINED_PLANES_RAD, &mut 0)? {
        return Ok(Selection {
            solution,
            source: PlaneSource::Refined,
            feasible_configured,
        });
    }
    // Least bad, over every plane: the smallest |α| among real boundary
    // crossings, else the ±α_max velocity closest to leaving the cone.
    let mut crossing: Option<PlaneSolution> = None;
    let mut exit: Option<(f64, PlaneSolution)> = None;
    let mut first = None;
    for &delta in planes.iter().chain(&REFINED_PLANES_RAD) {
        let s = solve(delta)?;
        first.get_or_insert(s);
        if s.case == AvoidanceCase::NoIntersection {
            let m = cone.angular_margin(s.velocity_n);
            if exit.is_none_or(|(best, _)| m > best) {
                exit = Some((m, s));
            }
        } else if crossing.is_none_or(|b| s.alpha_rad.abs() < b.alpha_rad.abs()) {
            crossing = Some(s);
        }
    }
    let Some(solution) = crossing.or(exit.map(|(_, s)| s)).or(first) else {
        unreachable!("the plane list is never empty")
    };
    Ok(Selection {
        solution,
        source: PlaneSource::LeastBad,
        feasible_configured,
    })
}
