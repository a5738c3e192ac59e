//! What the guidance sees and says: the UAV's kinematic state, an
//! obstacle's state, and one step's command with the plane it chose.

use crate::mode::ModeReason;
use crate::task::{TaskFrame, TaskOutput};
use glam::{DQuat, DVec3};
use quatvo_geometry::{AvoidOutcome, AvoidanceCase, ConicShape, PlaneSource};

/// What the guidance may know of the UAV: kinematics only, never the plant
/// (n-frame, NED).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicState {
    /// Position p^n, m.
    pub p_n: DVec3,
    /// Velocity v^n, m/s.
    pub v_n: DVec3,
    /// Attitude q_nb (body FRD to n).
    pub q_nb: DQuat,
}

impl KinematicState {
    /// The velocity in the body frame, v^b = q_nb⁻¹ v^n, m/s.
    #[must_use]
    pub fn v_b(&self) -> DVec3 {
        self.q_nb.inverse() * self.v_n
    }
}

/// An obstacle as the guidance sees it at one instant (Assumption 3: exact
/// by default), n-frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleState {
    /// Position p_OBS^n, m.
    pub p_n: DVec3,
    /// Velocity v_OBS^n, m/s.
    pub v_n: DVec3,
    /// Whether it is another UAV running this guidance (it may then take
    /// its share of the avoidance, [`Responsibility`](crate::Responsibility)).
    pub cooperative: bool,
    /// Its own protected radius, m (`None`: the configuration's r_ps).
    pub protected_radius_m: Option<f64>,
    /// How far its true position may be from `p_n`, m, at the sensor's
    /// stated confidence (0 for an exact state): the protected volume
    /// grows by this much against it (`[sensing] buffer_sigmas`).
    pub uncertainty_m: f64,
    /// Its track's turn rate, rad/s, positive to the right (clockwise seen
    /// from above); 0 for a straight or unknown one. Used under
    /// [`crate::Intent::Turn`].
    pub turn_rate_rad_s: f64,
    /// Its track's climb-rate change, m/s² (positive: the climb rate
    /// grows, or a descent slows); 0 for a steady or unknown one. Used
    /// under [`crate::Intent::Turn`] (D60).
    pub climb_accel_m_s2: f64,
}

impl ObstacleState {
    /// A non-cooperative obstacle at `p_n` with velocity `v_n`, seen
    /// exactly (Assumption 3), flying straight, with the configuration's
    /// r_ps.
    #[must_use]
    pub fn exact(p_n: DVec3, v_n: DVec3) -> Self {
        Self {
            p_n,
            v_n,
            cooperative: false,
            protected_radius_m: None,
            uncertainty_m: 0.0,
            turn_rate_rad_s: 0.0,
            climb_accel_m_s2: 0.0,
        }
    }
}

/// The plane the avoidance velocity came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneChoice {
    /// δ, rad.
    pub delta_rad: f64,
    /// α, rad.
    pub alpha_rad: f64,
    /// Fig. 5 case (one obstacle; `Clear` also when the union is clear).
    pub case: Option<AvoidanceCase>,
    /// Section shape (one obstacle).
    pub shape: Option<ConicShape>,
    /// Which step of the selection chose it (configured or refined planes,
    /// or least bad).
    pub source: Option<PlaneSource>,
    /// The outcome of the several-obstacle decision, if it was one.
    pub outcome: Option<AvoidOutcome>,
}

/// What one guidance step decided, and why (Algorithm 1, lines 4–21).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidanceCommand {
    /// Time, s.
    pub t_s: f64,
    /// The mode flag Y: avoidance on.
    pub avoiding: bool,
    /// Why the mode is what it is.
    pub reason: ModeReason,
    /// The obstacle acted on (index into the obstacle list), if any is near.
    pub obstacle: Option<usize>,
    /// Its separation, m.
    pub distance_m: Option<f64>,
    /// Its λ, rad.
    pub lambda_rad: Option<f64>,
    /// The UAV is inside the protected sphere (no VO cone exists); the last
    /// avoidance velocity is kept.
    pub in_conflict: bool,
    /// When the current avoidance began (t₀ of eq. 25), s.
    pub avoidance_started_s: Option<f64>,
    /// v_avo, n-frame, m/s (while avoiding).
    pub v_avo_n: Option<DVec3>,
    /// p_avo, n-frame, m (while avoiding).
    pub p_avo_n: Option<DVec3>,
    /// The plane used (while avoiding and a cone exists).
    pub plane: Option<PlaneChoice>,
    /// The desired frame d at `t_s`: q_nd and ω_nd^d (eq. 39).
    pub desired: TaskFrame,
    /// Task 1's output, q_ne and ω_ne^e.
    pub destination: TaskOutput,
    /// Task 2's output, q_ea and ω_ea^a (identity when not avoiding).
    pub avoidance: TaskOutput,
}
