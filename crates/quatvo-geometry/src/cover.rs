//! A certificate that the union of the VOs holds a whole arc of one
//! plane's candidate circle ([`Cover`]), which lets the cylinder decision
//! ([`crate::union`]) skip a half-plane that cannot beat the best so far.
//! The arc is cut into pieces, halved where needed down to
//! [`MAX_DEPTH`] halvings, and each piece must be shown held by one VO:
//! - a sphere cone that blocks α = 0, by its Bernstein bound
//!   ([`BoundaryQuartic::blocks_between`]) together with the piece's start
//!   in the cone's forward nappe. The quartic is positive inside both
//!   nappes of the double cone, and a piece that starts behind the apex
//!   (w·k̂ ≤ 0, moving away) stays there while the quartic stays positive;
//!   from α = 0 ([`crate::search`]'s use) the start is known to be ahead;
//! - a volume, by convexity. Without its τ_mod term, the VO of a cylinder
//!   C about the intruder at d is the cone over the convex set d − C,
//!   which does not hold 0 (the UAV is outside), so it is convex; and it
//!   lies inside the volume's VO (τ_mod only adds to it). It holds a
//!   piece of the circle when it holds the three corners of a triangle
//!   about the piece: the piece's ends and the point where the circle's
//!   tangents there meet (for unit directions u₀, u₁ under a half-turn
//!   apart, (u₀ + u₁)/(1 + u₀·u₁) times the speed);
//! - a floor's half-space ([`crate::floor`]), convex too, by the same
//!   three corners.
//!
//! `false` means only "not shown". Conventions: n-frame, m/s;
//! t = tan(α/2). No allocation.

use crate::circles::BoundaryQuartic;
use crate::cones::{Cones, MAX_INTRUDERS};
use crate::floor::FloorVo;
use crate::plane::AvoidancePlane;
use crate::velocity::direction_t;
use crate::volume::{ProtectedCylinder, VolumeVo};
use arrayvec::ArrayVec;
use glam::DVec3;

/// Halvings of the arc before a piece is given up (at most 2⁴ pieces).
const MAX_DEPTH: u32 = 4;

/// The VOs of one plane's candidate circle, ready to show arcs held.
pub(crate) struct Cover<'a> {
    plane: &'a AvoidancePlane,
    speed: f64,
    /// The sphere cones that block α = 0, with their boundary quartics.
    leads: &'a [SphereLead],
    volumes: &'a [VolumeVo],
    floor: Option<FloorVo>,
}

/// A sphere cone that blocks α = 0: its boundary quartic in the plane,
/// and its axis and apex (n-frame), which tell its forward nappe.
pub(crate) struct SphereLead {
    quartic: BoundaryQuartic,
    axis: DVec3,
    apex_m_s: DVec3,
}

/// The `cones` that block α = 0, with their boundary quartics in `plane`,
/// for [`Cover`] (filled in place: a few kilobytes, not moved).
pub(crate) fn sphere_leads(
    cones: &Cones,
    plane: &AvoidancePlane,
    out: &mut ArrayVec<SphereLead, MAX_INTRUDERS>,
) {
    for (k, c) in cones.iter().enumerate() {
        if let Some(q) = cones.lead_of(k).and_then(|l| l.circles.quartic(plane)) {
            out.push(SphereLead {
                quartic: q,
                axis: c.axis,
                apex_m_s: c.apex_m_s,
            });
        }
    }
}

impl<'a> Cover<'a> {
    /// For the candidate circle of `plane` at `speed`, with the sphere
    /// `leads` ([`sphere_leads`]), the `volumes` and the floor's
    /// half-space.
    pub(crate) fn new(
        leads: &'a [SphereLead],
        (volumes, floor): (&'a [VolumeVo], Option<FloorVo>),
        plane: &'a AvoidancePlane,
        speed: f64,
    ) -> Self {
        Self {
            plane,
            speed,
            leads,
            volumes,
            floor,
        }
    }

    /// Whether every candidate from t0 to t1 is shown held by some VO.
    pub(crate) fn holds(&self, t0: f64, t1: f64) -> bool {
        self.holds_to_depth(t0, t1, MAX_DEPTH)
    }

    fn holds_to_depth(&self, t0: f64, t1: f64, depth: u32) -> bool {
        if self.piece_held(t0, t1) {
            return true;
        }
        let mid = 0.5 * (t0 + t1);
        depth > 0
            && self.holds_to_depth(t0, mid, depth - 1)
            && self.holds_to_depth(mid, t1, depth - 1)
    }

    /// Whether one VO alone is shown to hold the piece from t0 to t1.
    fn piece_held(&self, t0: f64, t1: f64) -> bool {
        let (u0, u1) = (direction_t(self.plane, t0).0, direction_t(self.plane, t1).0);
        let ahead = |l: &SphereLead| (u0 * self.speed - l.apex_m_s).dot(l.axis) > 0.0;
        if self
            .leads
            .iter()
            .any(|l| ahead(l) && l.quartic.blocks_between(t0, t1))
        {
            return true;
        }
        let Some(apex) = tangents_meet(u0, u1) else {
            return false;
        };
        let corners = [u0, u1, apex].map(|u| u * self.speed);
        if (self.floor).is_some_and(|f| corners.iter().all(|&v| f.blocks(v))) {
            return true;
        }
        self.volumes.iter().any(|vo| {
            let plain = VolumeVo {
                volume: ProtectedCylinder {
                    tau_mod_s: 0.0,
                    ..vo.volume
                },
                ..*vo
            };
            corners
                .iter()
                .all(|&v| plain.first_violation_s(v).is_some())
        })
    }
}

/// Where the unit circle's tangents at unit vectors `u0` and `u1` meet:
/// (u₀ + u₁)/(1 + u₀·u₁); `None` when they are nearly opposite (the
/// triangle would be unbounded).
fn tangents_meet(u0: DVec3, u1: DVec3) -> Option<DVec3> {
    let c = 1.0 + u0.dot(u1);
    (c > 0.1).then(|| (u0 + u1) / c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The meeting point lies on both tangents (p·u = 1, a property of
    /// the tangent line at u), and nearly opposite directions have none.
    #[test]
    fn the_tangents_meet_on_both_tangent_lines() {
        for k in 1..30 {
            let a = 0.1 * f64::from(k);
            let (u0, u1) = (DVec3::X, DVec3::new(a.cos(), a.sin(), 0.0));
            match tangents_meet(u0, u1) {
                Some(p) => {
                    assert!((p.dot(u0) - 1.0).abs() < 1e-12 && (p.dot(u1) - 1.0).abs() < 1e-12);
                }
                None => assert!(a.cos() <= -0.9 + 1e-12, "{a}"),
            }
        }
    }
}
