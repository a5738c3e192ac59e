//! Avoidance velocity in one plane (eqs. 22–23, Fig. 5).
//!
//! Candidates are `v(α) = K(α) v_UAV`: the UAV's speed, rotated in the plane
//! by α, `|α| ≤ α_max` (eq. 22). Eq. 23 asks where the conic meets the speed
//! circle. The paper calls that a quadratic; in general it is a quartic in
//! `t = tan(α/2)`. Here the exact boundary function
//! `f(α) = (v(α) − O)·k̂ − cos η ‖v(α) − O‖` is squared into a degree-2
//! trigonometric polynomial, mapped to that quartic, and all its real roots in
//! `[−tan(α_max/2), tan(α_max/2)]` are isolated ([`crate::poly`]). The roots
//! split `[−α_max, α_max]` into pieces whose membership is then decided on
//! `f` itself (the squared form also holds on the cone's other nappe), giving
//! the blocked arcs of α. The admissible set is their complement.

use crate::arcs::ArcSet;
use crate::circles::ConeOnCircles;
use crate::cone::VoCone;
use crate::error::{GeometryError, check_vec};
use crate::plane::AvoidancePlane;
use crate::poly::{Monotone, nearest_roots, real_roots};
use crate::section::{ConicSection, classify};
use glam::DVec3;

/// Which situation of Fig. 5 a plane is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum AvoidanceCase {
    /// v_UAV is outside the VO: no avoidance needed, α = 0.
    Clear,
    /// Fig. 5a: the blocked arc around α = 0 has one end inside
    /// `[−α_max, α_max]`; that end is the avoidance velocity.
    OneIntersection,
    /// Fig. 5b: both ends are inside; the one with the smaller |α| is taken
    /// (ties go to +α).
    TwoIntersections,
    /// Fig. 5c: neither end is inside; α = ±α_max, on the side whose
    /// velocity is angularly closer to leaving the cone (ties go to +α).
    NoIntersection,
}

/// The avoidance velocity of one plane.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlaneSolution {
    /// The plane's rotation δ, rad.
    pub delta_rad: f64,
    /// The rotation α of eq. 22, rad, `|α| ≤ α_max`.
    pub alpha_rad: f64,
    /// The avoidance velocity `v_avo` (n-frame, m/s), of the UAV's speed.
    pub velocity_n: DVec3,
    /// The Fig. 5 case.
    pub case: AvoidanceCase,
    /// The conic section of this plane (eqs. 18–19).
    pub section: ConicSection,
}

impl PlaneSolution {
    /// No avoidance needed in `plane`: α = 0 and the velocity unchanged.
    fn clear(plane: &AvoidancePlane, section: ConicSection, v_uav_n: DVec3) -> Self {
        Self {
            delta_rad: plane.delta_rad,
            alpha_rad: 0.0,
            velocity_n: v_uav_n,
            case: AvoidanceCase::Clear,
            section,
        }
    }
}

pub(crate) fn check_alpha_max(alpha_max_rad: f64) -> Result<(), GeometryError> {
    if alpha_max_rad > 0.0 && alpha_max_rad < core::f64::consts::PI {
        Ok(())
    } else {
        Err(GeometryError::InvalidArgument {
            name: "alpha_max_rad",
            problem: "must lie strictly between 0 and pi",
        })
    }
}

/// The quartic in `t = tan(α/2)` whose real roots are where the candidate
/// circle meets the (double) cone: `(1 + t²)² ((w·k̂)² − cos²η ‖w‖²)`,
/// lowest coefficient first and scaled to a largest coefficient of 1.
/// `None` if it vanishes identically.
pub(crate) fn boundary_quartic(
    cone: &VoCone,
    plane: &AvoidancePlane,
    speed_m_s: f64,
) -> Option<[f64; 5]> {
    ConeOnCircles::new(cone, plane.x, speed_m_s).scaled_quartic(plane)
}

/// The unit candidate direction at `t = tan(α/2)`, without trigonometry:
/// `cos α = (1 − t²)/(1 + t²)`, `sin α = 2t/(1 + t²)`; and its derivative
/// with respect to t.
#[inline]
pub(crate) fn direction_t(plane: &AvoidancePlane, t: f64) -> (DVec3, DVec3) {
    let inv = 1.0 / (1.0 + t * t);
    let (c, s) = ((1.0 - t * t) * inv, 2.0 * t * inv);
    let dalpha_dt = 2.0 * inv;
    (
        plane.x * c + plane.y * s,
        (plane.y * c - plane.x * s) * dalpha_dt,
    )
}

/// A quartic root `t`, refined by one guarded Newton step on the exact
/// boundary function `f` (the squared form loses about half the digits at a
/// crossing), all in t so no trigonometry is needed.
fn polish_t(cone: &VoCone, plane: &AvoidancePlane, speed: f64, t: f64) -> f64 {
    let (u, du) = direction_t(plane, t);
    let w = u * speed - cone.apex_m_s;
    let dw = du * speed;
    // The sine form of the margin (`VoCone::margin`), which keeps its
    // digits for a thin cone.
    let (a, sn, cs) = (cone.axis, cone.sin_half_angle, cone.cos_half_angle);
    let along = w.dot(a);
    let wp = w - a * along;
    let across = wp.length();
    if !(across > 0.0) {
        return t;
    }
    let d_along = dw.dot(a);
    let d_across = wp.dot(dw - a * d_along) / across;
    let f = along * sn - across * cs;
    let df = d_along * sn - d_across * cs;
    let step = if df != 0.0 { f / df } else { 0.0 };
    if step.abs() < 1e-4 * (1.0 + t.abs()) {
        t - step
    } else {
        t
    }
}

/// The first point outside from `x`, walking in direction `dir` (±1): `x`
/// itself if `inside(x)` is false; else steps of 10⁻¹²·(1 + |x|) doubling
/// until outside, then bisection back only as far as the first step's
/// width, keeping the outside end (a point a hair inside, the common case
/// by rounding, costs one extra evaluation). `None` when no outside point
/// is found with |x| < `limit`.
pub(crate) fn step_outside(
    x: f64,
    dir: f64,
    limit: f64,
    inside: impl Fn(f64) -> bool,
) -> Option<f64> {
    if !inside(x) {
        return Some(x);
    }
    let width = 1e-12 * (1.0 + x.abs());
    let (mut a, mut h) = (x, width);
    let mut b = loop {
        let c = x + dir * h;
        if c.abs() >= limit {
            return None;
        }
        if !inside(c) {
            break c;
        }
        a = c;
        h *= 2.0;
    };
    for _ in 0..64 {
        let m = 0.5 * (a + b);
        if (b - a).abs() <= width || m == a || m == b {
            break;
        }
        if inside(m) {
            a = m;
        } else {
            b = m;
        }
    }
    Some(b)
}

/// Guarantees that a polished root `t` is outside the VO to 10⁻¹² of the
/// cone's angular size, by [`VoCone::margin`]'s sine form (a tolerance of
/// 10⁻¹² of the velocities' scale on the cosine form let `cargo xtask fuzz`
/// find an answer 4·10⁻¹³ rad inside a cone of 4.6·10⁻⁴ rad whose relative
/// speed was 0.12 m/s): the quartic loses the digits that matter
/// when the relative speed is tiny
/// against the UAV's speed, so a root may still lie inside; it is then
/// stepped away from α = 0 (`dir` = ±1) with [`step_outside`]. `None` when
/// the cone is not left before `t_max`.
fn leave_cone(
    cone: &VoCone,
    plane: &AvoidancePlane,
    speed: f64,
    t: f64,
    dir: f64,
    t_max: f64,
) -> Option<f64> {
    step_outside(t, dir, t_max, |t| {
        blocks(cone, direction_t(plane, t).0 * speed)
    })
}

/// Whether `cone` holds `v` beyond the boundary's tolerance: inside by less
/// than 10⁻¹² of the cone's angular size counts as on the boundary (a miss
/// distance within 10⁻¹²·r_ps of tangency), that is, outside.
///
/// A cheaper test without square roots decides first when it can: with
/// `along = w·k̂`, `D = along² sin²η − (‖w‖² − along²) cos²η` is the
/// margin times `along sin η + across cos η ≤ ‖w‖`, so `D` beyond
/// `±(10⁻⁶ (along² sin²η + across² cos²η) + 10⁻¹¹ ‖w‖²)` settles the sign
/// of the margin, and its size against the tolerance, far past any
/// rounding of either form (about 10 ε ‖w‖²); `along ≤ 0` is outside. In
/// between, the exact form decides.
#[inline]
pub(crate) fn blocks(cone: &VoCone, v: DVec3) -> bool {
    let w = v - cone.apex_m_s;
    let along = w.dot(cone.axis);
    if !(along > 0.0) {
        return false;
    }
    let w2 = w.length_squared();
    let (s, c) = (cone.sin_half_angle, cone.cos_half_angle);
    let lhs = along * along * s * s;
    let rhs = (w2 - along * along).max(0.0) * c * c;
    let band = 1e-6 * (lhs + rhs) + 1e-11 * w2;
    if lhs - rhs > band {
        return true;
    }
    if rhs - lhs > band {
        return false;
    }
    cone.margin(v) > 1e-12 * s * w2.sqrt()
}

/// The root of a cone's boundary quartic `p` nearest to `t0` in direction
/// `dir` (±1) within |t| ≤ `t_max` (loose: [`exit_from`] polishes it).
pub(crate) fn root_toward(p: &[f64; 5], t0: f64, dir: f64, t_max: f64) -> Option<f64> {
    Monotone::new(p, -t_max, t_max)?.root_from(t0, dir, 1e-6)
}

/// For a cone that [`blocks`] the velocity at `t0` (t = tan(α/2)) in
/// `plane`: the first t past `t0` in direction `dir` (±1) where it no
/// longer does, from `root`, the nearest root of its boundary quartic that
/// way ([`root_toward`]): polished and stepped outside ([`leave_cone`]).
/// `None` when the cone is not left within |t| < `t_max`.
pub(crate) fn exit_from(
    cone: &VoCone,
    plane: &AvoidancePlane,
    speed: f64,
    root: Option<f64>,
    t0: f64,
    dir: f64,
    t_max: f64,
) -> Option<f64> {
    let t = polish_t(cone, plane, speed, root?);
    // The polish must not step back past t0.
    let t = if (t - t0) * dir < 0.0 { t0 } else { t };
    leave_cone(cone, plane, speed, t, dir, t_max).filter(|t| t.abs() < t_max)
}

/// α of a quartic root, polished (for [`blocked_arcs`]).
fn polish(cone: &VoCone, plane: &AvoidancePlane, speed: f64, t: f64, alpha_max_rad: f64) -> f64 {
    (2.0 * polish_t(cone, plane, speed, t).atan()).clamp(-alpha_max_rad, alpha_max_rad)
}

/// The arcs of α in `[−α_max, α_max]` whose candidate velocity (speed
/// `speed_m_s`, in `plane`) lies inside `cone`. `α_max` must lie in (0, π).
/// This is the general form (every arc, ready for unions over obstacles);
/// [`solve_plane`] only needs the arc around α = 0 and finds it directly.
#[must_use]
pub fn blocked_arcs(
    cone: &VoCone,
    plane: &AvoidancePlane,
    speed_m_s: f64,
    alpha_max_rad: f64,
) -> ArcSet {
    let mut out = ArcSet::new();
    if !(speed_m_s > 0.0 && speed_m_s.is_finite()) || check_alpha_max(alpha_max_rad).is_err() {
        return out;
    }
    let Some(p) = boundary_quartic(cone, plane, speed_m_s) else {
        return out;
    };
    let t_max = (0.5 * alpha_max_rad).tan();
    let roots = real_roots(&p, -t_max, t_max);
    let mut breaks = [0.0; 6];
    let mut n = 0;
    breaks[n] = -alpha_max_rad;
    n += 1;
    for &t in roots.as_slice() {
        let alpha = polish(cone, plane, speed_m_s, t, alpha_max_rad);
        if alpha > breaks[n - 1] {
            breaks[n] = alpha;
            n += 1;
        }
    }
    if alpha_max_rad > breaks[n - 1] {
        breaks[n] = alpha_max_rad;
        n += 1;
    }
    for w in breaks[..n].windows(2) {
        let mid = 0.5 * (w[0] + w[1]);
        if cone.margin(plane.velocity(mid, speed_m_s)) > 0.0 {
            out.insert(w[0], w[1]);
        }
    }
    out
}

/// The avoidance velocity in one plane (Fig. 5), for the UAV velocity
/// `v_uav_n` (n-frame, m/s, which lies in `plane`) and the turn limit
/// `alpha_max_rad` ∈ (0, π).
pub fn solve_plane(
    cone: &VoCone,
    plane: &AvoidancePlane,
    v_uav_n: DVec3,
    alpha_max_rad: f64,
) -> Result<PlaneSolution, GeometryError> {
    check_vec("v_uav_n", v_uav_n)?;
    check_alpha_max(alpha_max_rad)?;
    let speed = v_uav_n.length();
    if speed == 0.0 {
        return Err(GeometryError::ZeroSpeed);
    }
    if plane.x.dot(v_uav_n / speed) < 1.0 - 1e-9 {
        return Err(GeometryError::InvalidArgument {
            name: "plane",
            problem: "its x axis must point along v_uav_n (build it from the UAV's s-frame)",
        });
    }
    let section = classify(cone, plane);
    if !cone.contains(v_uav_n) {
        return Ok(PlaneSolution::clear(plane, section, v_uav_n));
    }
    Ok(solve_inside(
        cone,
        plane,
        section,
        &Candidates::new(v_uav_n, alpha_max_rad),
    ))
}

/// The candidates of one solve, shared by every plane of a selection: the
/// UAV velocity (n-frame, m/s) and speed, α_max and `tan(α_max/2)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Candidates {
    pub(crate) v_uav_n: DVec3,
    pub(crate) speed: f64,
    pub(crate) alpha_max_rad: f64,
    pub(crate) t_max: f64,
}

impl Candidates {
    /// For a checked, non-zero `v_uav_n` and α_max in (0, π).
    pub(crate) fn new(v_uav_n: DVec3, alpha_max_rad: f64) -> Self {
        Self {
            v_uav_n,
            speed: v_uav_n.length(),
            alpha_max_rad,
            t_max: (0.5 * alpha_max_rad).tan(),
        }
    }
}

/// [`solve_plane`] for a v_UAV already known to be inside the VO, with the
/// section already classified and the arguments already checked.
pub(crate) fn solve_inside(
    cone: &VoCone,
    plane: &AvoidancePlane,
    section: ConicSection,
    c: &Candidates,
) -> PlaneSolution {
    let (v_uav_n, speed, alpha_max_rad) = (c.v_uav_n, c.speed, c.alpha_max_rad);
    let clear = PlaneSolution::clear(plane, section, v_uav_n);
    // v(0) = v_UAV is inside, so h > 0 at t = 0 and the blocked arc around
    // α = 0 ends at the nearest roots of h on either side: leaving the
    // nappe crosses h = 0 before anything else can happen.
    let Some(p) = boundary_quartic(cone, plane, speed) else {
        return clear;
    };
    let t_max = c.t_max;
    // 1e-6 is ample: polish_t's Newton step on f squares the error.
    let (below, above) = nearest_roots(&p, 0.0, -t_max, t_max, 1e-6);
    // Work in t = tan(α/2), monotone in α: |t| orders |α| too.
    let inside = |t: &f64| t.abs() < t_max;
    let lo = below
        .map(|t| polish_t(cone, plane, speed, t))
        .and_then(|t| leave_cone(cone, plane, speed, t, -1.0, t_max))
        .filter(inside);
    let hi = above
        .map(|t| polish_t(cone, plane, speed, t))
        .and_then(|t| leave_cone(cone, plane, speed, t, 1.0, t_max))
        .filter(inside);
    let (case, t) = match (lo, hi) {
        (Some(l), Some(h)) => (AvoidanceCase::TwoIntersections, if -l < h { l } else { h }),
        (Some(l), None) => (AvoidanceCase::OneIntersection, l),
        (None, Some(h)) => (AvoidanceCase::OneIntersection, h),
        (None, None) => {
            let up = cone.angular_margin(plane.velocity(alpha_max_rad, speed));
            let down = cone.angular_margin(plane.velocity(-alpha_max_rad, speed));
            let alpha = if down > up {
                -alpha_max_rad
            } else {
                alpha_max_rad
            };
            return PlaneSolution {
                delta_rad: plane.delta_rad,
                alpha_rad: alpha,
                velocity_n: plane.velocity(alpha, speed),
                case: AvoidanceCase::NoIntersection,
                section,
            };
        }
    };
    PlaneSolution {
        delta_rad: plane.delta_rad,
        alpha_rad: 2.0 * t.atan(),
        velocity_n: direction_t(plane, t).0 * speed,
        case,
        section,
    }
}
