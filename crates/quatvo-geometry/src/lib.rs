//! `quatvo-geometry`: the pure geometry of the paper's §3, usable on its own.
//!
//! **Owns:** the VO cone (eqs. 10–11, 13) and membership (eq. 14, and eq. 10
//! by parry3d-f64 ray cast; finite-horizon variant for Definition 1), the
//! s-frame and avoidance planes (eq. 16), conic sections and their shape
//! (eqs. 12, 17–19), avoidance velocities in a plane (eqs. 22–23, Fig. 5),
//! plane selection (Algorithm 1, lines 7–15) and the safe-distance bound
//! (eq. 24).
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

pub mod arcs;
mod bound;
mod cone;
mod error;
pub mod plane;
mod poly;
mod section;
mod select;
mod velocity;

pub use arcs::{ARC_CAPACITY, ArcSet};
pub use bound::{SafeDistanceBound, safe_distance_bound};
pub use cone::VoCone;
pub use error::{GeometryError, MAX_COORDINATE};
pub use plane::{AvoidancePlane, SFrame};
pub use section::{ConicSection, ConicShape, classify, section_point};
pub use select::{PAPER_PLANES_RAD, PlaneSource, REFINED_PLANES_RAD, Selection, select_avoidance};
pub use velocity::{AvoidanceCase, PlaneSolution, blocked_arcs, solve_plane};
