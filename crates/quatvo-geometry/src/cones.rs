//! The intruders of one decision and their velocity obstacles: the
//! ownship and intruder types, and [`Cones`], the set of cones that
//! [`crate::avoid()`] decides over and its lazy search walks, in a
//! canonical order that does not depend on the order of the intruders.
//!
//! Conventions: n-frame (NED), m and m/s, rad. Stack storage: at most
//! [`MAX_INTRUDERS`] cones, beyond that a typed error.

use crate::circles::ConeOnCircles;
use crate::cone::VoCone;
use crate::error::{GeometryError, check_vec};
use crate::plane::{AvoidancePlane, SFrame};
use crate::velocity::blocks;
use arrayvec::ArrayVec;
use glam::DVec3;

/// The most intruders one decision takes.
pub const MAX_INTRUDERS: usize = 64;

/// Two |α| closer than this are a tie, rad (10⁻⁹): of the half-planes
/// whose free |α| lies within `TIE_RAD` of the smallest, the earliest plane
/// wins, and in it +α. Without it, two mirror-image UAVs (head-on) could
/// break an exact tie by rounding in opposite ways and turn to the same
/// side of the world.
pub const TIE_RAD: f64 = 1e-9;

/// The UAV that avoids: position and velocity (n-frame) and its s-frame,
/// whose x axis lies along the velocity and whose roll fixes the planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ownship {
    /// Position p_UAV^n, m.
    pub p_n: DVec3,
    /// Velocity v_UAV^n, m/s.
    pub v_n: DVec3,
    /// The s-frame (its x axis along `v_n`).
    pub frame: SFrame,
}

impl Ownship {
    /// An ownship with a wings-level s-frame ([`SFrame::from_velocity`]).
    pub fn new(p_n: DVec3, v_n: DVec3) -> Result<Self, GeometryError> {
        check_vec("p_n", p_n)?;
        Ok(Self {
            p_n,
            v_n,
            frame: SFrame::from_velocity(v_n)?,
        })
    }
}

/// An intruder: position and velocity (n-frame) and its protected radius
/// (`r_UAV + r_OBS` of eq. 10), m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intruder {
    /// Position p_OBS^n, m.
    pub p_n: DVec3,
    /// Velocity v_OBS^n, m/s.
    pub v_n: DVec3,
    /// Protected radius r_ps, m.
    pub protected_radius_m: f64,
    /// A cylinder kept as well as the sphere (`None`: the sphere alone, as
    /// in the paper). [`crate::avoid()`] then decides over the union of
    /// both VOs ([`crate::VolumeVo`]).
    pub volume: Option<crate::ProtectedCylinder>,
}

impl Intruder {
    /// An intruder that keeps the sphere `protected_radius_m` alone.
    #[must_use]
    pub const fn sphere(p_n: DVec3, v_n: DVec3, protected_radius_m: f64) -> Self {
        Self {
            p_n,
            v_n,
            protected_radius_m,
            volume: None,
        }
    }
}

/// The cones of the intruders, and a canonical order of them (not the
/// intruders'). Stack storage without initialising the unused slots.
#[derive(Default)]
pub(crate) struct Cones {
    /// In the intruders' order.
    cones: ArrayVec<VoCone, MAX_INTRUDERS>,
    /// The canonical order: indices into `cones`.
    order: ArrayVec<u8, MAX_INTRUDERS>,
    /// For each cone (canonical order) that [`blocks`] the candidate at
    /// α = 0, x̂_s·speed (the same vector in every plane), its index in
    /// `leads`; [`NOT_A_LEAD`] for the others.
    at_zero: ArrayVec<u8, MAX_INTRUDERS>,
    /// The cones that block α = 0.
    leads: ArrayVec<Lead, MAX_INTRUDERS>,
}

/// A cone that blocks α = 0.
pub(crate) struct Lead {
    /// Its margin there ([`VoCone::margin`]), m/s.
    margin: f64,
    /// The margin's gradient with respect to the velocity there (n-frame).
    gradient: DVec3,
    /// Its boundary quartics' shared terms.
    pub(crate) circles: ConeOnCircles,
}

impl Cones {
    /// Fills the (empty) set with the intruders' cones, in place.
    pub(crate) fn fill(
        &mut self,
        own: &Ownship,
        intruders: &[Intruder],
    ) -> Result<(), GeometryError> {
        if intruders.len() > MAX_INTRUDERS {
            return Err(GeometryError::TooManyIntruders {
                given: intruders.len(),
                max: MAX_INTRUDERS,
            });
        }
        for i in intruders {
            let cone = VoCone::new(own.p_n, i.p_n, i.v_n, i.protected_radius_m)?;
            // A sphere inside the intruder's volume adds nothing to the
            // union of the VOs (the volume's VO holds the sphere's).
            if !i
                .volume
                .is_some_and(|v| v.holds_sphere(i.protected_radius_m))
            {
                self.cones.push(cone);
            }
        }
        // A canonical order, so that the walk (whose last digits can depend
        // on the order it meets the cones in) gives one answer for every
        // order of the intruders.
        self.order = (0..self.cones.len() as u8).collect();
        // Insertion sort: few cones, and the first key nearly always decides.
        for i in 1..self.order.len() {
            let mut j = i;
            while j > 0
                && canonical(
                    &self.cones[self.order[j - 1] as usize],
                    &self.cones[self.order[j] as usize],
                )
                .is_gt()
            {
                self.order.swap(j - 1, j);
                j -= 1;
            }
        }
        let v0 = own.frame.x * own.v_n.length();
        for &i in &self.order {
            let c = &self.cones[i as usize];
            let b = blocks(c, v0);
            self.at_zero.push(if b {
                self.leads.len() as u8
            } else {
                NOT_A_LEAD
            });
            if b {
                self.leads.push(Lead {
                    margin: c.margin(v0),
                    gradient: margin_gradient(c, v0),
                    circles: ConeOnCircles::new(c, own.frame.x, own.v_n.length()),
                });
            }
        }
        Ok(())
    }

    /// How many cones.
    pub(crate) fn len(&self) -> usize {
        self.cones.len()
    }

    /// The cones in the canonical order.
    pub(crate) fn iter(&self) -> impl Iterator<Item = &VoCone> {
        self.order.iter().map(|&i| &self.cones[i as usize])
    }

    /// Whether the `k`-th cone (canonical order) blocks α = 0.
    pub(crate) fn at_zero(&self, k: usize) -> bool {
        self.at_zero[k] != NOT_A_LEAD
    }

    /// The `k`-th cone's (canonical order) [`Lead`], if it blocks α = 0.
    pub(crate) fn lead_of(&self, k: usize) -> Option<&Lead> {
        self.leads.get(self.at_zero[k] as usize)
    }

    /// The cones that block α = 0, in the canonical order.
    pub(crate) fn leads(&self) -> &[Lead] {
        &self.leads
    }

    /// First-order estimates of the first free |α| of the two half-planes
    /// of `plane`, (α > 0, α < 0), rad: the largest, over the cones that
    /// block α = 0, of margin / rate of decrease along the plane (∞ where
    /// it grows). They only order the search.
    pub(crate) fn estimates(&self, plane: &AvoidancePlane, speed: f64) -> (f64, f64) {
        self.leads
            .iter()
            .fold((0.0, 0.0), |(up, down): (f64, f64), l| {
                (
                    up.max(l.estimate(plane, speed, 1.0)),
                    down.max(l.estimate(plane, speed, -1.0)),
                )
            })
    }

    /// Whether some cone holds `v` beyond the boundary's tolerance
    /// ([`blocks`]: the same test as the walk's and the arcs' ends').
    pub(crate) fn blocks(&self, v: DVec3) -> bool {
        self.iter().any(|c| blocks(c, v))
    }

    /// Time to the first conflict at velocity `v`, s (∞ if none).
    pub(crate) fn time_to_conflict(&self, v: DVec3) -> f64 {
        self.iter()
            .map(|c| hit_time(c, v))
            .fold(f64::INFINITY, f64::min)
    }
}

/// In [`Cones::at_zero`]: the cone does not block α = 0.
const NOT_A_LEAD: u8 = u8::MAX;

impl Lead {
    /// A first-order estimate of where this cone stops blocking the
    /// half-plane `dir` (±1) of `plane`: margin / rate of decrease, rad
    /// (∞ where the margin grows).
    pub(crate) fn estimate(&self, plane: &AvoidancePlane, speed: f64, dir: f64) -> f64 {
        let rate = -dir * speed * self.gradient.dot(plane.y);
        if rate > 0.0 {
            self.margin / rate
        } else {
            f64::INFINITY
        }
    }
}

/// The canonical order of two cones: by the intruder's relative position,
/// then its velocity, then its radius (a total order on the bits).
fn canonical(a: &VoCone, b: &VoCone) -> core::cmp::Ordering {
    let key = |c: &VoCone| {
        let (r, o) = (c.relative_position_m, c.apex_m_s);
        [r.x, r.y, r.z, o.x, o.y, o.z, c.protected_radius_m]
    };
    let (ka, kb) = (key(a), key(b));
    ka.iter()
        .zip(kb.iter())
        .map(|(x, y)| x.total_cmp(y))
        .find(|o| o.is_ne())
        .unwrap_or(core::cmp::Ordering::Equal)
}

/// The gradient of [`VoCone::margin`] (sine form) with respect to the
/// velocity at `v`: `sin η k̂ − cos η ŵ⊥`, w⊥ the part of v − O across the
/// axis (dimensionless).
pub(crate) fn margin_gradient(c: &VoCone, v: DVec3) -> DVec3 {
    let w = v - c.apex_m_s;
    let across = w - c.axis * w.dot(c.axis);
    c.axis * c.sin_half_angle - across.normalize_or_zero() * c.cos_half_angle
}

/// First time the UAV at `v` touches `c`'s sphere: the smaller root of
/// ‖r + w t‖² = r_ps² with r the UAV-from-obstacle position, w = v − v_OBS.
fn hit_time(c: &VoCone, v: DVec3) -> f64 {
    let r = -c.relative_position_m;
    let w = v - c.apex_m_s;
    let (a, b) = (w.length_squared(), r.dot(w));
    let cc = r.length_squared() - c.protected_radius_m * c.protected_radius_m;
    let disc = b * b - a * cc;
    if !(a > 0.0) || b >= 0.0 || disc < 0.0 {
        return f64::INFINITY;
    }
    ((-b - disc.sqrt()) / a).max(0.0)
}
