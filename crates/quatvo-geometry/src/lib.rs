//! `quatvo-geometry`: the pure geometry of the paper's §3, usable on its own.
//!
//! **Owns:** the VO cone (eqs. 10–11, 13) and membership (eq. 14, and eq. 10
//! by parry3d-f64 ray cast; finite-horizon variant for Definition 1), the
//! s-frame and avoidance planes (eq. 16), conic sections and their shape
//! (eqs. 12, 17–19), avoidance velocities in a plane (eqs. 22–23, Fig. 5),
//! plane selection (Algorithm 1, lines 7–15), one decision against several
//! intruders over the union of their VOs ([`avoid`]), the exact VO of a
//! vertical cylinder or of DO-365 well clear ([`VolumeVo`]), a floor no
//! candidate may reach within a horizon ([`Floor`]) and the safe-distance
//! bound (eq. 24).
//!
//! **Knows nothing about:** aircraft, attitude dynamics, time stepping,
//! files.
//!
//! **Invariants:**
//! - Everything is velocity-space or position-space geometry in the n-frame
//!   (NED): positions in m, velocities in m/s, angles in rad.
//! - Plain `Copy` data in and out; nothing allocates per call (parry3d-f64
//!   is used only for allocation-free ray casts).
//! - Degenerate input (UAV inside the sphere, zero speed, non-finite
//!   numbers, coordinates beyond [`MAX_COORDINATE`]) gets a typed
//!   [`GeometryError`]; no result is ever NaN.
//! - The plane convention is eq. 16's (see [`plane`]); eq. 19 uses the
//!   absolute cosine, so the normal's sign never matters.
//!
//! The main entry point is [`avoid`]: one decision against every intruder.
//!
//! ```
//! use glam::DVec3;
//! use quatvo_geometry::{AvoidConfig, Intruder, Ownship, avoid};
//!
//! // North at 40 m/s; an intruder 1 km ahead, coming head-on at 40 m/s.
//! let own = Ownship::new(DVec3::ZERO, DVec3::new(40.0, 0.0, 0.0))?;
//! let head_on = Intruder {
//!     p_n: DVec3::new(1000.0, 0.0, 0.0),
//!     v_n: DVec3::new(-40.0, 0.0, 0.0),
//!     protected_radius_m: 100.0,
//!     volume: None,
//! };
//! let a = avoid(&own, &[head_on], &AvoidConfig::default())?;
//! // The relative velocity v(α) − v_OBS turns by α/2, so it leaves the VO
//! // (half-angle η = asin(100/1000)) at α = 2η ≈ 11.48°, at the same speed.
//! assert!((a.alpha_rad.abs() - 2.0 * 0.1f64.asin()).abs() < 1e-9);
//! assert!((a.velocity_n.length() - 40.0).abs() < 1e-9);
//! # Ok::<(), quatvo_geometry::GeometryError>(())
//! ```

pub mod arcs;
mod avoid;
mod bernstein;
mod bound;
mod circles;
mod cone;
mod cones;
mod cover;
mod error;
mod exit;
mod floor;
pub mod plane;
mod poly;
mod search;
mod section;
mod select;
mod union;
mod velocity;
mod volume;

pub use arcs::{ARC_CAPACITY, ArcSet};
pub use avoid::{AvoidConfig, AvoidOutcome, Avoidance, LEAST_BAD_STEP_RAD, avoid, avoid_if_free};
pub use bound::{SafeDistanceBound, safe_distance_bound};
pub use cone::VoCone;
pub use cones::{Intruder, MAX_INTRUDERS, Ownship, TIE_RAD};
pub use error::{GeometryError, MAX_COORDINATE};
pub use floor::Floor;
pub use plane::{AvoidancePlane, PAPER_PLANES_RAD, REFINED_PLANES_RAD, SFrame};
pub use search::MAX_PLANES;
pub use section::{ConicSection, ConicShape, classify, section_point};
pub use select::{PlaneSource, Selection, select_avoidance};
pub use velocity::{AvoidanceCase, PlaneSolution, blocked_arcs, solve_plane};
pub use volume::{ProtectedCylinder, VolumeVo};
