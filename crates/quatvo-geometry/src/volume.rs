//! A protected volume that is not a sphere ([`ProtectedCylinder`]): a
//! vertical cylinder about the intruder, such as the NMAC volume, and,
//! with a modified-tau term, DO-365's DAA well clear. Its velocity obstacle
//! ([`VolumeVo`]) is exact for straight relative motion: membership from
//! the time intervals of the relative path, and the blocked arcs of α in
//! a plane from every α at which an end of those intervals can meet
//! another (the roots of the boundary polynomials), decided on membership
//! between them.
//!
//! Conventions: n-frame (NED, z down along the cylinder's axis), m, m/s
//! and s. `d` is the intruder's position relative to the UAV and
//! w = v_UAV − v_OBS, so the intruder's relative position after t is
//! s(t) = d − t·w. In a plane, t = tan(α/2) and
//! (1 + t²)·w(α) = W₀ + W₁t + W₂t², a quadratic in t per component.

use crate::arcs::ArcSet;
use crate::error::{GeometryError, check_vec};
use crate::plane::AvoidancePlane;
use crate::poly::real_roots_upto6;
use crate::velocity::check_alpha_max;
use glam::{DVec2, DVec3};

/// A vertical cylinder about the intruder that the UAV keeps out of: a
/// horizontal separation at most `radius_m` together with a vertical one
/// at most `half_height_m`. With `tau_mod_s` > 0 the horizontal test also
/// holds, as in DO-365's well clear, while the pair closes with a
/// horizontal miss at most `radius_m` and the modified tau
/// τ_mod = (R² − |s_h|²)/(s_h·ṡ_h) at most `tau_mod_s` (DMOD = R, TCOA = 0,
/// as in DO-365 Phase I).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProtectedCylinder {
    /// The horizontal radius R (DTHR for well clear), m.
    pub radius_m: f64,
    /// The half-height H (ZTHR for well clear), m.
    pub half_height_m: f64,
    /// The modified-tau threshold TTHR, s (0: a plain cylinder).
    pub tau_mod_s: f64,
}

impl ProtectedCylinder {
    /// A plain cylinder (no time term).
    #[must_use]
    pub const fn new(radius_m: f64, half_height_m: f64) -> Self {
        Self {
            radius_m,
            half_height_m,
            tau_mod_s: 0.0,
        }
    }

    /// The radius of the smallest sphere about the cylinder, m.
    #[must_use]
    pub fn bounding_radius_m(&self) -> f64 {
        self.radius_m.hypot(self.half_height_m)
    }

    /// Whether a sphere of radius `radius_m` about the intruder lies inside
    /// this volume with a margin of 0.1 % of its radius, far beyond the
    /// sphere cone's tolerance (so that the volume's VO holds the sphere
    /// cone's blocked set, boundary and all).
    #[must_use]
    pub fn holds_sphere(&self, radius_m: f64) -> bool {
        radius_m * (1.0 + 1e-3) <= self.radius_m.min(self.half_height_m)
    }

    /// The same volume grown by `margin_m` on every side (m, ≥ 0).
    #[must_use]
    pub fn grown(&self, margin_m: f64) -> Self {
        Self {
            radius_m: self.radius_m + margin_m,
            half_height_m: self.half_height_m + margin_m,
            tau_mod_s: self.tau_mod_s,
        }
    }

    /// Checks the sizes: finite, R and H positive, TTHR zero or positive.
    pub fn validate(&self) -> Result<(), GeometryError> {
        let ok = |x: f64, zero_ok: bool| x.is_finite() && (x > 0.0 || (zero_ok && x == 0.0));
        let bad = |name| {
            Err(GeometryError::InvalidArgument {
                name,
                problem: "must be finite and positive",
            })
        };
        if !ok(self.radius_m, false) || self.radius_m > crate::MAX_COORDINATE {
            return bad("radius_m");
        }
        if !ok(self.half_height_m, false) || self.half_height_m > crate::MAX_COORDINATE {
            return bad("half_height_m");
        }
        if !ok(self.tau_mod_s, true) || self.tau_mod_s > crate::MAX_COORDINATE {
            return Err(GeometryError::InvalidArgument {
                name: "tau_mod_s",
                problem: "must be finite and zero or positive",
            });
        }
        Ok(())
    }
}

/// The velocity obstacle of one intruder's [`ProtectedCylinder`] for one
/// UAV position: every UAV velocity whose straight relative path enters
/// the volume at some t ≥ 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeVo {
    /// The intruder's position relative to the UAV, d, m.
    pub relative_position_m: DVec3,
    /// The intruder's velocity v_OBS, m/s.
    pub apex_m_s: DVec3,
    /// The volume.
    pub volume: ProtectedCylinder,
}

impl VolumeVo {
    /// The VO of `volume` about an intruder at `p_obs_n` flying `v_obs_n`,
    /// for a UAV at `p_uav_n` (n-frame). Errors: non-finite or
    /// out-of-domain input, a bad volume.
    pub fn new(
        p_uav_n: DVec3,
        p_obs_n: DVec3,
        v_obs_n: DVec3,
        volume: ProtectedCylinder,
    ) -> Result<Self, GeometryError> {
        check_vec("p_uav_n", p_uav_n)?;
        check_vec("p_obs_n", p_obs_n)?;
        check_vec("v_obs_n", v_obs_n)?;
        volume.validate()?;
        Ok(Self {
            relative_position_m: p_obs_n - p_uav_n,
            apex_m_s: v_obs_n,
            volume,
        })
    }

    /// Whether the UAV is inside the cylinder now (every velocity is then
    /// in the VO).
    #[must_use]
    pub fn inside_now(&self) -> bool {
        let d = self.relative_position_m;
        DVec2::new(d.x, d.y).length() <= self.volume.radius_m
            && d.z.abs() <= self.volume.half_height_m
    }

    /// The first time t ≥ 0 at which the UAV at velocity `v` (n-frame, m/s)
    /// is inside the volume, s; `None` if never.
    #[must_use]
    pub fn first_violation_s(&self, v: DVec3) -> Option<f64> {
        let w = v - self.apex_m_s;
        let d = self.relative_position_m;
        let (v1, v2) = self.vertical_window(d.z, w.z)?;
        let (h1, h2) = self.horizontal_window(DVec2::new(d.x, d.y), DVec2::new(w.x, w.y))?;
        let lo = h1.max(v1).max(0.0);
        (lo <= h2.min(v2)).then_some(lo)
    }

    /// The times at which |s_z(t)| ≤ H, as an interval (possibly unbounded).
    fn vertical_window(&self, dz: f64, wz: f64) -> Option<(f64, f64)> {
        let h = self.volume.half_height_m;
        if wz == 0.0 {
            return (dz.abs() <= h).then_some((f64::NEG_INFINITY, f64::INFINITY));
        }
        let (a, b) = ((dz - h) / wz, (dz + h) / wz);
        Some((a.min(b), a.max(b)))
    }

    /// The times at which the horizontal test holds: |s_h| ≤ R, and with
    /// TTHR > 0, also closing with a miss ≤ R and τ_mod ≤ TTHR. That set is
    /// one interval: the τ_mod part is |s_h(t + TTHR/2)|² ≤ R² + TTHR²|w_h|²/4
    /// before the CPA, which holds at the entry into R.
    fn horizontal_window(&self, dh: DVec2, wh: DVec2) -> Option<(f64, f64)> {
        let r2 = self.volume.radius_m * self.volume.radius_m;
        let a = wh.length_squared();
        if !(a > 0.0) {
            return (dh.length_squared() <= r2).then_some((f64::NEG_INFINITY, f64::INFINITY));
        }
        let tc = dh.dot(wh) / a;
        let miss2 = (dh - wh * tc).length_squared();
        if miss2 > r2 {
            return None;
        }
        let inner = (r2 - miss2) / a;
        let tau = self.volume.tau_mod_s;
        let lo = if tau > 0.0 {
            tc - 0.5 * tau - (inner + 0.25 * tau * tau).sqrt()
        } else {
            tc - inner.sqrt()
        };
        Some((lo, tc + inner.sqrt()))
    }

    /// The arcs of α in `[−α_max, α_max]` whose candidate velocity (speed
    /// `speed_m_s`, in `plane`) lies in this VO. `α_max` must lie in
    /// (0, π); a bad speed or α_max gives the empty set.
    #[must_use]
    pub fn blocked_arcs(
        &self,
        plane: &AvoidancePlane,
        speed_m_s: f64,
        alpha_max_rad: f64,
    ) -> ArcSet {
        let mut out = ArcSet::new();
        if !(speed_m_s > 0.0 && speed_m_s.is_finite()) || check_alpha_max(alpha_max_rad).is_err() {
            return out;
        }
        let t_max = (0.5 * alpha_max_rad).tan();
        let mut breaks = [0.0; 2 + MAX_BREAKS];
        breaks[0] = -alpha_max_rad;
        let mut n = 1;
        for_each_boundary(self, plane, speed_m_s, |p| {
            let mut roots = [0.0; 6];
            let k = real_roots_upto6(p, -t_max, t_max, &mut roots);
            for &t in &roots[..k] {
                if n < 1 + MAX_BREAKS {
                    breaks[n] = (2.0 * t.atan()).clamp(-alpha_max_rad, alpha_max_rad);
                    n += 1;
                }
            }
        });
        breaks[n] = alpha_max_rad;
        n += 1;
        let breaks = &mut breaks[..n];
        breaks.sort_unstable_by(f64::total_cmp);
        for w in breaks.windows(2) {
            if w[1] > w[0] {
                let mid = 0.5 * (w[0] + w[1]);
                if self
                    .first_violation_s(plane.velocity(mid, speed_m_s))
                    .is_some()
                {
                    out.insert(w[0], w[1]);
                }
            }
        }
        out
    }
}

/// The most boundary roots one plane can give: four quartics, two
/// sextics and three quadratics.
const MAX_BREAKS: usize = 4 * 4 + 2 * 6 + 3 * 2;

/// A polynomial in t of degree ≤ 6, lowest coefficient first.
type Poly = [f64; 7];

/// The most boundary polynomials one plane gives ([`for_each_boundary`]).
pub(crate) const MAX_POLYS: usize = 8;

/// One VO's boundary polynomials in one plane, kept ([`for_each_boundary`]).
pub(crate) struct Boundaries {
    polys: [(Poly, usize); MAX_POLYS],
    len: usize,
}

impl Boundaries {
    /// Those of `vo` on the candidate circle of `plane` at `speed`.
    pub(crate) fn new(vo: &VolumeVo, plane: &AvoidancePlane, speed: f64) -> Self {
        let mut out = Self {
            polys: [([0.0; 7], 0); MAX_POLYS],
            len: 0,
        };
        for_each_boundary(vo, plane, speed, |p| {
            if out.len < MAX_POLYS {
                out.polys[out.len].0[..p.len()].copy_from_slice(p);
                out.polys[out.len].1 = p.len();
                out.len += 1;
            }
        });
        out
    }

    /// How many.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Each, as its coefficients.
    pub(crate) fn iter(&self) -> impl Iterator<Item = &[f64]> {
        self.polys[..self.len].iter().map(|(p, n)| &p[..*n])
    }
}

/// The product of two polynomials whose degrees sum to at most 6.
fn mul(a: &[f64], b: &[f64]) -> Poly {
    let mut out = [0.0; 7];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// `a + k·b`, term by term.
fn axpy(a: &Poly, k: f64, b: &Poly) -> Poly {
    core::array::from_fn(|i| a[i] + k * b[i])
}

/// Calls `f` with each polynomial in t whose roots hold every α at which
/// the VO's membership can change on the candidate circle:
/// - the horizontal miss equals R (two vertical planes through the UAV);
/// - an end of the vertical window, at t = c/w_z with c = d_z ∓ H, meets
///   an end of the R circle, |w_z d_h − c w_h|² = R² w_z²;
/// - with TTHR > 0, it meets the start of the τ_mod part,
///   |A|² − 2A·B − R² w_z² = 0 with A = w_z d_h − c w_h, B = TTHR/2 · w_z w_h
///   (the |B|² terms cancel, so the degree is 3 in w, 6 in t);
/// - the τ_mod part starts now, |d_h|² − TTHR d_h·w_h = R² (linear in w);
/// - w_z = 0 and d_h·w_h = 0, where a window's ends jump.
fn for_each_boundary(vo: &VolumeVo, plane: &AvoidancePlane, speed: f64, mut f: impl FnMut(&[f64])) {
    let (d, o) = (vo.relative_position_m, vo.apex_m_s);
    let (r, h, tau) = (
        vo.volume.radius_m,
        vo.volume.half_height_m,
        vo.volume.tau_mod_s,
    );
    let w0 = plane.x * speed - o;
    let w1 = plane.y * (2.0 * speed);
    let w2 = -plane.x * speed - o;
    let comp = |k: usize| [w0[k], w1[k], w2[k]];
    let (wx, wy, wz) = (comp(0), comp(1), comp(2));
    let one_plus_t2 = [1.0, 0.0, 1.0];
    let scaled = |p: Poly| {
        let m = p.iter().fold(0.0f64, |m, c| m.max(c.abs()));
        if m > 0.0 { p.map(|c| c / m) } else { p }
    };
    let wh2 = axpy(&mul(&wx, &wx), 1.0, &mul(&wy, &wy));
    let cross: [f64; 3] = core::array::from_fn(|i| d.x * wy[i] - d.y * wx[i]);
    f(&scaled(axpy(&mul(&cross, &cross), -r * r, &wh2))[..5]);
    for c in [d.z - h, d.z + h] {
        let ax: [f64; 3] = core::array::from_fn(|i| wz[i] * d.x - c * wx[i]);
        let ay: [f64; 3] = core::array::from_fn(|i| wz[i] * d.y - c * wy[i]);
        let rim = axpy(
            &axpy(&mul(&ax, &ax), 1.0, &mul(&ay, &ay)),
            -r * r,
            &mul(&wz, &wz),
        );
        f(&scaled(rim)[..5]);
        if tau > 0.0 {
            let (bx, by) = (mul(&wz, &wx), mul(&wz, &wy));
            let ab = axpy(&mul(&ax, &bx[..5]), 1.0, &mul(&ay, &by[..5]));
            f(&scaled(axpy(&mul(&one_plus_t2, &rim[..5]), -tau, &ab)));
        }
    }
    let dh2 = d.x * d.x + d.y * d.y;
    let dot: [f64; 3] = core::array::from_fn(|i| d.x * wx[i] + d.y * wy[i]);
    if tau > 0.0 {
        let now: [f64; 3] = core::array::from_fn(|i| one_plus_t2[i] * (dh2 - r * r) - tau * dot[i]);
        f(&scaled(mul(&now, &[1.0]))[..3]);
    }
    f(&scaled(mul(&wz, &[1.0]))[..3]);
    f(&scaled(mul(&dot, &[1.0]))[..3]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plane::SFrame;

    /// Brute force: membership on 20,001 α samples against the arcs.
    fn arcs_agree_with_samples(vo: &VolumeVo, v_uav: DVec3, delta: f64) {
        let frame = SFrame::from_velocity(v_uav).unwrap();
        let plane = AvoidancePlane::new(&frame, delta);
        let speed = v_uav.length();
        let amax = 3.0;
        let arcs = vo.blocked_arcs(&plane, speed, amax);
        let mut seen = [false; 2];
        for k in 0..=20_000 {
            let a = -amax + 2.0 * amax * k as f64 / 20_000.0;
            let inside = vo.first_violation_s(plane.velocity(a, speed)).is_some();
            seen[usize::from(inside)] = true;
            let near_end = arcs
                .as_slice()
                .iter()
                .any(|&(lo, hi)| (a - lo).abs() < 1e-7 || (a - hi).abs() < 1e-7);
            if !near_end {
                assert_eq!(inside, arcs.containing(a).is_some(), "α = {a}: {arcs:?}");
            }
        }
        assert_eq!(seen, [true, true], "the sweep must see both sides");
    }

    #[test]
    fn cylinder_arcs_match_a_brute_force_sweep() {
        let cyl = ProtectedCylinder::new(152.4, 30.48);
        for (p, v, delta) in [
            (
                DVec3::new(1000.0, 20.0, -10.0),
                DVec3::new(-40.0, 0.0, 1.0),
                0.0,
            ),
            (
                DVec3::new(800.0, 300.0, 40.0),
                DVec3::new(-20.0, -10.0, -3.0),
                1.2,
            ),
            (
                DVec3::new(600.0, -50.0, 0.0),
                DVec3::new(-30.0, 5.0, 0.0),
                -0.7,
            ),
            (
                DVec3::new(300.0, 10.0, -60.0),
                DVec3::new(0.0, 0.0, 5.0),
                std::f64::consts::FRAC_PI_2,
            ),
        ] {
            let vo = VolumeVo::new(DVec3::ZERO, p, v, cyl).unwrap();
            arcs_agree_with_samples(&vo, DVec3::new(30.0, 0.0, 0.0), delta);
        }
    }

    #[test]
    fn well_clear_arcs_match_a_brute_force_sweep() {
        let wc = ProtectedCylinder {
            radius_m: 1219.2,
            half_height_m: 137.16,
            tau_mod_s: 35.0,
        };
        for (p, v, delta) in [
            (
                DVec3::new(3000.0, 200.0, -50.0),
                DVec3::new(-40.0, 0.0, 1.0),
                0.0,
            ),
            (
                DVec3::new(2500.0, 900.0, 150.0),
                DVec3::new(-20.0, -10.0, -3.0),
                1.2,
            ),
            (
                DVec3::new(2600.0, -50.0, 0.0),
                DVec3::new(-30.0, 5.0, 0.0),
                std::f64::consts::FRAC_PI_2,
            ),
        ] {
            let vo = VolumeVo::new(DVec3::ZERO, p, v, wc).unwrap();
            arcs_agree_with_samples(&vo, DVec3::new(30.0, 0.0, 0.0), delta);
        }
    }
}
