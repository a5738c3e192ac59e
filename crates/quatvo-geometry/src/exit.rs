//! Where a volume VO's blocked piece ends, walking along one plane's
//! candidate circle from a given α ([`VolumeVo::exit`]): the same
//! boundary polynomials as [`VolumeVo::blocked_arcs`], but only their
//! roots from α onwards, nearest first ([`first_root`]), each piece between
//! consecutive roots decided at its midpoint, stopping at the first free
//! piece or at a limit. A decision that already knows a smaller answer
//! passes it as the limit, and most planes then cost one change of basis
//! per polynomial.
//!
//! Conventions: n-frame, m/s, rad; t = tan(α/2). No allocation.

use crate::bernstein::first_root;
use crate::plane::AvoidancePlane;
use crate::velocity::direction_t;
use crate::volume::{Boundaries, MAX_POLYS, VolumeVo};

/// How many pieces [`VolumeVo::exit`] cuts its arc into to find a free
/// candidate that bounds the roots it must isolate.
const EXIT_SAMPLES: usize = 8;

impl VolumeVo {
    /// The t (= tan(α/2)) at which the piece of this VO's blocked set
    /// holding `t0` ends, walking in direction `dir` (±1) on the candidate
    /// circle of `plane` at `speed`: `t0` itself when the VO does not hold
    /// the piece just past it, `None` when it is blocked up to |t| =
    /// `t_max`. The answer is a root of a boundary polynomial, so it may
    /// lie a rounding inside the VO: the caller steps outside
    /// ([`crate::velocity`]'s `step_outside`).
    ///
    /// The roots are looked for only up to the first of [`EXIT_SAMPLES`]
    /// evenly spaced candidates that the VO does not hold, since the piece
    /// ends before it; the whole way to `t_max` only if none is free, or
    /// if that shorter walk does not end (a rounding at the sample).
    #[must_use]
    pub(crate) fn exit(
        &self,
        plane: &AvoidancePlane,
        speed: f64,
        t0: f64,
        dir: f64,
        t_max: f64,
    ) -> Option<f64> {
        let blocked = |t: f64| self.holds_at(plane, speed, t);
        let polys = Boundaries::new(self, plane, speed);
        let h = (dir * t_max - t0) / EXIT_SAMPLES as f64;
        let free = (1..EXIT_SAMPLES)
            .map(|k| t0 + h * k as f64)
            .find(|&t| !blocked(t));
        free.and_then(|t_f| self.exit_before(&polys, plane, speed, t0, dir, t_f))
            .or_else(|| self.exit_before(&polys, plane, speed, t0, dir, dir * t_max))
    }

    /// Whether this VO holds the candidate of `plane` at `speed` at t.
    fn holds_at(&self, plane: &AvoidancePlane, speed: f64, t: f64) -> bool {
        self.first_violation_s(direction_t(plane, t).0 * speed)
            .is_some()
    }

    /// [`Self::exit`]'s walk over the roots of `polys` from `t0` to `t_lim`
    /// (signed, `dir` that way): `None` when blocked up to it.
    fn exit_before(
        &self,
        polys: &Boundaries,
        plane: &AvoidancePlane,
        speed: f64,
        t0: f64,
        dir: f64,
        t_lim: f64,
    ) -> Option<f64> {
        let blocked = |t: f64| self.holds_at(plane, speed, t);
        let beyond = |a: f64, b: f64| dir * (a - b) > 0.0;
        let mut t = t0;
        let mut next = [None; MAX_POLYS];
        for (i, p) in polys.iter().enumerate() {
            next[i] = first_root(p, t, t_lim);
        }
        // Each pass passes one root; there are at most 6 per polynomial.
        for _ in 0..=6 * MAX_POLYS {
            let r = next[..polys.len()].iter().flatten().copied().fold(
                None,
                |m: Option<f64>, x| match m {
                    Some(m) if !beyond(m, x) => Some(m),
                    _ => Some(x),
                },
            );
            if !blocked(0.5 * (t + r.unwrap_or(t_lim))) {
                return Some(t);
            }
            let r = r?;
            // Past r by far more than its rounding, so that it is not
            // found again.
            let from = r + dir * 1e-12 * (1.0 + r.abs());
            for (i, p) in polys.iter().enumerate() {
                if next[i].is_some_and(|x| !beyond(x, from)) {
                    next[i] = first_root(p, from, t_lim);
                }
            }
            t = r;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use crate::plane::SFrame;
    use crate::{AvoidancePlane, ProtectedCylinder, VolumeVo};
    use glam::DVec3;

    /// The walk from α = 0 ends where the blocked arc holding 0 ends, on
    /// both sides, for the NMAC cylinder and for well clear, in four
    /// planes (the arcs are checked against a sweep in [`crate::volume`]).
    #[test]
    fn the_walk_from_zero_ends_at_the_blocked_arcs_end() {
        let v_uav = DVec3::new(2.0, 1.0, 1.0).normalize() * 40.0;
        let v_obs = DVec3::new(0.0, -40.0, 0.0);
        let frame = SFrame::from_velocity(v_uav).unwrap();
        let volumes = [
            (ProtectedCylinder::new(152.4, 30.48), 10.0),
            (
                ProtectedCylinder {
                    radius_m: 1219.2,
                    half_height_m: 137.16,
                    tau_mod_s: 35.0,
                },
                40.0,
            ),
        ];
        let mut walks = 0;
        for (vol, t_s) in volumes {
            let p_obs = (v_uav - v_obs) * t_s + DVec3::new(0.0, 0.0, 20.0);
            let vo = VolumeVo::new(DVec3::ZERO, p_obs, v_obs, vol).unwrap();
            for delta in [0.0, 0.785, -0.785, 1.571, 2.5] {
                let plane = AvoidancePlane::new(&frame, delta);
                let arcs = vo.blocked_arcs(&plane, 40.0, 1.5);
                let (lo, hi) = arcs.containing(0.0).unwrap();
                for (dir, want) in [(1.0, hi), (-1.0, lo)] {
                    match vo.exit(&plane, 40.0, 0.0, dir, 0.75f64.tan()) {
                        Some(t) => {
                            let a = 2.0 * t.atan();
                            assert!((a - want).abs() < 1e-10, "δ {delta}: {a} vs {want}");
                            walks += 1;
                        }
                        None => assert!(want.abs() >= 1.5 - 1e-12, "δ {delta}: {want}"),
                    }
                }
                // A limit short of the end: blocked up to it.
                assert_eq!(vo.exit(&plane, 40.0, 0.0, 1.0, (0.25 * hi).tan()), None);
            }
        }
        assert!(walks >= 16, "{walks}");
    }
}
