//! The sliding-mode attitude law of eqs. 46–51: align the velocity frame s
//! with the desired frame d using the surfaces.

use crate::error::{ControlError, gain};
use crate::options::LawOptions;
use glam::{DQuat, DVec3, DVec4};
use quatvo_dynamics::{AircraftModel, AircraftState, Controls, derivative};
use quatvo_math::require::Param;
use quatvo_math::{attitude_error, attitude_error_matrix, rotation_angle, shortest_arc_from_x};

/// What the guidance asks of the attitude loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeTarget {
    /// q_nd: desired-frame vectors into n (eq. 39).
    pub q_nd: DQuat,
    /// ω_nd^d: the desired frame's rate relative to n, in d, rad/s (eq. 39).
    pub w_nd_d: DVec3,
}

/// `q_bs`: the velocity frame s in body coordinates (s-vectors into b), the
/// shortest arc taking x_b onto v^b (§2.1). Identity at zero speed.
#[must_use]
pub fn velocity_frame(v_b: DVec3) -> DQuat {
    shortest_arc_from_x(v_b).unwrap_or(DQuat::IDENTITY)
}

/// One evaluation of the attitude law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeOutput {
    /// Surface command `[δa, δe, δr]` after clipping to ±δ_max, rad.
    pub surfaces_rad: DVec3,
    /// Eq. 51 before clipping, rad.
    pub surfaces_unclipped_rad: DVec3,
    /// q_ds = q_dn ⊗ q_nb ⊗ q_bs (after the hemisphere choice, if on).
    pub q_ds: DQuat,
    /// q* = [1, 0] − q_ds, scalar first.
    pub q_star: DVec4,
    /// Attitude error angle of q_ds, rad, in [0, π].
    pub error_angle_rad: f64,
    /// Sliding variable s = ω_nb − ω_ref, body frame, rad/s (eq. 46): the
    /// rate error.
    pub s_b: DVec3,
    /// ω_ref, body frame, rad/s (eq. 47).
    pub w_ref_b: DVec3,
    /// ω_bs, body frame, rad/s: the velocity frame's rate relative to b.
    pub w_bs_b: DVec3,
}

/// Eqs. 46–51 with gains κ₁, κ₂ > 0 and K_s = diag(ks) positive-definite.
///
/// `ω_ref = ω_nd − ω_bs − κ₁ R_s^b D_qᵀ q*` (eq. 47), `s = ω_nb − ω_ref`
/// (eq. 46) and `u₂ = A⁻¹(S(ω)Jω − M_at + J ω̇_ref − κ₂ R_s^b D_qᵀ q* − K_s s)`
/// (eq. 51), with `D_qᵀ q* = ε/2` (quatvo-math's D_q). ω̇_ref is a
/// first difference over the control period; see [`LawOptions`] for what
/// is differenced and filtered.
#[derive(Clone, Debug, PartialEq)]
pub struct AttitudeLaw {
    /// κ₁ > 0, 1/s.
    pub kappa1: f64,
    /// κ₂ > 0.
    pub kappa2: f64,
    /// Diagonal of K_s, each > 0.
    pub ks: DVec3,
    /// Options.
    pub options: LawOptions,
    prev_part: Option<DVec3>,
    w_ref_dot: DVec3,
    sign: f64,
}

impl AttitudeLaw {
    /// A law with the given gains.
    pub fn new(
        kappa1: f64,
        kappa2: f64,
        ks: DVec3,
        options: LawOptions,
    ) -> Result<Self, ControlError> {
        gain(Param::new("kappa1", "control.kappa1"), kappa1)?;
        gain(Param::new("kappa2", "control.kappa2"), kappa2)?;
        for k in ks.to_array() {
            gain(Param::new("ks", "control.ks"), k)?;
        }
        quatvo_math::require::non_negative(options.w_ref_dot_filter_s).map_err(|violation| {
            ControlError::InvalidParameter {
                param: Param::new("w_ref_dot_filter_s", "control.variant"),
                violation,
            }
        })?;
        Ok(Self {
            kappa1,
            kappa2,
            ks,
            options,
            prev_part: None,
            w_ref_dot: DVec3::ZERO,
            sign: 1.0,
        })
    }

    /// The surface command for `state` tracking `target`. `thrust_n` is the
    /// thrust being applied (it enters v̇^b, hence ω_bs); `dt_s` is the
    /// control period.
    pub fn update(
        &mut self,
        model: &AircraftModel,
        state: &AircraftState,
        thrust_n: f64,
        prev_surfaces_rad: DVec3,
        target: &AttitudeTarget,
        dt_s: f64,
    ) -> Result<AttitudeOutput, ControlError> {
        if state.first_non_finite().is_some() {
            return Err(ControlError::NonFinite { name: "state" });
        }
        if !target.q_nd.is_finite() || !target.w_nd_d.is_finite() {
            return Err(ControlError::NonFinite {
                name: "attitude target",
            });
        }
        let q_bs = velocity_frame(state.v_b);
        let q_ns = state.q_nb * q_bs;
        let mut q_ds = (target.q_nd.inverse() * q_ns).normalize();
        if self.options.hemisphere {
            // Keep η ≥ 0, flipping only past a small margin so the choice
            // does not chatter near η = 0.
            if self.sign * q_ds.w < -0.05 {
                self.sign = -self.sign;
            }
            q_ds *= self.sign;
        }
        let q_star = attitude_error(q_ds);
        let e_s = attitude_error_matrix(q_ds).transpose_mul_vec4(q_star);
        let e_b = q_bs * e_s;
        let w_nd_b = state.q_nb.inverse() * (target.q_nd * target.w_nd_d);
        // ω_bs: the rate of the velocity direction in the body, from the
        // model's own v̇^b.
        let v2 = state.v_b.length_squared();
        let w_bs_b = if v2 > 0.0 {
            let u = Controls {
                thrust_n,
                surfaces_rad: prev_surfaces_rad,
            };
            let vdot = derivative(model, state, &u).v_b;
            state.v_b.cross(vdot) / v2
        } else {
            DVec3::ZERO
        };
        let w_ref_b = w_nd_b - w_bs_b - e_b * self.kappa1;
        let part = if self.options.omega_bs_feedforward_only {
            w_nd_b - e_b * self.kappa1
        } else {
            w_ref_b
        };
        if let Some(prev) = self.prev_part
            && dt_s > 0.0
        {
            let raw = (part - prev) / dt_s;
            let tf = self.options.w_ref_dot_filter_s;
            self.w_ref_dot = if tf > 0.0 {
                self.w_ref_dot + (raw - self.w_ref_dot) * (dt_s / (tf + dt_s))
            } else {
                raw
            };
        }
        self.prev_part = Some(part);
        let s_b = state.w_b - w_ref_b;
        let j = model.inertia();
        let rhs = state.w_b.cross(j * state.w_b) - model.moment_at_b(state.w_b, state.v_b)
            + j * self.w_ref_dot
            - e_b * self.kappa2
            - s_b * self.ks;
        let a = model.control_effectiveness(state.v_b);
        let det = a.determinant();
        let unclipped = if det.abs() > 1e-12 {
            a.inverse() * rhs
        } else {
            DVec3::ZERO
        };
        let d = model.params.limits.max_deflection_rad;
        Ok(AttitudeOutput {
            surfaces_rad: unclipped.clamp(DVec3::splat(-d), DVec3::splat(d)),
            surfaces_unclipped_rad: unclipped,
            q_ds,
            q_star,
            error_angle_rad: rotation_angle(q_ds),
            s_b,
            w_ref_b,
            w_bs_b,
        })
    }
}
