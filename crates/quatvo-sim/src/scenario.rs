//! Scenario files (`scenarios/*.toml`): the schema, its validation and its
//! conversion to the lower layers' types. This schema is a public interface.
//!
//! Keys hold SI units (seconds, metres, m/s, N); angles a person thinks of in
//! degrees have `_deg` keys. Unknown keys are an error, and every error names
//! the file, the key and the problem.

use crate::error::SimError;
use glam::{DQuat, DVec3};
use quatvo_control::LawOptions;
use quatvo_dynamics::{AircraftModel, AircraftParams, AircraftState};
use quatvo_guidance::{GuidanceConfig, ModeLogic, ObstacleTrack, PlanePolicy};
use quatvo_math::quat_from_scalar_first;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// `[time]`, seconds.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    /// Longest simulated time, s.
    pub duration: f64,
    /// RK4 step of the plant, s (the paper's loop: 0.001).
    pub plant_step: f64,
    /// Period of the control laws, s (0.01 for the paper); a whole number
    /// of plant steps.
    pub control_period: f64,
    /// Guidance/detection period τ, s (Table 1: 0.5); a whole number of
    /// control periods.
    pub guidance_period: f64,
    /// Interval between recorded samples, s (default 0.05); a whole number
    /// of plant steps.
    #[serde(default = "default_record_interval")]
    pub record_interval: f64,
}

fn default_record_interval() -> f64 {
    0.05
}

/// `[aircraft]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AircraftSection {
    /// A built-in aircraft name (`paper-uav`, `aerosonde`) or a path to an
    /// aircraft file relative to the scenario file.
    pub model: String,
    /// Initial position p^n, NED, m.
    pub position: [f64; 3],
    /// Initial body velocity v^b, m/s.
    pub velocity_body: [f64; 3],
    /// Initial attitude q_nb, scalar first (normalised at load).
    pub attitude: [f64; 4],
    /// Initial body rates ω^b, rad/s.
    pub body_rates: [f64; 3],
}

/// `[goal]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSection {
    /// Destination p_d^n, NED, m.
    pub position: [f64; 3],
    /// Arrival radius Λ, m.
    pub arrival_radius: f64,
    /// Desired speed v_d, m/s.
    pub speed: f64,
}

/// `[avoidance]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AvoidanceSection {
    /// Avoid obstacles at all.
    pub enabled: bool,
    /// r_ps, m.
    pub protected_radius: f64,
    /// d_safe, m.
    pub safe_distance: f64,
    /// λ*, degrees.
    pub lambda_star_deg: f64,
    /// α_max, degrees, in (0, 180).
    pub alpha_max_deg: f64,
    /// The plane set 𝒜𝒢, degrees (used by `plane_mode = "updated"`).
    pub planes_deg: Vec<f64>,
    /// `"updated"` (Simulation 1) or `"fixed"` (Simulation 2).
    pub plane_mode: String,
    /// The plane δ for `plane_mode = "fixed"`, degrees.
    #[serde(default)]
    pub fixed_plane_deg: Option<f64>,
    /// `"latched"` (default) or `"as-printed"`: how eq. 15 is evaluated.
    #[serde(default = "default_mode_logic")]
    pub mode_logic: String,
}

fn default_mode_logic() -> String {
    "latched".into()
}

/// `[control]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSection {
    /// k₁ of the speed law.
    pub k1: f64,
    /// k₂ of the speed law.
    pub k2: f64,
    /// κ₁ of the attitude law.
    pub kappa1: f64,
    /// κ₂ of the attitude law.
    pub kappa2: f64,
    /// Diagonal of K_s.
    pub ks: [f64; 3],
    /// Thrust limit, N; replaces the aircraft file's.
    pub max_thrust: f64,
    /// Deflection limit, degrees; replaces the aircraft file's.
    pub max_deflection_deg: f64,
    /// `"quatvo"` (default) or `"as-printed"`: the law variant (see
    /// `quatvo_control::LawOptions` and docs/deviations.md).
    #[serde(default = "default_variant")]
    pub variant: String,
    /// `"continuous"` (default: the task quaternions are re-evaluated every
    /// control period with the latest guidance decisions) or `"zero-order"`
    /// (q_nd and ω_nd held for the whole guidance period, as printed).
    #[serde(default = "default_command_hold")]
    pub command_hold: String,
}

fn default_variant() -> String {
    "quatvo".into()
}
fn default_command_hold() -> String {
    "continuous".into()
}

/// One `[[obstacles]]` entry: constant velocity (Assumption 2).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSection {
    /// Initial position p_OBS^n, NED, m.
    pub position: [f64; 3],
    /// Velocity v_OBS^n, m/s.
    pub velocity: [f64; 3],
}

/// A whole scenario file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short name (used for output folders).
    pub name: String,
    /// What the scenario is.
    #[serde(default)]
    pub description: String,
    /// Rates and duration.
    pub time: TimeSection,
    /// Aircraft and its initial state.
    pub aircraft: AircraftSection,
    /// Destination.
    pub goal: GoalSection,
    /// Avoidance.
    pub avoidance: AvoidanceSection,
    /// Control laws and limits.
    pub control: ControlSection,
    /// Obstacles (zero or more).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSection>,
}

/// How the guidance command reaches the attitude loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CommandHold {
    /// Re-evaluate the task quaternions every control period (quatvo).
    Continuous,
    /// Hold q_nd and ω_nd over each guidance period (as printed).
    ZeroOrder,
}

/// A validated scenario, in the lower layers' types.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The file it came from (for messages), or `<memory>`.
    pub file: String,
    /// The file as parsed.
    pub raw: ScenarioFile,
    /// The aircraft, with the scenario's limits.
    pub model: AircraftModel,
    /// Initial state.
    pub initial: AircraftState,
    /// Guidance configuration.
    pub guidance: GuidanceConfig,
    /// Control-law options.
    pub law_options: LawOptions,
    /// Command hold.
    pub command_hold: CommandHold,
    /// Obstacles at t = 0.
    pub obstacles: Vec<ObstacleTrack>,
    /// Plant steps per control period.
    pub steps_per_control: u64,
    /// Control periods per guidance period.
    pub controls_per_guidance: u64,
    /// Plant steps per recorded sample.
    pub steps_per_record: u64,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn from_path(path: &Path) -> Result<Self, SimError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SimError::Io {
            path: file.clone(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &file, path.parent())
    }

    /// Parses and validates scenario text; `file` names it in errors and
    /// `dir` resolves relative aircraft paths.
    pub fn from_toml_str(text: &str, file: &str, dir: Option<&Path>) -> Result<Self, SimError> {
        let raw: ScenarioFile = toml::from_str(text).map_err(|e| SimError::Parse {
            file: file.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        Self::from_file(raw, file, dir)
    }

    /// Validates a parsed scenario.
    pub fn from_file(raw: ScenarioFile, file: &str, dir: Option<&Path>) -> Result<Self, SimError> {
        let bad = |key: &str, problem: &str| SimError::Invalid {
            file: file.to_owned(),
            key: key.to_owned(),
            problem: problem.to_owned(),
        };
        let finite = |key: &str, v: &[f64]| -> Result<(), SimError> {
            if v.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(bad(key, "must be finite"))
            }
        };
        let positive = |key: &str, v: f64| -> Result<f64, SimError> {
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(bad(key, &format!("must be positive and finite, got {v}")))
            }
        };
        let t = &raw.time;
        positive("time.duration", t.duration)?;
        positive("time.plant_step", t.plant_step)?;
        positive("time.control_period", t.control_period)?;
        positive("time.guidance_period", t.guidance_period)?;
        positive("time.record_interval", t.record_interval)?;
        let ratio = |key: &str, num: f64, den: f64, what: &str| -> Result<u64, SimError> {
            let r = num / den;
            let n = r.round();
            if n >= 1.0 && (r - n).abs() <= 1e-6 * n {
                Ok(n as u64)
            } else {
                Err(bad(
                    key,
                    &format!("must be a whole number (at least 1) of {what}, got {r:.6} of them"),
                ))
            }
        };
        let steps_per_control = ratio(
            "time.control_period",
            t.control_period,
            t.plant_step,
            "plant steps",
        )?;
        let controls_per_guidance = ratio(
            "time.guidance_period",
            t.guidance_period,
            t.control_period,
            "control periods",
        )?;
        let steps_per_record = ratio(
            "time.record_interval",
            t.record_interval,
            t.plant_step,
            "plant steps",
        )?;

        let a = &raw.aircraft;
        finite("aircraft.position", &a.position)?;
        finite("aircraft.velocity_body", &a.velocity_body)?;
        finite("aircraft.attitude", &a.attitude)?;
        finite("aircraft.body_rates", &a.body_rates)?;
        let q = quat_from_scalar_first(a.attitude);
        let qn = q.length();
        if !(qn > 1e-9) {
            return Err(bad(
                "aircraft.attitude",
                "must be a non-zero quaternion [q0, q1, q2, q3]",
            ));
        }
        let params = resolve_aircraft(&a.model, dir).map_err(|source| SimError::Aircraft {
            file: file.to_owned(),
            source,
        })?;

        let g = &raw.goal;
        finite("goal.position", &g.position)?;
        positive("goal.arrival_radius", g.arrival_radius)?;
        positive("goal.speed", g.speed)?;

        let c = &raw.control;
        for (key, v) in [
            ("control.k1", c.k1),
            ("control.k2", c.k2),
            ("control.kappa1", c.kappa1),
            ("control.kappa2", c.kappa2),
        ] {
            positive(key, v)?;
        }
        for k in c.ks {
            positive("control.ks", k)?;
        }
        positive("control.max_thrust", c.max_thrust)?;
        positive("control.max_deflection_deg", c.max_deflection_deg)?;
        if c.max_deflection_deg >= 90.0 {
            return Err(bad(
                "control.max_deflection_deg",
                "must be below 90 degrees",
            ));
        }
        let law_options = match c.variant.as_str() {
            "quatvo" => LawOptions::QUATVO,
            "as-printed" => LawOptions::AS_PRINTED,
            other => {
                return Err(bad(
                    "control.variant",
                    &format!("must be \"quatvo\" or \"as-printed\", got \"{other}\""),
                ));
            }
        };
        let command_hold = match c.command_hold.as_str() {
            "continuous" => CommandHold::Continuous,
            "zero-order" => CommandHold::ZeroOrder,
            other => {
                return Err(bad(
                    "control.command_hold",
                    &format!("must be \"continuous\" or \"zero-order\", got \"{other}\""),
                ));
            }
        };
        let mut params = params;
        params.limits.max_thrust_n = c.max_thrust;
        params.limits.max_deflection_rad = c.max_deflection_deg.to_radians();

        let av = &raw.avoidance;
        positive("avoidance.protected_radius", av.protected_radius)?;
        positive("avoidance.safe_distance", av.safe_distance)?;
        finite("avoidance.lambda_star_deg", &[av.lambda_star_deg])?;
        finite("avoidance.alpha_max_deg", &[av.alpha_max_deg])?;
        finite("avoidance.planes_deg", &av.planes_deg)?;
        let plane_policy = match av.plane_mode.as_str() {
            "updated" => {
                if av.planes_deg.is_empty() {
                    return Err(bad("avoidance.planes_deg", "must list at least one plane"));
                }
                PlanePolicy::Updated {
                    planes_rad: av.planes_deg.iter().map(|d| d.to_radians()).collect(),
                }
            }
            "fixed" => {
                let d = av.fixed_plane_deg.ok_or_else(|| {
                    bad(
                        "avoidance.fixed_plane_deg",
                        "is required when plane_mode = \"fixed\"",
                    )
                })?;
                finite("avoidance.fixed_plane_deg", &[d])?;
                PlanePolicy::Fixed {
                    delta_rad: d.to_radians(),
                }
            }
            other => {
                return Err(bad(
                    "avoidance.plane_mode",
                    &format!("must be \"updated\" or \"fixed\", got \"{other}\""),
                ));
            }
        };
        let mode_logic = match av.mode_logic.as_str() {
            "latched" => ModeLogic::Latched,
            "as-printed" => ModeLogic::AsPrinted,
            other => {
                return Err(bad(
                    "avoidance.mode_logic",
                    &format!("must be \"latched\" or \"as-printed\", got \"{other}\""),
                ));
            }
        };
        let guidance = GuidanceConfig {
            goal_n: DVec3::from_array(g.position),
            avoidance_enabled: av.enabled,
            protected_radius_m: av.protected_radius,
            safe_distance_m: av.safe_distance,
            lambda_star_rad: av.lambda_star_deg.to_radians(),
            alpha_max_rad: av.alpha_max_deg.to_radians(),
            plane_policy,
            mode_logic,
            period_s: t.guidance_period,
        };
        guidance.validate().map_err(|e| match e {
            quatvo_guidance::GuidanceError::InvalidParameter { name, problem } => {
                bad(name, &problem)
            }
        })?;
        let mut obstacles = Vec::with_capacity(raw.obstacles.len());
        for (i, o) in raw.obstacles.iter().enumerate() {
            finite(&format!("obstacles[{i}].position"), &o.position)?;
            finite(&format!("obstacles[{i}].velocity"), &o.velocity)?;
            obstacles.push(ObstacleTrack {
                p_n: DVec3::from_array(o.position),
                v_n: DVec3::from_array(o.velocity),
            });
        }
        params.validate(file).map_err(|source| SimError::Aircraft {
            file: file.to_owned(),
            source,
        })?;
        let initial = AircraftState {
            p_n: DVec3::from_array(a.position),
            v_b: DVec3::from_array(a.velocity_body),
            q_nb: DQuat::from_xyzw(q.x / qn, q.y / qn, q.z / qn, q.w / qn),
            w_b: DVec3::from_array(a.body_rates),
        };
        Ok(Self {
            file: file.to_owned(),
            model: AircraftModel::new(params),
            initial,
            guidance,
            law_options,
            command_hold,
            obstacles,
            steps_per_control,
            controls_per_guidance,
            steps_per_record,
            raw,
        })
    }
}

/// A built-in name, or a path relative to the scenario's folder.
fn resolve_aircraft(
    model: &str,
    dir: Option<&Path>,
) -> Result<AircraftParams, quatvo_dynamics::DynamicsError> {
    let looks_like_path = model.ends_with(".toml") || model.contains('/') || model.contains('\\');
    if !looks_like_path {
        return AircraftParams::builtin(model);
    }
    let p = PathBuf::from(model);
    let p = if p.is_absolute() {
        p
    } else {
        dir.unwrap_or(Path::new(".")).join(p)
    };
    AircraftParams::from_path(&p)
}
