//! `quatvo-math`: the quaternion and frame layer of quatvo.
//!
//! **Owns:** the skew matrix S(v) and its pseudo-inverse S†(v) (§2.1, eqs. 33
//! and 38), the rotation matrix of eq. 1, the paper's product matrix M(q)
//! (§2.1), shortest-arc quaternions (eqs. 27–28 and 35–36), quaternion
//! kinematics, the attitude-error matrix D_q (eqs. 47–52), the Rz·Ry cone
//! rotation of eq. 13, aerodynamic angles (α, β), Euler angles for reports,
//! the range checks every layer validates its parameters with
//! ([`require`]), and (feature `serde`) fixed-length arrays that refuse
//! extra elements when read (`exact`).
//!
//! **Knows nothing about:** aircraft, obstacles, time stepping, files.
//!
//! **Invariants:**
//! - f64 throughout; glam's `DVec3`/`DQuat`/`DMat3` are the only vector types.
//! - Quaternions are Hamilton quaternions, `q ⊗ p` is glam's `q * p`, and a
//!   quaternion named `q_xy` rotates y-frame coordinates into x-frame
//!   coordinates: `v_x = q_xy * v_y`. Hence `q_xz = q_xy * q_yz`.
//! - Documents and files write quaternions scalar first, `[q0 q1 q2 q3]`;
//!   glam stores them `(x, y, z, w)`. Use [`quat_from_scalar_first`] and
//!   [`quat_to_scalar_first`] at the edges.
//! - Every function is pure, allocation-free and total: degenerate input
//!   (zero-length vectors, anti-parallel vectors, zero speed) gets a
//!   documented result or a typed error, never NaN and never a panic.

mod aero_angles;
mod angle;
mod arc;
mod error_kinematics;
#[cfg(feature = "serde")]
pub mod exact;
pub mod require;
mod rotation;
mod skew;

pub use aero_angles::{AeroAngles, EulerZyx, aero_angles, euler_zyx, roll_zyx_rad};
pub use angle::wrap_pi;
pub use arc::{ArcError, shortest_arc, shortest_arc_from_x};
pub use error_kinematics::{Mat4x3, attitude_error, attitude_error_matrix, quat_derivative};
pub use rotation::{
    cone_frame, product_matrix, product_matrix_as_printed, quat_from_scalar_first,
    quat_to_scalar_first, rotation_angle, rotation_matrix_eq1,
};
pub use skew::{skew, skew_pinv};

pub use glam::{DMat3, DMat4, DQuat, DVec3, DVec4};
