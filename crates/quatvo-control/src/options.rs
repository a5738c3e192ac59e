//! Where the printed laws are not well-posed, and what quatvo does instead.
//! Each switch has the printed behaviour as its `false`/as-printed value, so
//! the difference can be shown (docs/deviations.md).

/// Options of the §5 laws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawOptions {
    /// Relative degree of the s-frame (eqs. 47–48). ω_bs depends on α̇ and β̇,
    /// hence on ω̇_nb: differentiating the whole ω_ref numerically feeds q̇
    /// back into the law within one control step (a limit cycle whose
    /// frequency follows the control rate). `true` (quatvo) leaves ω_bs out
    /// of the differenced part of ω_ref; `false` differences all of ω_ref as
    /// printed.
    pub omega_bs_feedforward_only: bool,
    /// Double cover: q_ds and −q_ds are the same attitude, but
    /// q* = [1, 0] − q_ds is not. `true` (quatvo) keeps q_ds in the
    /// hemisphere η ≥ 0, with hysteresis, so the law turns the short way;
    /// `false` uses q_ds as computed.
    pub hemisphere: bool,
    /// Low-pass time constant applied to the differenced ω̇_ref, s (0 = none,
    /// as printed). The command steps every guidance period τ; unfiltered,
    /// each step becomes a torque spike.
    pub w_ref_dot_filter_s: f64,
    /// Speed law: stop integrating x₁ = ∫(v − v_d) while the thrust is
    /// saturated and the error would drive it further into the limit
    /// (conditional integration). `false`: always integrate, as printed.
    pub anti_windup: bool,
    /// Speed law: eq. 44 divides by v_x^b; below this body-axis speed (m/s)
    /// the divisor is held at this value.
    pub min_vx_m_s: f64,
}

impl LawOptions {
    /// quatvo's well-posed variant (the default).
    pub const QUATVO: Self = Self {
        omega_bs_feedforward_only: true,
        hemisphere: true,
        w_ref_dot_filter_s: 0.05,
        anti_windup: true,
        min_vx_m_s: 1.0,
    };

    /// The laws as printed (only the v_x guard is kept: without it eq. 44
    /// divides by zero).
    pub const AS_PRINTED: Self = Self {
        omega_bs_feedforward_only: false,
        hemisphere: false,
        w_ref_dot_filter_s: 0.0,
        anti_windup: false,
        min_vx_m_s: 1.0,
    };
}

impl Default for LawOptions {
    fn default() -> Self {
        Self::QUATVO
    }
}
