//! One avoidance decision against every intruder ([`avoid`]): per plane,
//! the blocked α set is the union of every intruder's blocked arcs; the
//! choice is the smallest |α| that is free in any plane (the paper's rule,
//! over the union). When no plane has a free α within ±α_max, the least-bad
//! choice is the candidate with the largest time to the first conflict.
//! A [`Floor`] in the settings is one more VO, a half-space of descents.
//!
//! Conventions: n-frame (NED), m and m/s, angles in rad. No allocation:
//! up to [`MAX_INTRUDERS`] intruders, beyond that a typed error. The result
//! does not depend on the order of the intruders.

use crate::cones::MAX_INTRUDERS;
use crate::cones::{Cones, Intruder, Ownship};
use crate::error::{GeometryError, check_vec};
use crate::floor::Floor;
use crate::plane::{AvoidancePlane, PAPER_PLANES_RAD, REFINED_PLANES_RAD};
use crate::search::{MAX_PLANES, best_free};
use crate::select::PlaneSource;
use crate::union::{Obstacles, best_free_union};
use crate::velocity::check_alpha_max;
use crate::volume::VolumeVo;
use arrayvec::ArrayVec;
use glam::DVec3;

/// Step of the least-bad sweep over α, rad (0.01°).
pub const LEAST_BAD_STEP_RAD: f64 = 0.01 * core::f64::consts::PI / 180.0;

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
    /// A floor no candidate may reach within its horizon (`None`: none).
    pub floor: Option<Floor>,
}

impl Default for AvoidConfig<'static> {
    /// The paper's planes, α_max = 90° (Table 1), refinement on, no floor.
    fn default() -> Self {
        Self {
            planes_rad: &PAPER_PLANES_RAD,
            alpha_max_rad: core::f64::consts::FRAC_PI_2,
            refine: true,
            floor: None,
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

/// The candidate with the largest time to the first conflict, swept at
/// [`LEAST_BAD_STEP_RAD`] over `planes` (ties to smaller |α|, then the
/// earlier plane): `(δ, α, time)`. `rank` gives each velocity whether it
/// keeps the floor and its time to the first conflict; a candidate that
/// keeps the floor beats every one that does not (D58: the floor is
/// hard, as TCAS inhibits a descent near the ground whatever it costs).
fn least_bad(
    rank: impl Fn(DVec3) -> (bool, f64),
    own: &Ownship,
    planes: &[f64],
    alpha_max: f64,
) -> (f64, f64, f64) {
    let speed = own.v_n.length();
    let steps = (alpha_max / LEAST_BAD_STEP_RAD).floor() as i64;
    let (keeps, t) = rank(own.v_n);
    let mut best = (0.0, 0.0, t, keeps);
    for &d in planes {
        let plane = AvoidancePlane::new(&own.frame, d);
        for k in 0..=steps + 1 {
            let mag = (k as f64 * LEAST_BAD_STEP_RAD).min(alpha_max);
            for a in [mag, -mag] {
                let (keeps, t) = rank(plane.velocity(a, speed));
                if (keeps, t) > (best.3, best.2) {
                    best = (d, a, t, keeps);
                }
            }
        }
    }
    (best.0, best.1, best.2)
}

/// Checks the decision's inputs (see [`avoid`]'s errors).
fn check_inputs(own: &Ownship, cfg: &AvoidConfig<'_>) -> Result<(), GeometryError> {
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
    const _: () = assert!(MAX_PLANES == 32, "the message below says 32");
    if let Some(f) = &cfg.floor {
        f.validate()?;
    }
    if cfg.planes_rad.len() > MAX_PLANES {
        return Err(GeometryError::InvalidArgument {
            name: "planes_rad",
            problem: "at most 32 planes",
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
    Ok(())
}

/// Fills the (empty) `out` with the volume VOs of the intruders that keep
/// a [`crate::ProtectedCylinder`], in place (a few kilobytes, not moved);
/// [`GeometryError::InConflict`] when the UAV is inside one now.
fn volume_vos(
    own: &Ownship,
    intruders: &[Intruder],
    out: &mut ArrayVec<VolumeVo, MAX_INTRUDERS>,
) -> Result<(), GeometryError> {
    for i in intruders.iter().take(MAX_INTRUDERS) {
        if let Some(vol) = i.volume {
            let vo = VolumeVo::new(own.p_n, i.p_n, i.v_n, vol)?;
            if vo.inside_now() {
                return Err(GeometryError::InConflict {
                    distance_m: vo.relative_position_m.length(),
                    radius_m: vol.radius_m,
                });
            }
            out.push(vo);
        }
    }
    Ok(())
}

/// One avoidance decision for `own` against every intruder (eqs. 22–23 over
/// the union of the VOs, Algorithm 1's plane rule).
///
/// Errors: non-finite or out-of-domain input, α_max outside (0, π), zero
/// speed, more than [`MAX_INTRUDERS`](crate::MAX_INTRUDERS) intruders, and
/// [`GeometryError::InConflict`] when the UAV is already inside an
/// intruder's protected sphere or cylinder.
pub fn avoid(
    own: &Ownship,
    intruders: &[Intruder],
    cfg: &AvoidConfig<'_>,
) -> Result<Avoidance, GeometryError> {
    decide(
        own,
        intruders,
        cfg,
        |a| a,
        |obstacles| {
            let planes = if cfg.planes_rad.is_empty() {
                &PAPER_PLANES_RAD[..]
            } else {
                cfg.planes_rad
            };
            let rank = |v| {
                let keeps = obstacles.floor.is_none_or(|f| !f.blocks(v));
                (keeps, obstacles.time_to_conflict(v))
            };
            let (delta, alpha, t) = least_bad(rank, own, planes, cfg.alpha_max_rad);
            Avoidance {
                velocity_n: AvoidancePlane::new(&own.frame, delta)
                    .velocity(alpha, own.v_n.length()),
                delta_rad: delta,
                alpha_rad: alpha,
                outcome: AvoidOutcome::LeastBad {
                    time_to_conflict_s: t,
                },
            }
        },
    )
}

/// [`avoid`], but `None` where it would fall back to the least-bad sweep:
/// for a caller with a smaller volume to try next (well clear, then NMAC).
pub fn avoid_if_free(
    own: &Ownship,
    intruders: &[Intruder],
    cfg: &AvoidConfig<'_>,
) -> Result<Option<Avoidance>, GeometryError> {
    decide(own, intruders, cfg, Some, |_| None)
}

/// The decision up to the least-bad sweep: a clear or free choice goes
/// through `found`, and when no plane has a free α, `blocked` answers.
fn decide<T>(
    own: &Ownship,
    intruders: &[Intruder],
    cfg: &AvoidConfig<'_>,
    found: impl Fn(Avoidance) -> T,
    blocked: impl FnOnce(&Obstacles<'_>) -> T,
) -> Result<T, GeometryError> {
    check_inputs(own, cfg)?;
    let mut cones = Cones::default();
    cones.fill(own, intruders)?;
    let mut volumes = ArrayVec::new();
    volume_vos(own, intruders, &mut volumes)?;
    let obstacles = Obstacles {
        cones: &cones,
        volumes: &volumes,
        floor: cfg.floor.map(|f| f.vo(own.p_n.z)),
    };
    let speed = own.v_n.length();
    // Spheres alone: [`crate::search`]'s decision.
    let spheres_only = volumes.is_empty() && obstacles.floor.is_none();
    // Clear when no VO blocks x̂_s·speed (v_UAV to the last digit).
    let clear = if spheres_only {
        cones.leads().is_empty()
    } else {
        !obstacles.blocks(own.frame.x * speed)
    };
    if clear {
        return Ok(found(Avoidance {
            velocity_n: own.v_n,
            delta_rad: cfg.planes_rad.first().copied().unwrap_or(0.0),
            alpha_rad: 0.0,
            outcome: AvoidOutcome::Clear,
        }));
    }
    let refined: &[f64] = if cfg.refine { &REFINED_PLANES_RAD } else { &[] };
    let free = [
        (cfg.planes_rad, PlaneSource::Configured),
        (refined, PlaneSource::Refined),
    ]
    .into_iter()
    .find_map(|(planes, source)| {
        let free = if spheres_only {
            best_free(&cones, &own.frame, speed, planes, cfg.alpha_max_rad)
        } else {
            best_free_union(&obstacles, &own.frame, speed, planes, cfg.alpha_max_rad)
        };
        free.map(|(d, a, v)| (d, a, v, source))
    });
    if let Some((delta, alpha, velocity_n, source)) = free {
        return Ok(found(Avoidance {
            velocity_n,
            delta_rad: delta,
            alpha_rad: alpha,
            outcome: AvoidOutcome::Free { source },
        }));
    }
    Ok(blocked(&obstacles))
}
