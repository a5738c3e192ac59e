//! Aircraft parameters: the schema of `scenarios/aircraft/<name>.toml`, its
//! validation, and the built-in models.
//!
//! Files hold SI units; angles a person thinks of in degrees have `_deg` keys
//! and are converted to radians at load. Aerodynamic derivatives are
//! dimensionless, per radian where they multiply an angle, and rate
//! derivatives multiply the non-dimensional rates `b·p/(2V)`, `c·q/(2V)`,
//! `b·r/(2V)` (Beard & McLain convention).

use crate::error::DynamicsError;
use glam::{DMat3, DVec3};
use serde::{Deserialize, Deserializer};

/// The built-in aircraft, compiled in so `model = "<name>"` works from any
/// directory: `(name, TOML text)`.
pub const BUILTIN_AIRCRAFT: &[(&str, &str)] = &[
    (
        "paper-uav",
        include_str!("../../../scenarios/aircraft/paper-uav.toml"),
    ),
    (
        "paper-uav-uncalibrated",
        include_str!("../../../scenarios/aircraft/paper-uav-uncalibrated.toml"),
    ),
    (
        "aerosonde",
        include_str!("../../../scenarios/aircraft/aerosonde.toml"),
    ),
];

fn deg_to_rad<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(f64::deserialize(d)?.to_radians())
}

/// Mass properties.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassProperties {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Inertia matrix about the centre of mass in the body frame (FRD),
    /// kg·m², rows as written in the file. Must be symmetric positive-definite.
    #[serde(deserialize_with = "quatvo_math::exact::matrix")]
    pub inertia_kg_m2: [[f64; 3]; 3],
}

impl MassProperties {
    /// The inertia matrix J (body frame), kg·m².
    #[must_use]
    pub fn inertia(&self) -> DMat3 {
        let j = self.inertia_kg_m2;
        DMat3::from_cols(
            DVec3::new(j[0][0], j[1][0], j[2][0]),
            DVec3::new(j[0][1], j[1][1], j[2][1]),
            DVec3::new(j[0][2], j[1][2], j[2][2]),
        )
    }
}

/// Reference geometry.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Wing reference area S, m².
    pub wing_area_m2: f64,
    /// Wing span b, m.
    pub span_m: f64,
    /// Mean aerodynamic chord c, m.
    pub chord_m: f64,
}

/// The air and gravity the aircraft flies in.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// Air density ρ, kg/m³.
    pub air_density_kg_m3: f64,
    /// Gravitational acceleration g, m/s², acting along +z of NED.
    pub gravity_m_s2: f64,
}

/// Actuator limits, applied by the plant (paper §6: 250 N and ±15°).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Largest thrust T_x, N. Thrust is limited to `[0, max_thrust_n]`.
    pub max_thrust_n: f64,
    /// Largest deflection of each surface, rad (`max_deflection_deg` in files).
    #[serde(rename = "max_deflection_deg", deserialize_with = "deg_to_rad")]
    pub max_deflection_rad: f64,
    /// Structural limit load factor n_max (lift over weight), in (1, 20].
    /// Optional in files; the default, [`DEFAULT_MAX_LOAD_FACTOR`], is the
    /// normal-category limit of 14 CFR 23 (3.8).
    #[serde(default = "default_max_load_factor")]
    pub max_load_factor: f64,
}

/// The structural limit load factor when a file gives none: 3.8, the
/// positive limit manoeuvring load factor of the normal category
/// (14 CFR 23.337(a), for aircraft of this weight).
pub const DEFAULT_MAX_LOAD_FACTOR: f64 = 3.8;

fn default_max_load_factor() -> f64 {
    DEFAULT_MAX_LOAD_FACTOR
}

/// Aerodynamic coefficients (Beard & McLain, *Small Unmanned Aircraft*, 2012,
/// §4.2 model structure). Dimensionless; per rad where they multiply an angle.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)] // The names are the standard derivative names.
pub struct AeroCoefficients {
    pub c_lift_0: f64,
    pub c_lift_alpha: f64,
    /// Lift from the elevator; used only with `control_forces = true`.
    pub c_lift_delta_e: f64,
    /// Parasitic drag coefficient C_D0 (zero-lift drag).
    pub c_drag_0: f64,
    /// Drag growth with |α|, per rad (0 for a pure polar).
    pub c_drag_alpha: f64,
    /// Drag from the elevator; used only with `control_forces = true`.
    pub c_drag_delta_e: f64,
    /// Oswald efficiency e of the induced-drag polar `C_L²/(π e AR)`.
    pub oswald_efficiency: f64,
    pub c_m_0: f64,
    pub c_m_alpha: f64,
    pub c_m_q: f64,
    pub c_m_delta_e: f64,
    pub c_y_0: f64,
    pub c_y_beta: f64,
    /// Side force from the ailerons; used only with `control_forces = true`.
    pub c_y_delta_a: f64,
    /// Side force from the rudder; used only with `control_forces = true`.
    pub c_y_delta_r: f64,
    pub c_ell_0: f64,
    pub c_ell_beta: f64,
    pub c_ell_p: f64,
    pub c_ell_r: f64,
    pub c_ell_delta_a: f64,
    pub c_ell_delta_r: f64,
    pub c_n_0: f64,
    pub c_n_beta: f64,
    pub c_n_p: f64,
    pub c_n_r: f64,
    pub c_n_delta_a: f64,
    pub c_n_delta_r: f64,
    /// Stall angle α₀ of the lift blending function, rad (`stall_alpha_deg`).
    #[serde(rename = "stall_alpha_deg", deserialize_with = "deg_to_rad")]
    pub stall_alpha_rad: f64,
    /// Transition rate M of the blending function, 1/rad.
    pub stall_blend_per_rad: f64,
    /// Whether the surfaces also make forces (C_Lδe, C_Dδe, C_Yδa, C_Yδr).
    /// The paper's structure (eq. 3: F_ag(v^b)) has them off.
    #[serde(default)]
    pub control_forces: bool,
}

/// A whole aircraft: the contents of one `scenarios/aircraft/*.toml` file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AircraftParams {
    /// Short name.
    pub name: String,
    /// Where the numbers came from.
    #[serde(default)]
    pub description: String,
    /// Mass and inertia.
    pub mass: MassProperties,
    /// Reference geometry.
    pub geometry: Geometry,
    /// Air and gravity.
    pub environment: Environment,
    /// Actuator limits.
    pub limits: Limits,
    /// Aerodynamic coefficients.
    pub aero: AeroCoefficients,
}

impl AircraftParams {
    /// Parses and validates TOML text. `origin` names the file or model in
    /// error messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, DynamicsError> {
        let p: AircraftParams = toml::from_str(text).map_err(|e| DynamicsError::Parse {
            origin: origin.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        p.validate(origin)?;
        Ok(p)
    }

    /// A built-in aircraft by name (see [`BUILTIN_AIRCRAFT`]).
    pub fn builtin(name: &str) -> Result<Self, DynamicsError> {
        let (_, text) = BUILTIN_AIRCRAFT
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| DynamicsError::UnknownModel {
                name: name.to_owned(),
                known: BUILTIN_AIRCRAFT
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        Self::from_toml_str(text, &format!("built-in aircraft `{name}`"))
    }

    /// Checks every number: finite, positive where it must be, inertia
    /// symmetric positive-definite, control effectiveness invertible.
    pub fn validate(&self, origin: &str) -> Result<(), DynamicsError> {
        let bad = |field: &str, problem: &str| DynamicsError::InvalidParameter {
            origin: origin.to_owned(),
            field: field.to_owned(),
            problem: problem.to_owned(),
        };
        let j = &self.mass.inertia_kg_m2;
        for (i, row) in j.iter().enumerate() {
            for (k, v) in row.iter().enumerate() {
                if !v.is_finite() {
                    return Err(bad(
                        &format!("mass.inertia_kg_m2[{i}][{k}]"),
                        "must be a finite number",
                    ));
                }
            }
        }
        let a = &self.aero;
        let finite: &[(&str, f64)] = &[
            ("mass.mass_kg", self.mass.mass_kg),
            ("geometry.wing_area_m2", self.geometry.wing_area_m2),
            ("geometry.span_m", self.geometry.span_m),
            ("geometry.chord_m", self.geometry.chord_m),
            (
                "environment.air_density_kg_m3",
                self.environment.air_density_kg_m3,
            ),
            ("environment.gravity_m_s2", self.environment.gravity_m_s2),
            ("limits.max_thrust_n", self.limits.max_thrust_n),
            ("limits.max_deflection_deg", self.limits.max_deflection_rad),
            ("limits.max_load_factor", self.limits.max_load_factor),
            ("aero.c_lift_0", a.c_lift_0),
            ("aero.c_lift_alpha", a.c_lift_alpha),
            ("aero.c_lift_delta_e", a.c_lift_delta_e),
            ("aero.c_drag_0", a.c_drag_0),
            ("aero.c_drag_alpha", a.c_drag_alpha),
            ("aero.c_drag_delta_e", a.c_drag_delta_e),
            ("aero.oswald_efficiency", a.oswald_efficiency),
            ("aero.c_m_0", a.c_m_0),
            ("aero.c_m_alpha", a.c_m_alpha),
            ("aero.c_m_q", a.c_m_q),
            ("aero.c_m_delta_e", a.c_m_delta_e),
            ("aero.c_y_0", a.c_y_0),
            ("aero.c_y_beta", a.c_y_beta),
            ("aero.c_y_delta_a", a.c_y_delta_a),
            ("aero.c_y_delta_r", a.c_y_delta_r),
            ("aero.c_ell_0", a.c_ell_0),
            ("aero.c_ell_beta", a.c_ell_beta),
            ("aero.c_ell_p", a.c_ell_p),
            ("aero.c_ell_r", a.c_ell_r),
            ("aero.c_ell_delta_a", a.c_ell_delta_a),
            ("aero.c_ell_delta_r", a.c_ell_delta_r),
            ("aero.c_n_0", a.c_n_0),
            ("aero.c_n_beta", a.c_n_beta),
            ("aero.c_n_delta_a", a.c_n_delta_a),
            ("aero.c_n_delta_r", a.c_n_delta_r),
            ("aero.c_n_p", a.c_n_p),
            ("aero.c_n_r", a.c_n_r),
            ("aero.stall_alpha_deg", a.stall_alpha_rad),
            ("aero.stall_blend_per_rad", a.stall_blend_per_rad),
        ];
        for (field, v) in finite {
            if !v.is_finite() {
                return Err(bad(field, "must be a finite number"));
            }
        }
        let positive: [(&str, f64); 8] = [
            ("mass.mass_kg", self.mass.mass_kg),
            ("geometry.wing_area_m2", self.geometry.wing_area_m2),
            ("geometry.span_m", self.geometry.span_m),
            ("geometry.chord_m", self.geometry.chord_m),
            (
                "environment.air_density_kg_m3",
                self.environment.air_density_kg_m3,
            ),
            ("limits.max_thrust_n", self.limits.max_thrust_n),
            ("aero.oswald_efficiency", a.oswald_efficiency),
            ("aero.stall_blend_per_rad", a.stall_blend_per_rad),
        ];
        for (field, v) in positive {
            if v <= 0.0 {
                return Err(bad(field, &format!("must be positive, got {v}")));
            }
        }
        if a.stall_blend_per_rad > 200.0 {
            return Err(bad(
                "aero.stall_blend_per_rad",
                "must not exceed 200 per rad",
            ));
        }
        let n = self.limits.max_load_factor;
        if !(n > 1.0 && n <= 20.0) {
            return Err(bad(
                "limits.max_load_factor",
                &format!("must be in (1, 20], got {n}"),
            ));
        }
        if self.environment.gravity_m_s2 < 0.0 {
            return Err(bad("environment.gravity_m_s2", "must not be negative"));
        }
        let dmax = self.limits.max_deflection_rad;
        if !(dmax > 0.0 && dmax < std::f64::consts::FRAC_PI_2) {
            return Err(bad(
                "limits.max_deflection_deg",
                "must lie strictly between 0 and 90 degrees",
            ));
        }
        if !(a.stall_alpha_rad > 0.0 && a.stall_alpha_rad < std::f64::consts::FRAC_PI_2) {
            return Err(bad(
                "aero.stall_alpha_deg",
                "must lie strictly between 0 and 90 degrees",
            ));
        }
        self.validate_inertia_and_controls(origin)
    }

    /// The inertia is symmetric positive-definite and every surface acts.
    fn validate_inertia_and_controls(&self, origin: &str) -> Result<(), DynamicsError> {
        let bad = |field: &str, problem: &str| DynamicsError::InvalidParameter {
            origin: origin.to_owned(),
            field: field.to_owned(),
            problem: problem.to_owned(),
        };
        let j = &self.mass.inertia_kg_m2;
        let a = &self.aero;
        let scale = j.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (r, c) in [(0, 1), (0, 2), (1, 2)] {
            if (j[r][c] - j[c][r]).abs() > 1e-9 * scale.max(1.0) {
                return Err(bad(
                    "mass.inertia_kg_m2",
                    &format!("must be symmetric: [{r}][{c}] != [{c}][{r}]"),
                ));
            }
        }
        // Sylvester's criterion: all leading principal minors positive.
        let m1 = j[0][0];
        let m2 = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let m3 = self.mass.inertia().determinant();
        if !(m1 > 0.0 && m2 > 0.0 && m3 > 0.0) {
            return Err(bad("mass.inertia_kg_m2", "must be positive-definite"));
        }
        let lat = a.c_ell_delta_a * a.c_n_delta_r - a.c_ell_delta_r * a.c_n_delta_a;
        if lat.abs() < 1e-9 {
            return Err(bad(
                "aero.c_ell_delta_a",
                "with c_ell_delta_r, c_n_delta_a and c_n_delta_r makes the aileron/rudder effectiveness singular",
            ));
        }
        if a.c_m_delta_e.abs() < 1e-9 {
            return Err(bad(
                "aero.c_m_delta_e",
                "must not be zero: the elevator would have no effect",
            ));
        }
        Ok(())
    }
}
