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
use crate::cone::VoCone;
use crate::error::{GeometryError, check_vec};
use crate::plane::AvoidancePlane;
use crate::poly::real_roots;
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

/// `f(α)` and `df/dα` for the candidate of speed `v` at `alpha`.
fn boundary(cone: &VoCone, plane: &AvoidancePlane, speed: f64, alpha: f64) -> (f64, f64) {
    let (s, c) = alpha.sin_cos();
    let w = (plane.x * c + plane.y * s) * speed - cone.apex_m_s;
    let dw = (plane.y * c - plane.x * s) * speed;
    let len = w.length();
    let f = w.dot(cone.axis) - cone.cos_half_angle * len;
    let df = dw.dot(cone.axis)
        - if len > 0.0 {
            cone.cos_half_angle * w.dot(dw) / len
        } else {
            0.0
        };
    (f, df)
}

/// The arcs of α in `[−α_max, α_max]` whose candidate velocity (speed
/// `speed_m_s`, in `plane`) lies inside `cone`. `α_max` must lie in (0, π).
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
    let v = speed_m_s;
    let k = cone.axis;
    let o = cone.apex_m_s;
    let (kx, ky, ok) = (plane.x.dot(k), plane.y.dot(k), o.dot(k));
    let (ox, oy) = (o.dot(plane.x), o.dot(plane.y));
    let c2 = cone.cos_half_angle * cone.cos_half_angle;
    // h(α) = A c² + B cs + C s² + D c + E s + F = ((w·k)² − cos²η |w|²).
    let a = v * v * kx * kx;
    let b = 2.0 * v * v * kx * ky;
    let cc = v * v * ky * ky;
    let d = 2.0 * v * (c2 * ox - ok * kx);
    let e = 2.0 * v * (c2 * oy - ok * ky);
    let f = ok * ok - c2 * (v * v + o.length_squared());
    // Times (1 + t²)² with c = (1 − t²)/(1 + t²), s = 2t/(1 + t²).
    let mut p = [
        a + d + f,
        2.0 * (b + e),
        -2.0 * a + 4.0 * cc + 2.0 * f,
        2.0 * (e - b),
        a - d + f,
    ];
    let scale = p.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if !(scale > 0.0 && scale.is_finite()) {
        return out;
    }
    for x in &mut p {
        *x /= scale;
    }
    let t_max = (0.5 * alpha_max_rad).tan();
    let roots = real_roots(&p, -t_max, t_max);
    // Breakpoints in α, polished by guarded Newton steps on f itself.
    let mut breaks = [0.0; 6];
    let mut n = 0;
    breaks[n] = -alpha_max_rad;
    n += 1;
    for &t in roots.as_slice() {
        let mut alpha = 2.0 * t.atan();
        for _ in 0..2 {
            let (fv, dfv) = boundary(cone, plane, v, alpha);
            if dfv == 0.0 {
                break;
            }
            let step = fv / dfv;
            if step.abs() < 1e-4 {
                alpha = (alpha - step).clamp(-alpha_max_rad, alpha_max_rad);
            }
        }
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
        if cone.margin(plane.velocity(mid, v)) > 0.0 {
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
    let clear = PlaneSolution {
        delta_rad: plane.delta_rad,
        alpha_rad: 0.0,
        velocity_n: v_uav_n,
        case: AvoidanceCase::Clear,
        section,
    };
    if !cone.contains(v_uav_n) {
        return Ok(clear);
    }
    let arcs = blocked_arcs(cone, plane, speed, alpha_max_rad);
    let Some((lo, hi)) = arcs.containing(0.0) else {
        // Only at the boundary to rounding error: nothing to avoid.
        return Ok(clear);
    };
    let lo_in = lo > -alpha_max_rad;
    let hi_in = hi < alpha_max_rad;
    let (case, alpha) = match (lo_in, hi_in) {
        (true, true) => (
            AvoidanceCase::TwoIntersections,
            if -lo < hi { lo } else { hi },
        ),
        (true, false) => (AvoidanceCase::OneIntersection, lo),
        (false, true) => (AvoidanceCase::OneIntersection, hi),
        (false, false) => {
            let up = cone.angular_margin(plane.velocity(alpha_max_rad, speed));
            let down = cone.angular_margin(plane.velocity(-alpha_max_rad, speed));
            (
                AvoidanceCase::NoIntersection,
                if down > up {
                    -alpha_max_rad
                } else {
                    alpha_max_rad
                },
            )
        }
    };
    Ok(PlaneSolution {
        delta_rad: plane.delta_rad,
        alpha_rad: alpha,
        velocity_n: plane.velocity(alpha, speed),
        case,
        section,
    })
}
