//! [`SimConfig`]: one immutable, validated configuration of a simulation,
//! built only through [`SimConfigBuilder::build`], which validates every
//! parameter with the error type of the crate that defines it. Overrides (a
//! no-avoidance twin, an ablation variant) go through the same builder.

use crate::error::ConfigError;
use crate::obstacle::{MAX_SPEED_M_S, Motion, ObstacleTrack};
use crate::sensing::SensingSpec;
use crate::wind::WindSpec;
use glam::DVec3;
use quatvo_control::{AttitudeLaw, LawOptions, SpeedLaw};
use quatvo_dynamics::{AircraftModel, AircraftParams, AircraftState};
use quatvo_guidance::{GuidanceConfig, MAX_POSITION_M};
use quatvo_math::require::{bounded, positive};

/// The most plant steps one run may take (10⁹, about 6 minutes of one core
/// at today's 0.36 µs per closed-loop step). A longer run is rejected at
/// load, so no run allocates or loops without bound.
pub const MAX_PLANT_STEPS: u64 = 1_000_000_000;

/// The largest steady wind component, m/s (beyond any wind a small UAV
/// could fly in).
pub const MAX_WIND_M_S: f64 = 100.0;

/// How the guidance command reaches the attitude loop.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum CommandHold {
    /// Re-evaluate the task quaternions every control period (quatvo).
    Continuous,
    /// Hold q_nd and ω_nd over each guidance period (as printed).
    ZeroOrder,
}

/// The rates and the duration, s, as given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeSpec {
    /// Longest simulated time, s.
    pub duration_s: f64,
    /// RK4 step, s.
    pub plant_step_s: f64,
    /// Control period, s: a whole number of plant steps.
    pub control_period_s: f64,
    /// Guidance period τ, s: a whole number of control periods.
    pub guidance_period_s: f64,
    /// Record interval, s: a whole number of plant steps.
    pub record_interval_s: f64,
}

/// The validated clock: every rate as a whole number of plant steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeConfig {
    /// The spec it came from.
    pub spec: TimeSpec,
    /// Plant steps per control period.
    pub steps_per_control: u64,
    /// Control periods per guidance period.
    pub controls_per_guidance: u64,
    /// Plant steps per recorded sample.
    pub steps_per_record: u64,
    /// Plant steps in the whole duration (at most [`MAX_PLANT_STEPS`]).
    pub max_steps: u64,
}

impl TimeConfig {
    /// Plant steps per guidance period.
    #[must_use]
    pub fn steps_per_guidance(&self) -> u64 {
        self.steps_per_control * self.controls_per_guidance
    }

    fn new(spec: TimeSpec) -> Result<Self, ConfigError> {
        let p = |name, v| ConfigError::sim(name, positive(v));
        p("time.duration_s", spec.duration_s)?;
        p("time.plant_step_s", spec.plant_step_s)?;
        p("time.control_period_s", spec.control_period_s)?;
        p("time.guidance_period_s", spec.guidance_period_s)?;
        p("time.record_interval_s", spec.record_interval_s)?;
        let steps = spec.duration_s / spec.plant_step_s;
        if steps < 1.0 {
            return Err(ConfigError::relation(
                "time.plant_step_s",
                "must not exceed the duration",
            ));
        }
        if steps.round() > MAX_PLANT_STEPS as f64 {
            return Err(ConfigError::relation_owned(
                "time.duration_s",
                format!(
                    "needs {steps:.3e} plant steps; at most {MAX_PLANT_STEPS:.0e} are allowed \
                     (shorten the duration or lengthen the plant step)"
                ),
            ));
        }
        let max_steps = steps.round() as u64;
        let ratio = |name, num: f64, den: f64, what: &str| -> Result<u64, ConfigError> {
            let r = num / den;
            let n = r.round();
            if n >= 1.0 && n <= max_steps as f64 && (r - n).abs() <= 1e-6 * n {
                Ok(n as u64)
            } else {
                Err(ConfigError::relation_owned(
                    name,
                    format!(
                        "must be a whole number (at least 1) of {what} and not longer than \
                         the duration, got {r:.6} of them"
                    ),
                ))
            }
        };
        let (pl, c, g) = (
            spec.plant_step_s,
            spec.control_period_s,
            spec.guidance_period_s,
        );
        let steps_per_control = ratio("time.control_period_s", c, pl, "plant steps")?;
        let controls_per_guidance = ratio("time.guidance_period_s", g, c, "control periods")?;
        if steps_per_control.saturating_mul(controls_per_guidance) > max_steps {
            return Err(ConfigError::relation(
                "time.guidance_period_s",
                "must not be longer than the duration",
            ));
        }
        let steps_per_record = ratio(
            "time.record_interval_s",
            spec.record_interval_s,
            pl,
            "plant steps",
        )?;
        Ok(Self {
            spec,
            steps_per_control,
            controls_per_guidance,
            steps_per_record,
            max_steps,
        })
    }
}

/// The gains of the two control laws (Table 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// k₁ of the speed law.
    pub k1: f64,
    /// k₂ of the speed law.
    pub k2: f64,
    /// κ₁ of the attitude law, 1/s.
    pub kappa1: f64,
    /// κ₂ of the attitude law.
    pub kappa2: f64,
    /// Diagonal of K_s.
    pub ks: DVec3,
}

/// The name of the first UAV (the one of `[aircraft]` and `[goal]`).
pub const FIRST_UAV_NAME: &str = "uav1";

/// One UAV as given: its aircraft, start, goal, laws and guidance.
#[derive(Clone, Debug, PartialEq)]
pub struct UavSpec {
    /// Its name: a plain file-name component, unique in the scenario (it
    /// names the UAV's output files).
    pub name: String,
    /// The aircraft, with the scenario's limits.
    pub params: AircraftParams,
    /// Initial state (q_nb normalised by the builder).
    pub initial: AircraftState,
    /// Desired speed v_d, m/s.
    pub speed_m_s: f64,
    /// Arrival radius Λ, m.
    pub arrival_radius_m: f64,
    /// Control gains.
    pub gains: Gains,
    /// Law options (quatvo's or as printed).
    pub law_options: LawOptions,
    /// Command hold.
    pub command_hold: CommandHold,
    /// Whether the guidance's response is the aircraft's at v_d (half its
    /// roll-in time as the delay, its level-turn rate at n_max; see
    /// [`quatvo_dynamics::ManoeuvreLimits`]); it then replaces
    /// `guidance.response`.
    pub kinodynamic: bool,
    /// Guidance (goal, avoidance, plane policy).
    pub guidance: GuidanceConfig,
}

/// One UAV, validated: the laws are built, ready to be cloned into a run.
#[derive(Clone, Debug)]
pub struct UavConfig {
    spec: UavSpec,
    model: AircraftModel,
    speed_law: SpeedLaw,
    attitude_law: AttitudeLaw,
}

impl UavConfig {
    /// The spec it was built from.
    #[must_use]
    pub fn spec(&self) -> &UavSpec {
        &self.spec
    }
    /// The aircraft model.
    #[must_use]
    pub fn model(&self) -> &AircraftModel {
        &self.model
    }
    /// The speed law in its initial state.
    #[must_use]
    pub fn speed_law(&self) -> &SpeedLaw {
        &self.speed_law
    }
    /// The attitude law in its initial state.
    #[must_use]
    pub fn attitude_law(&self) -> &AttitudeLaw {
        &self.attitude_law
    }
    /// The guidance configuration.
    #[must_use]
    pub fn guidance(&self) -> &GuidanceConfig {
        &self.spec.guidance
    }

    pub(crate) fn new(mut spec: UavSpec) -> Result<Self, ConfigError> {
        check_name(&spec.name).map_err(|_| ConfigError::relation("name", NAME_RULE))?;
        let s = &mut spec.initial;
        ConfigError::sim(
            "aircraft.position_n_m",
            bounded(&s.p_n.to_array(), MAX_POSITION_M),
        )?;
        ConfigError::sim(
            "aircraft.velocity_b_m_s",
            bounded(&s.v_b.to_array(), MAX_SPEED_M_S),
        )?;
        ConfigError::sim("aircraft.rates_b_rad_s", bounded(&s.w_b.to_array(), 100.0))?;
        let q = s.q_nb;
        ConfigError::sim("aircraft.attitude", bounded(&q.to_array(), 1e6))?;
        let n = q.length();
        if !(n > 1e-9) {
            return Err(ConfigError::relation(
                "aircraft.attitude",
                "must be a non-zero quaternion [q0, q1, q2, q3]",
            ));
        }
        s.q_nb = q / n;
        ConfigError::sim("goal.arrival_radius_m", positive(spec.arrival_radius_m))?;
        spec.params
            .validate("the scenario")
            .map_err(ConfigError::Aircraft)?;
        let g = &spec.gains;
        let speed_law = SpeedLaw::new(g.k1, g.k2, spec.speed_m_s, spec.law_options)
            .map_err(ConfigError::Control)?;
        let attitude_law = AttitudeLaw::new(g.kappa1, g.kappa2, g.ks, spec.law_options)
            .map_err(ConfigError::Control)?;
        let model = AircraftModel::new(spec.params.clone());
        if let Some(b) = spec.guidance.bank_to_turn.as_mut() {
            b.gravity_m_s2 = spec.params.environment.gravity_m_s2;
        }
        // Every guidance parameter is checked before the bank limit and the
        // response are used (a NaN bank limit once reached `clamp`).
        spec.guidance.validate().map_err(ConfigError::Guidance)?;
        if let Some(b) = &spec.guidance.bank_to_turn {
            let n_bank = 1.0 / b.max_bank_rad.cos();
            let n_max = spec.params.limits.max_load_factor;
            if n_bank > n_max {
                let most_deg = (1.0 / n_max).acos().to_degrees();
                return Err(ConfigError::relation_owned(
                    "guidance.max_bank_deg",
                    format!(
                        "must be in (0, {most_deg:.2}] deg for this aircraft: {:.2} deg implies \
                         a load factor of {n_bank:.2} in a level turn, beyond its limit of \
                         {n_max:.2}",
                        b.max_bank_rad.to_degrees()
                    ),
                ));
            }
        }
        if spec.kinodynamic {
            let limits = model.manoeuvre_limits(spec.speed_m_s).map_err(|e| {
                ConfigError::relation_owned(
                    "avoidance.kinodynamic",
                    format!("needs the aircraft to turn at `goal.speed_m_s`: {e}"),
                )
            })?;
            // Banked turns turn no faster than the bank limit allows.
            let turn_rate_rad_s = match &spec.guidance.bank_to_turn {
                Some(b) => b
                    .turn(core::f64::consts::PI, spec.speed_m_s)
                    .0
                    .min(limits.turn_rate_rad_s),
                None => limits.turn_rate_rad_s,
            };
            spec.guidance.response = quatvo_guidance::Response {
                delay_s: 0.5 * limits.roll_in_s,
                turn_rate_rad_s,
            };
        }
        spec.guidance
            .response
            .validate()
            .map_err(ConfigError::Guidance)?;
        Ok(Self {
            model,
            spec,
            speed_law,
            attitude_law,
        })
    }
}

/// Everything a [`SimConfig`] is built from. Change any field, then
/// [`SimConfigBuilder::build`] validates the whole again.
#[derive(Clone, Debug, PartialEq)]
pub struct SimConfigBuilder {
    /// Where it came from (a file name, for messages), or `<memory>`.
    pub origin: String,
    /// Short name: a plain file-name component (used for output folders).
    pub name: String,
    /// What the scenario is.
    pub description: String,
    /// Rates and duration.
    pub time: TimeSpec,
    /// The UAVs (the scenario files give one).
    pub uavs: Vec<UavSpec>,
    /// The obstacles' true motion.
    pub obstacles: Vec<ObstacleTrack>,
    /// The wind (calm: [`WindSpec::CALM`]).
    pub wind: WindSpec,
    /// Each UAV's sensing of the traffic (`None`: the true states,
    /// Assumption 3).
    pub sensing: Option<SensingSpec>,
    /// The volumes the field scores separation by (NMAC, DAA well clear).
    pub volumes: crate::volumes::FieldVolumes,
    /// The old key names (and track headers) its files used: warnings for
    /// the user, which shape nothing.
    pub renamed: Vec<crate::renamed_key::RenamedKey>,
}

/// A validated simulation configuration. Immutable: change it through
/// [`SimConfig::to_builder`].
#[derive(Clone, Debug)]
pub struct SimConfig {
    builder: SimConfigBuilder,
    time: TimeConfig,
    uavs: Vec<UavConfig>,
    steps_per_sensing: Option<u64>,
}

/// The longest name of a scenario or UAV, bytes: it names output files
/// (`trajectory-<name>.csv`), which most file systems keep to 255 bytes.
pub const MAX_NAME_BYTES: usize = 64;

fn check_name(name: &str) -> Result<(), ConfigError> {
    let bad = name.is_empty()
        || name.len() > MAX_NAME_BYTES
        || name == "."
        || name == ".."
        || name
            .chars()
            .any(|c| matches!(c, '/' | '\\' | '\0') || c.is_control());
    if bad {
        return Err(ConfigError::relation("name", NAME_RULE));
    }
    Ok(())
}

const NAME_RULE: &str =
    "must be a plain, non-empty file name of at most 64 bytes (no `/`, `\\`, `.` or `..`)";
const _: () = assert!(MAX_NAME_BYTES == 64, "NAME_RULE says 64");

impl SimConfigBuilder {
    /// Validates everything and builds the configuration.
    pub fn build(self) -> Result<SimConfig, crate::SimError> {
        self.build_inner()
            .map_err(|e| e.into_sim_error(&self.origin))
    }

    fn build_inner(&self) -> Result<SimConfig, ConfigError> {
        check_name(&self.name)?;
        let time = TimeConfig::new(self.time)?;
        if self.uavs.is_empty() {
            return Err(ConfigError::relation(
                "aircraft",
                "must hold at least one UAV",
            ));
        }
        let mut uavs = Vec::with_capacity(self.uavs.len());
        for (i, u) in self.uavs.iter().enumerate() {
            if u.guidance.period_s != self.time.guidance_period_s {
                return Err(ConfigError::relation(
                    "time.guidance_period_s",
                    "must equal the guidance's own period",
                ));
            }
            if self.uavs[..i].iter().any(|v| v.name == u.name) {
                let e = ConfigError::relation("name", "is already the name of another UAV");
                return Err(e.for_uav(i));
            }
            uavs.push(UavConfig::new(u.clone()).map_err(|e| e.for_uav(i))?);
        }
        let intruders = self.obstacles.len() + self.uavs.len() - 1;
        let all_threats = self.uavs.iter().any(|u| {
            u.guidance.avoidance_enabled
                && u.guidance.decision == quatvo_guidance::Decision::AllThreats
        });
        if all_threats && intruders > quatvo_geometry::MAX_INTRUDERS {
            return Err(ConfigError::relation_owned(
                "obstacles",
                format!(
                    "and the other UAVs number {intruders} intruders per UAV; one decision takes at \
                     most {} (or set avoidance.decision = \"most-urgent\")",
                    quatvo_geometry::MAX_INTRUDERS
                ),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            // A path's samples were checked when it was made.
            if let Motion::Constant { p0_n, v_n } = o.motion() {
                let p = p0_n.to_array();
                ConfigError::indexed(
                    "obstacles[{i}].position_n_m",
                    i,
                    bounded(&p, MAX_POSITION_M),
                )?;
                let v = v_n.to_array();
                ConfigError::indexed(
                    "obstacles[{i}].velocity_n_m_s",
                    i,
                    bounded(&v, MAX_SPEED_M_S),
                )?;
            }
            if let Some(r) = o.protected_radius_m {
                ConfigError::indexed("obstacles[{i}].protected_radius_m", i, positive(r))?;
                ConfigError::indexed("obstacles[{i}].protected_radius_m", i, bounded(&[r], 1e6))?;
            }
        }
        ConfigError::sim(
            "wind.steady_n_m_s",
            bounded(&self.wind.steady_n.to_array(), MAX_WIND_M_S),
        )?;
        self.volumes
            .validate()
            .map_err(|(key, v)| ConfigError::Sim {
                key,
                index: None,
                problem: v.to_string(),
            })?;
        let steps_per_sensing = self
            .sensing
            .as_ref()
            .map(|s| check_sensing(s, &time))
            .transpose()?;
        let mut builder = self.clone();
        for (b, u) in builder.uavs.iter_mut().zip(&uavs) {
            b.initial = u.spec.initial;
        }
        Ok(SimConfig {
            builder,
            time,
            uavs,
            steps_per_sensing,
        })
    }
}

impl SimConfig {
    /// The old key names its scenario file used, each a one-line warning
    /// for the user ([`crate::renamed_key::RenamedKey`]'s `Display`).
    #[must_use]
    pub fn renamed_keys(&self) -> &[crate::renamed_key::RenamedKey] {
        &self.builder.renamed
    }

    /// The same configuration, noting the old key names its file used.
    #[must_use]
    pub fn with_renamed_keys(mut self, mut renamed: Vec<crate::renamed_key::RenamedKey>) -> Self {
        renamed.append(&mut self.builder.renamed);
        self.builder.renamed = renamed;
        self
    }

    /// Everything it was built from, to change and build again.
    #[must_use]
    pub fn to_builder(&self) -> SimConfigBuilder {
        self.builder.clone()
    }
    /// Where it came from (for messages).
    #[must_use]
    pub fn origin(&self) -> &str {
        &self.builder.origin
    }
    /// Its name (a plain file-name component).
    #[must_use]
    pub fn name(&self) -> &str {
        &self.builder.name
    }
    /// The clock.
    #[must_use]
    pub fn time(&self) -> &TimeConfig {
        &self.time
    }
    /// The UAVs.
    #[must_use]
    pub fn uavs(&self) -> &[UavConfig] {
        &self.uavs
    }
    /// The first UAV (the ownship).
    #[must_use]
    pub fn ownship(&self) -> &UavConfig {
        &self.uavs[0]
    }
    /// The obstacles.
    #[must_use]
    pub fn obstacles(&self) -> &[ObstacleTrack] {
        &self.builder.obstacles
    }
    /// The wind.
    #[must_use]
    pub fn wind(&self) -> &WindSpec {
        &self.builder.wind
    }
    /// The volumes the field scores separation by.
    #[must_use]
    pub fn volumes(&self) -> &crate::volumes::FieldVolumes {
        &self.builder.volumes
    }
    /// The sensing, and its period in plant steps.
    #[must_use]
    pub fn sensing(&self) -> Option<(&SensingSpec, u64)> {
        self.builder.sensing.as_ref().zip(self.steps_per_sensing)
    }
    /// Whether any UAV avoids and there is something to avoid.
    #[must_use]
    pub fn avoids_anything(&self) -> bool {
        !self.obstacles().is_empty() && self.uavs.iter().any(|u| u.guidance().avoidance_enabled)
    }
    /// The same encounter with avoidance off for every UAV (the
    /// no-avoidance twin).
    pub fn without_avoidance(&self) -> Result<Self, crate::SimError> {
        let mut b = self.to_builder();
        for u in &mut b.uavs {
            u.guidance.avoidance_enabled = false;
        }
        b.build()
    }
}

/// Validates the sensing; returns its period in plant steps (a whole
/// number of them, at least one).
fn check_sensing(s: &SensingSpec, time: &TimeConfig) -> Result<u64, ConfigError> {
    s.validate().map_err(|(key, v)| ConfigError::Sim {
        key,
        index: None,
        problem: v.to_string(),
    })?;
    let r = s.period_s / time.spec.plant_step_s;
    let n = r.round();
    if !(n >= 1.0 && (r - n).abs() <= 1e-6 * n && n <= time.max_steps as f64) {
        return Err(ConfigError::relation_owned(
            "sensing.period_s",
            format!("must be a whole number (at least 1) of plant steps, got {r:.6} of them"),
        ));
    }
    if s.latency_s >= time.spec.duration_s {
        return Err(ConfigError::relation_owned(
            "sensing.latency_s",
            format!(
                "must be shorter than `time.duration_s` ({} s): no measurement would arrive",
                time.spec.duration_s
            ),
        ));
    }
    Ok(n as u64)
}

/// The law options by name, for the file layer.
pub fn law_options(as_printed: bool) -> LawOptions {
    if as_printed {
        LawOptions::AS_PRINTED
    } else {
        LawOptions::QUATVO
    }
}
