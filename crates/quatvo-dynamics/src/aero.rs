//! The aircraft model functions of eqs. 3–4: F_ag(v^b), M_at(ω, v) and the
//! control-effectiveness matrix A(V). The plant and the control laws call the
//! same functions, so the controller's model is the plant's model.
//!
//! Model structure: Beard & McLain, *Small Unmanned Aircraft* (2012), §4.2,
//! with lift blended into flat-plate lift past stall (their eq. 4.10), drag
//! from the polar `C_D = C_D0 + C_Dα|α| + C_L²/(π e AR)`, and, as the paper's
//! structure asks, forces that depend on the velocity only and surfaces that
//! act only through `A(V)·u₂` (unless `control_forces` is set).
//! Frames: body FRD; α = atan2(w, u), β = asin(v/V).

use crate::params::AircraftParams;
use glam::{DMat3, DQuat, DVec3};
use quatvo_math::aero_angles;

/// Switches for tests and what-ifs. The default is the full model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelOptions {
    /// Aerodynamic forces and moments on (off: a rigid body in vacuum).
    pub aerodynamics: bool,
    /// Gravity on.
    pub gravity: bool,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            aerodynamics: true,
            gravity: true,
        }
    }
}

/// A validated aircraft with the quantities the equations of motion need
/// precomputed (J⁻¹, the induced-drag factor).
#[derive(Clone, Debug, PartialEq)]
pub struct AircraftModel {
    /// The parameters as loaded.
    pub params: AircraftParams,
    /// Switches.
    pub options: ModelOptions,
    inertia: DMat3,
    inertia_inv: DMat3,
    induced_drag_factor: f64,
    exp_m_alpha0: f64,
    inv_mass: f64,
    /// C_L,max over 0 ≤ α ≤ 45° (see [`Self::manoeuvre_limits`]).
    c_lift_max: f64,
}

impl AircraftModel {
    /// Builds the model. `params` must have passed
    /// [`AircraftParams::validate`] (every loader does that).
    #[must_use]
    pub fn new(params: AircraftParams) -> Self {
        let inertia = params.mass.inertia();
        let g = &params.geometry;
        let aspect_ratio = g.span_m * g.span_m / g.wing_area_m2;
        let induced_drag_factor =
            1.0 / (std::f64::consts::PI * params.aero.oswald_efficiency * aspect_ratio);
        let exp_m_alpha0 = (params.aero.stall_blend_per_rad * params.aero.stall_alpha_rad).exp();
        let mut model = Self {
            inv_mass: 1.0 / params.mass.mass_kg,
            params,
            options: ModelOptions::default(),
            inertia,
            inertia_inv: inertia.inverse(),
            induced_drag_factor,
            exp_m_alpha0,
            c_lift_max: f64::NAN,
        };
        model.c_lift_max = model.scan_c_lift_max();
        model
    }

    /// C_L,max: the largest C_L(α) of the lift model over 0 ≤ α ≤ 45°, by
    /// a scan every 0.01° (made once, by [`Self::new`]).
    fn scan_c_lift_max(&self) -> f64 {
        (0..=4500)
            .map(|k| self.lift_coefficient((k as f64 * 0.01).to_radians()))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// C_L,max of the lift model (the scan of [`Self::manoeuvre_limits`]).
    #[must_use]
    pub fn c_lift_max(&self) -> f64 {
        self.c_lift_max
    }

    /// The same model with other switches.
    #[must_use]
    pub fn with_options(mut self, options: ModelOptions) -> Self {
        self.options = options;
        self
    }

    /// Mass m, kg.
    #[inline]
    #[must_use]
    pub fn mass_kg(&self) -> f64 {
        self.params.mass.mass_kg
    }

    /// 1/m, 1/kg.
    #[inline]
    #[must_use]
    pub fn inv_mass(&self) -> f64 {
        self.inv_mass
    }

    /// Inertia J, body frame, kg·m².
    #[inline]
    #[must_use]
    pub fn inertia(&self) -> DMat3 {
        self.inertia
    }

    /// J⁻¹, body frame, 1/(kg·m²).
    #[inline]
    #[must_use]
    pub fn inertia_inv(&self) -> DMat3 {
        self.inertia_inv
    }

    /// Dynamic pressure `½ρV²`, Pa, for body velocity `v_b` in m/s.
    #[inline]
    #[must_use]
    pub fn dynamic_pressure(&self, v_b: DVec3) -> f64 {
        0.5 * self.params.environment.air_density_kg_m3 * v_b.length_squared()
    }

    /// Lift coefficient C_L(α): linear below stall, blended into flat-plate
    /// lift `2 sign(α) sin²α cosα` above it (Beard & McLain eqs. 4.9–4.10).
    #[inline]
    #[must_use]
    pub fn lift_coefficient(&self, alpha_rad: f64) -> f64 {
        let (s, c) = alpha_rad.sin_cos();
        self.lift_coefficient_sc(alpha_rad, s, c)
    }

    /// [`Self::lift_coefficient`] with sin α and cos α already known.
    #[inline]
    fn lift_coefficient_sc(&self, alpha_rad: f64, sin_alpha: f64, cos_alpha: f64) -> f64 {
        let a = &self.params.aero;
        let m = a.stall_blend_per_rad;
        // σ = (1 + e⁻ᴹ⁽ᵅ⁻ᵅ⁰⁾ + eᴹ⁽ᵅ⁺ᵅ⁰⁾)/((1 + e⁻ᴹ⁽ᵅ⁻ᵅ⁰⁾)(1 + eᴹ⁽ᵅ⁺ᵅ⁰⁾))
        //   = σa + σb − σa·σb with σa = 1/(1 + e⁻ᴹ⁽ᵅ⁻ᵅ⁰⁾), σb = 1/(1 + eᴹ⁽ᵅ⁺ᵅ⁰⁾),
        // which stays finite when an exponential overflows. Both exponentials
        // come from one: e^{Mα} and the precomputed e^{Mα₀} (validation keeps
        // M ≤ 200, so neither factor overflows on its own).
        let e = (m * alpha_rad).exp();
        let c = self.exp_m_alpha0;
        // σa + σb − σa·σb over one common denominator (one division), while
        // e²·C cannot overflow; the two-term form otherwise.
        let sigma = if e < 1e100 {
            (e + c + e * e * c) / ((e + c) * (1.0 + e * c))
        } else {
            let ea = e / (e + c);
            let eb = 1.0 / (1.0 + e * c);
            ea + eb - ea * eb
        };
        let flat_plate = 2.0 * alpha_rad.signum() * sin_alpha * sin_alpha * cos_alpha;
        (1.0 - sigma) * (a.c_lift_0 + a.c_lift_alpha * alpha_rad) + sigma * flat_plate
    }

    /// Drag coefficient C_D(α) = C_D0 + C_Dα|α| + (C_L0 + C_Lα α)²/(π e AR).
    #[must_use]
    pub fn drag_coefficient(&self, alpha_rad: f64) -> f64 {
        let a = &self.params.aero;
        let cl_lin = a.c_lift_0 + a.c_lift_alpha * alpha_rad;
        a.c_drag_0 + a.c_drag_alpha * alpha_rad.abs() + self.induced_drag_factor * cl_lin * cl_lin
    }

    /// Gravity in the body frame, `m · R_n^b [0, 0, g]`, N.
    #[inline]
    #[must_use]
    pub fn gravity_force_b(&self, q_nb: DQuat) -> DVec3 {
        if !self.options.gravity {
            return DVec3::ZERO;
        }
        // R_n^b ẑ, the third row of R(q_nb), written out (q_nb is unit).
        let (w, x, y, z) = (q_nb.w, q_nb.x, q_nb.y, q_nb.z);
        let down_b = DVec3::new(
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            w * w - x * x - y * y + z * z,
        );
        down_b * (self.mass_kg() * self.params.environment.gravity_m_s2)
    }

    /// The quantities every aerodynamic term of one evaluation shares, for
    /// body velocity `v_b` (m/s): α, β, airspeed, q̄S and ¼ρVS.
    #[inline]
    #[must_use]
    pub fn aero_point(&self, v_b: DVec3) -> AeroPoint {
        let angles = aero_angles(v_b);
        // sin α and cos α straight from the velocity: no trigonometry.
        let uw = (v_b.x * v_b.x + v_b.z * v_b.z).sqrt();
        let (sin_alpha, cos_alpha) = if uw > 0.0 {
            let inv = 1.0 / uw;
            (v_b.z * inv, v_b.x * inv)
        } else {
            (0.0, 1.0)
        };
        let rho = self.params.environment.air_density_kg_m3;
        let s = self.params.geometry.wing_area_m2;
        AeroPoint {
            angles,
            qbar_s: 0.5 * rho * v_b.length_squared() * s,
            quarter_rho_v_s: 0.25 * rho * angles.airspeed_m_s * s,
            sin_alpha,
            cos_alpha,
        }
    }

    /// Aerodynamic force (lift, drag, side force) in the body frame, N, for
    /// body velocity `v_b` (m/s). Depends on the velocity only.
    #[inline]
    #[must_use]
    pub fn aero_force_b(&self, v_b: DVec3) -> DVec3 {
        self.aero_force_at(&self.aero_point(v_b))
    }

    /// [`Self::aero_force_b`] at a precomputed [`AeroPoint`].
    #[must_use]
    pub fn aero_force_at(&self, pt: &AeroPoint) -> DVec3 {
        if !self.options.aerodynamics {
            return DVec3::ZERO;
        }
        let alpha = pt.angles.alpha_rad;
        let lift = pt.qbar_s * self.lift_coefficient_sc(alpha, pt.sin_alpha, pt.cos_alpha);
        let drag = pt.qbar_s * self.drag_coefficient(alpha);
        let a = &self.params.aero;
        let side = pt.qbar_s * (a.c_y_0 + a.c_y_beta * pt.angles.beta_rad);
        pt.stability_to_body(lift, drag, side)
    }

    /// F_ag^b of eq. 3: aerodynamic force plus gravity, body frame, N.
    #[inline]
    #[must_use]
    pub fn force_ag_b(&self, v_b: DVec3, q_nb: DQuat) -> DVec3 {
        self.aero_force_b(v_b) + self.gravity_force_b(q_nb)
    }

    /// The surfaces' own forces (body frame, N) for deflections
    /// `u2 = [δa, δe, δr]` in rad; zero unless `aero.control_forces` is set.
    #[inline]
    #[must_use]
    pub fn control_force_b(&self, v_b: DVec3, u2: DVec3) -> DVec3 {
        self.control_force_at(&self.aero_point(v_b), u2)
    }

    /// [`Self::control_force_b`] at a precomputed [`AeroPoint`].
    #[must_use]
    pub fn control_force_at(&self, pt: &AeroPoint, u2: DVec3) -> DVec3 {
        let a = &self.params.aero;
        if !a.control_forces || !self.options.aerodynamics {
            return DVec3::ZERO;
        }
        let lift = pt.qbar_s * a.c_lift_delta_e * u2.y;
        let drag = pt.qbar_s * a.c_drag_delta_e * u2.y;
        let side = pt.qbar_s * (a.c_y_delta_a * u2.x + a.c_y_delta_r * u2.z);
        pt.stability_to_body(lift, drag, side)
    }

    /// M_at^b of eq. 4: static stability and rate damping moments, body
    /// frame, N·m, for body rates `w_b` (rad/s) and body velocity `v_b` (m/s).
    /// Thrust acts through the centre of mass and makes no moment.
    #[inline]
    #[must_use]
    pub fn moment_at_b(&self, w_b: DVec3, v_b: DVec3) -> DVec3 {
        self.moment_at(&self.aero_point(v_b), w_b)
    }

    /// [`Self::moment_at_b`] at a precomputed [`AeroPoint`].
    #[must_use]
    pub fn moment_at(&self, pt: &AeroPoint, w_b: DVec3) -> DVec3 {
        if !self.options.aerodynamics {
            return DVec3::ZERO;
        }
        let g = &self.params.geometry;
        let a = &self.params.aero;
        let (b, c) = (g.span_m, g.chord_m);
        let (p, q, r) = (w_b.x, w_b.y, w_b.z);
        let (alpha, beta) = (pt.angles.alpha_rad, pt.angles.beta_rad);
        // q̄S·(b p/2V) = ¼ρVS·b p: finite at V = 0.
        let rate = pt.quarter_rho_v_s;
        let roll = pt.qbar_s * b * (a.c_ell_0 + a.c_ell_beta * beta)
            + rate * b * b * (a.c_ell_p * p + a.c_ell_r * r);
        let pitch = pt.qbar_s * c * (a.c_m_0 + a.c_m_alpha * alpha) + rate * c * c * a.c_m_q * q;
        let yaw = pt.qbar_s * b * (a.c_n_0 + a.c_n_beta * beta)
            + rate * b * b * (a.c_n_p * p + a.c_n_r * r);
        DVec3::new(roll, pitch, yaw)
    }

    /// The control-effectiveness matrix A(V) of eq. 4, N·m/rad, so that the
    /// surface moment is `A · [δa, δe, δr]`:
    /// `A = q̄S [[b C_lδa, 0, b C_lδr], [0, c C_mδe, 0], [b C_nδa, 0, b C_nδr]]`.
    /// Singular at zero airspeed.
    #[inline]
    #[must_use]
    pub fn control_effectiveness(&self, v_b: DVec3) -> DMat3 {
        self.control_effectiveness_at(&self.aero_point(v_b))
    }

    /// The surface moment `A(V) u₂` (eq. 4), N·m, at a precomputed
    /// [`AeroPoint`], without forming the matrix.
    #[inline]
    #[must_use]
    pub fn control_moment_at(&self, pt: &AeroPoint, u2: DVec3) -> DVec3 {
        if !self.options.aerodynamics {
            return DVec3::ZERO;
        }
        let g = &self.params.geometry;
        let a = &self.params.aero;
        let (qb, qc) = (pt.qbar_s * g.span_m, pt.qbar_s * g.chord_m);
        DVec3::new(
            qb * (a.c_ell_delta_a * u2.x + a.c_ell_delta_r * u2.z),
            qc * a.c_m_delta_e * u2.y,
            qb * (a.c_n_delta_a * u2.x + a.c_n_delta_r * u2.z),
        )
    }

    /// [`Self::control_effectiveness`] at a precomputed [`AeroPoint`].
    #[must_use]
    pub fn control_effectiveness_at(&self, pt: &AeroPoint) -> DMat3 {
        if !self.options.aerodynamics {
            return DMat3::ZERO;
        }
        let g = &self.params.geometry;
        let a = &self.params.aero;
        let qs = pt.qbar_s;
        let (b, c) = (g.span_m, g.chord_m);
        DMat3::from_cols(
            DVec3::new(b * a.c_ell_delta_a, 0.0, b * a.c_n_delta_a) * qs,
            DVec3::new(0.0, c * a.c_m_delta_e, 0.0) * qs,
            DVec3::new(b * a.c_ell_delta_r, 0.0, b * a.c_n_delta_r) * qs,
        )
    }
}

/// The shared part of one aerodynamic evaluation (see
/// [`AircraftModel::aero_point`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroPoint {
    /// α, β and airspeed.
    pub angles: quatvo_math::AeroAngles,
    /// q̄S = ½ρV²S, N.
    pub qbar_s: f64,
    /// ¼ρVS, N·s/m: q̄S/(2V), finite at V = 0.
    pub quarter_rho_v_s: f64,
    /// sin α.
    pub sin_alpha: f64,
    /// cos α.
    pub cos_alpha: f64,
}

impl AeroPoint {
    /// Lift, drag and side force (N) into body axes.
    #[inline]
    fn stability_to_body(&self, lift: f64, drag: f64, side: f64) -> DVec3 {
        let (sa, ca) = (self.sin_alpha, self.cos_alpha);
        DVec3::new(-drag * ca + lift * sa, side, -drag * sa - lift * ca)
    }
}
