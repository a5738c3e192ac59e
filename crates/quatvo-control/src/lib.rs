//! `quatvo-control`: the paper's §5 control laws.
//!
//! **Owns:** the backstepping speed law of eqs. 40–44 ([`SpeedLaw`], thrust
//! T_x) and the sliding-mode attitude law of eqs. 46–51 ([`AttitudeLaw`],
//! surface deflections u₂ through A⁻¹), with the options that choose between
//! the printed laws and quatvo's well-posed variants ([`LawOptions`]).
//!
//! **Knows nothing about:** guidance, obstacles, scenarios, files. It never
//! depends on `quatvo-guidance`: the desired attitude arrives as plain data
//! ([`AttitudeTarget`]).
//!
//! **Invariants:**
//! - The laws use the plant's own model functions (`quatvo-dynamics`:
//!   F_ag, M_at, A(V), the state derivative), so the controller's model is the
//!   plant's.
//! - Commands are clipped to the aircraft's limits before they leave
//!   (thrust to [0, T_max], surfaces to ±δ_max) and are always finite: a
//!   non-finite input is an error.
//! - Frames: b is body FRD, s the velocity frame (x along v^b, built from b
//!   by the shortest arc, §2.1), d the desired frame. `q_ds` takes s-frame
//!   vectors into d.

mod attitude;
mod error;
mod options;
mod speed;

pub use attitude::{AttitudeLaw, AttitudeOutput, AttitudeTarget, velocity_frame};
pub use error::{ControlError, MAX_GAIN, MAX_SPEED_M_S};
pub use options::LawOptions;
pub use speed::{SpeedLaw, SpeedOutput};
