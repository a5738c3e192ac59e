//! One cone seen from the candidate circles of one ownship: every plane
//! S^δ holds the circle `v(α) = speed (cos α x̂_s + sin α ŷ_δ)`, and the
//! cone's boundary quartic in each plane shares most of its terms, which
//! are computed once here ([`ConeOnCircles`]). Also the Bernstein
//! certificate that a cone blocks a whole arc ([`BoundaryQuartic`]).
//!
//! Conventions: n-frame, m/s, t = tan(α/2).

use crate::cone::VoCone;
use crate::plane::AvoidancePlane;
use crate::poly::exceeds_on;
use glam::DVec3;

/// The plane-independent part of a cone's boundary quartic, for the
/// circles through `x̂_s`·speed.
///
/// With w = v(α) − O, `h(α) = (w·k̂)² − cos²η ‖w‖² = A c² + B cs + C s² +
/// D c + E s + F` (c = cos α, s = sin α); A, D and F do not depend on the
/// plane, B, C and E only through ŷ_δ·k̂ and ŷ_δ·O.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ConeOnCircles {
    axis: DVec3,
    apex: DVec3,
    /// speed, m/s.
    v: f64,
    /// x̂_s·k̂ and O·k̂ (m/s).
    kx: f64,
    ok: f64,
    /// cos²η.
    c2: f64,
    a: f64,
    d: f64,
    f: f64,
    /// K = (speed + ‖O‖)², (m/s)²: bounds ‖w‖² on every circle.
    k_big: f64,
    sin_eta: f64,
}

impl ConeOnCircles {
    /// For the circles through `x_s`·`speed` (x_s unit, n-frame).
    #[inline]
    pub(crate) fn new(cone: &VoCone, x_s: DVec3, speed: f64) -> Self {
        let (k, o, v) = (cone.axis, cone.apex_m_s, speed);
        let (kx, ok, ox) = (x_s.dot(k), o.dot(k), o.dot(x_s));
        let c2 = cone.cos_half_angle * cone.cos_half_angle;
        Self {
            axis: k,
            apex: o,
            v,
            kx,
            ok,
            c2,
            a: v * v * kx * kx,
            d: 2.0 * v * (c2 * ox - ok * kx),
            f: ok * ok - c2 * (v * v + o.length_squared()),
            k_big: (v + o.length()).powi(2),
            sin_eta: cone.sin_half_angle,
        }
    }

    /// The boundary quartic in `plane` (whose x axis is this `x_s`),
    /// unscaled ((m/s)²), lowest coefficient first.
    fn raw_quartic(&self, plane: &AvoidancePlane) -> [f64; 5] {
        let (v, kx, ok, c2) = (self.v, self.kx, self.ok, self.c2);
        let (ky, oy) = (plane.y.dot(self.axis), self.apex.dot(plane.y));
        let b = 2.0 * v * v * kx * ky;
        let cc = v * v * ky * ky;
        let e = 2.0 * v * (c2 * oy - ok * ky);
        let (a, d, f) = (self.a, self.d, self.f);
        // Times (1 + t²)² with c = (1 − t²)/(1 + t²), s = 2t/(1 + t²).
        [
            a + d + f,
            2.0 * (b + e),
            -2.0 * a + 4.0 * cc + 2.0 * f,
            2.0 * (e - b),
            a - d + f,
        ]
    }

    /// The boundary quartic in `plane`, scaled to a largest coefficient of
    /// 1; `None` if it vanishes.
    pub(crate) fn scaled_quartic(&self, plane: &AvoidancePlane) -> Option<[f64; 5]> {
        let mut p = self.raw_quartic(plane);
        let scale = p.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if !(scale > 0.0 && scale.is_finite()) {
            return None;
        }
        for x in &mut p {
            *x /= scale;
        }
        Some(p)
    }

    /// The boundary quartic in `plane`, for [`BoundaryQuartic`]'s
    /// certificate; `None` if it vanishes or is not finite.
    pub(crate) fn quartic(&self, plane: &AvoidancePlane) -> Option<BoundaryQuartic> {
        let p = self.raw_quartic(plane);
        let finite = p.iter().all(|x| x.is_finite()) && p.iter().any(|&x| x != 0.0);
        finite.then_some(BoundaryQuartic {
            p,
            thr_unit: self.k_big,
            sin_eta: self.sin_eta,
        })
    }
}

/// A cone's boundary quartic in one plane, unscaled, with what its
/// certificate needs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoundaryQuartic {
    /// Lowest coefficient first, (m/s)².
    pub(crate) p: [f64; 5],
    /// K = (speed + ‖O‖)², (m/s)².
    thr_unit: f64,
    sin_eta: f64,
}

impl BoundaryQuartic {
    /// The quartic of `cone` in `plane` at `speed`; `None` if it vanishes.
    pub(crate) fn new(cone: &VoCone, plane: &AvoidancePlane, speed: f64) -> Option<Self> {
        ConeOnCircles::new(cone, plane.x, speed).quartic(plane)
    }

    /// Whether the cone, which [`crate::velocity::blocks`] the candidate at
    /// `t0`, blocks every candidate from `t0` to `t1` (either order),
    /// shown by a Bernstein bound on the quartic ([`exceeds_on`]). False
    /// means "not shown".
    ///
    /// Why a bound on the squared form suffices: with θ the angle of
    /// w = v − O from the axis, `h = (w·k̂)² − cos²η ‖w‖² = ‖w‖² sin(η − θ)
    /// sin(η + θ)`, so h > 0 keeps w·k̂ ≠ 0 (the nappe of t0) and the
    /// margin `‖w‖ sin(η − θ) ≥ h / ‖w‖ ≥ h / √K`. The quartic is
    /// `p = (1 + t²)² h ≤ (1 + T²)² h` for |t| ≤ T, so `p > K (1 + T²)²
    /// (10⁻¹² sin η + 1.5·10⁻¹⁴)` puts the margin above `blocks`'
    /// tolerance plus the rounding of its evaluation (about 70 ε √K); a
    /// further `64 ε K Σ Uⁱ`, U = |t0| + |t1 − t0|, covers the rounding of
    /// p's coefficients and of their shift to t0.
    pub(crate) fn blocks_between(&self, t0: f64, t1: f64) -> bool {
        let t = t0.abs().max(t1.abs());
        let grow = (1.0 + t * t) * (1.0 + t * t);
        let u = t0.abs() + (t1 - t0).abs();
        let powers = 1.0 + u * (1.0 + u * (1.0 + u * (1.0 + u)));
        let thr = (1e-12 * self.sin_eta + 1.5e-14) * grow + 64.0 * f64::EPSILON * powers;
        exceeds_on(&self.p, t0, t1, thr * self.thr_unit, 3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plane::SFrame;
    use crate::velocity::{blocks, direction_t};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    fn unit(rng: &mut StdRng) -> DVec3 {
        loop {
            let v = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if v.length_squared() > 0.01 {
                return v.normalize();
            }
        }
    }

    /// Oracle: parry3d's ray cast (eq. 10) at 200 points of each arc.
    /// Wherever the certificate says a cone blocks a whole arc, every sample
    /// hits the protected sphere; and of the arcs whose samples all hit it,
    /// the certificate shows at least 80 %.
    #[test]
    fn a_certified_arc_is_blocked_by_ray_cast_everywhere() {
        let mut rng = StdRng::seed_from_u64(9);
        let (mut shown, mut blocked) = (0, 0);
        for _ in 0..4000 {
            // A UAV on a collision course: its relative velocity points at
            // the obstacle, within a fraction of the cone's half-angle.
            let d = rng.random_range(150.0..3000.0);
            let p_obs = unit(&mut rng) * d;
            let aim = p_obs / d + unit(&mut rng) * (rng.random_range(0.0..0.9) * 100.0 / d);
            let v_obs = unit(&mut rng) * rng.random_range(0.0..60.0);
            let v_uav = v_obs + aim.normalize() * rng.random_range(5.0..100.0);
            let Ok(cone) = VoCone::new(DVec3::ZERO, p_obs, v_obs, 100.0) else {
                continue;
            };
            let frame = SFrame::from_velocity(v_uav).unwrap();
            let plane = AvoidancePlane::new(&frame, rng.random_range(-3.2..3.2));
            let speed = v_uav.length();
            let t0 = if rng.random_bool(0.5) {
                0.0
            } else {
                rng.random_range(-0.5..0.5)
            };
            if !blocks(&cone, direction_t(&plane, t0).0 * speed) {
                continue;
            }
            let t1 = t0 + rng.random_range(-0.2..0.2);
            let q = BoundaryQuartic::new(&cone, &plane, speed).unwrap();
            let all_hit = (0..=200).all(|i| {
                let t = t0 + (t1 - t0) * i as f64 / 200.0;
                cone.contains_by_ray_cast(direction_t(&plane, t).0 * speed)
            });
            let cert = q.blocks_between(t0, t1);
            assert!(all_hit || !cert, "[{t0}, {t1}] certified, not blocked");
            blocked += usize::from(all_hit);
            shown += usize::from(cert);
        }
        assert!(
            blocked > 300 && shown * 5 >= blocked * 4,
            "{shown} of {blocked}"
        );
    }
}
