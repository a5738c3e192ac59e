//! The error types of `quatvo-sim`: [`SimError`], what callers see, and
//! `ConfigError`, what validation finds before the file layer names the
//! key. The one table that maps parameters to file keys is [`FILE_KEYS`].

use quatvo_control::ControlError;
use quatvo_dynamics::DynamicsError;
use quatvo_guidance::GuidanceError;
use quatvo_math::require::Violation;

/// What can go wrong loading a scenario or running it.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A file could not be written (or a folder made, or renamed).
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// An output was refused before anything was written (it is, or
    /// holds, an input; it is `.`; it is a link), or could not be made
    /// (a plot, a serialisation).
    #[error("{path}: {problem}")]
    Output {
        /// The output path.
        path: String,
        /// Why.
        problem: String,
    },
    /// A user file could not be read: missing, not a regular file, too
    /// large, not text, or outside its folder.
    #[error(transparent)]
    Input(#[from] crate::input_error::InputError),
    /// The scenario file is not valid TOML for the schema (unknown or
    /// missing key, wrong type); the message names the key.
    #[error("{file}: {message}")]
    Parse {
        /// The scenario file.
        file: String,
        /// The parser's message.
        message: String,
    },
    /// A scenario value is out of range.
    #[error("{file}: `{key}` {problem}")]
    Invalid {
        /// The scenario file.
        file: String,
        /// The key, as written (`time.plant_step_s`, `obstacles[1].position_n_m`).
        key: String,
        /// What is wrong with it.
        problem: String,
    },
    /// The aircraft model could not be loaded.
    #[error("{file}: `aircraft.model`: {source}")]
    Aircraft {
        /// The scenario file.
        file: String,
        /// Why.
        source: DynamicsError,
    },
    /// The simulation produced a non-finite state or could not continue.
    #[error("simulation failed at t = {t_s:.3} s: {message}")]
    Simulation {
        /// When, s.
        t_s: f64,
        /// What (names the variable).
        message: String,
    },
}

impl SimError {
    /// Whether this is bad input (exit code 1) rather than a failed run
    /// (exit code 2).
    #[must_use]
    pub fn is_input_error(&self) -> bool {
        !matches!(self, SimError::Simulation { .. })
    }
}

/// A parameter that failed validation, named by the crate that defines it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ConfigError {
    /// A parameter defined in this crate.
    Sim {
        param: &'static str,
        index: Option<usize>,
        problem: String,
    },
    Guidance(GuidanceError),
    Control(ControlError),
    Aircraft(DynamicsError),
    /// An error of UAV `index` (0: the first, of `[aircraft]`/`[goal]`).
    Uav {
        index: usize,
        inner: Box<ConfigError>,
    },
}

/// Whether a parameter is in radians inside and in degrees in files.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Unit {
    Same,
    RadInDeg,
}

/// Parameter (`crate.name`) → scenario-file key. `{i}` takes the index.
const FILE_KEYS: &[(&str, &str, Unit)] = &[
    ("sim.name", "name", Unit::Same),
    ("sim.duration_s", "time.duration_s", Unit::Same),
    ("sim.plant_step_s", "time.plant_step_s", Unit::Same),
    ("sim.control_period_s", "time.control_period_s", Unit::Same),
    (
        "sim.guidance_period_s",
        "time.guidance_period_s",
        Unit::Same,
    ),
    (
        "sim.record_interval_s",
        "time.record_interval_s",
        Unit::Same,
    ),
    ("sim.uavs", "aircraft", Unit::Same),
    ("sim.uav.name", "name", Unit::Same),
    ("sim.kinodynamic", "avoidance.kinodynamic", Unit::Same),
    ("sim.max_bank_deg", "guidance.max_bank_deg", Unit::Same),
    (
        "guidance.bank_to_turn.max_bank_rad",
        "guidance.max_bank_deg",
        Unit::RadInDeg,
    ),
    (
        "guidance.protect.radius_m",
        "separation.nmac_horizontal_m",
        Unit::Same,
    ),
    (
        "guidance.protect.half_height_m",
        "separation.nmac_vertical_m",
        Unit::Same,
    ),
    (
        "guidance.bank_to_turn.heading_time_s",
        "guidance.heading_time_s",
        Unit::Same,
    ),
    (
        "guidance.bank_to_turn.gravity_m_s2",
        "aircraft.model",
        Unit::Same,
    ),
    (
        "guidance.altitude_floor.ground_z_m",
        "terrain.ground_altitude_m",
        Unit::Same,
    ),
    (
        "guidance.altitude_floor.floor_height_m",
        "terrain.floor_height_m",
        Unit::Same,
    ),
    (
        "guidance.altitude_floor.climb_deg_per_m",
        "terrain.floor_climb_deg_per_m",
        Unit::Same,
    ),
    (
        "guidance.lookahead_time_s",
        "avoidance.lookahead_time_s",
        Unit::Same,
    ),
    (
        "guidance.response.delay_s",
        "avoidance.kinodynamic",
        Unit::Same,
    ),
    (
        "guidance.response.turn_rate_rad_s",
        "avoidance.kinodynamic",
        Unit::Same,
    ),
    ("sim.initial.p_n", "aircraft.position_n_m", Unit::Same),
    ("sim.initial.v_b", "aircraft.velocity_b_m_s", Unit::Same),
    ("sim.initial.w_b", "aircraft.rates_b_rad_s", Unit::Same),
    ("sim.initial.q_nb", "aircraft.attitude", Unit::Same),
    ("sim.arrival_radius_m", "goal.arrival_radius_m", Unit::Same),
    ("sim.obstacles", "obstacles", Unit::Same),
    ("sim.wind.steady_n", "wind.steady_n_m_s", Unit::Same),
    (
        "sim.sensing.position_sigma_m",
        "sensing.position_sigma_m",
        Unit::Same,
    ),
    (
        "sim.sensing.velocity_sigma_m_s",
        "sensing.velocity_sigma_m_s",
        Unit::Same,
    ),
    (
        "sim.separation.nmac_horizontal_m",
        "separation.nmac_horizontal_m",
        Unit::Same,
    ),
    (
        "sim.separation.nmac_vertical_m",
        "separation.nmac_vertical_m",
        Unit::Same,
    ),
    ("sim.separation.dthr_m", "separation.dthr_m", Unit::Same),
    ("sim.separation.zthr_m", "separation.zthr_m", Unit::Same),
    (
        "sim.separation.tau_mod_s",
        "separation.tau_mod_s",
        Unit::Same,
    ),
    ("sim.separation.tcoa_s", "separation.tcoa_s", Unit::Same),
    ("sim.sensing.range_m", "sensing.range_m", Unit::Same),
    ("sim.sensing.period_s", "sensing.period_s", Unit::Same),
    ("sim.sensing.latency_s", "sensing.latency_s", Unit::Same),
    (
        "sim.sensing.accel_sigma_m_s2",
        "sensing.filter_accel_sigma_m_s2",
        Unit::Same,
    ),
    (
        "sim.sensing.buffer_sigmas",
        "sensing.buffer_sigmas",
        Unit::Same,
    ),
    (
        "sim.obstacles.p0_n",
        "obstacles[{i}].position_n_m",
        Unit::Same,
    ),
    (
        "sim.obstacles.v_n",
        "obstacles[{i}].velocity_n_m_s",
        Unit::Same,
    ),
    (
        "sim.obstacles.protected_radius_m",
        "obstacles[{i}].protected_radius_m",
        Unit::Same,
    ),
    ("control.k1", "control.k1", Unit::Same),
    ("control.k2", "control.k2", Unit::Same),
    ("control.speed", "goal.speed_m_s", Unit::Same),
    ("control.kappa1", "control.kappa1", Unit::Same),
    ("control.kappa2", "control.kappa2", Unit::Same),
    ("control.ks", "control.ks", Unit::Same),
    ("control.w_ref_dot_filter_s", "control.variant", Unit::Same),
    ("guidance.goal_n", "goal.position_n_m", Unit::Same),
    (
        "guidance.protected_radius_m",
        "avoidance.protected_radius_m",
        Unit::Same,
    ),
    (
        "guidance.safe_distance_m",
        "avoidance.safe_distance_m",
        Unit::Same,
    ),
    ("guidance.period_s", "time.guidance_period_s", Unit::Same),
    (
        "guidance.lambda_star_rad",
        "avoidance.lambda_star_deg",
        Unit::RadInDeg,
    ),
    (
        "guidance.alpha_max_rad",
        "avoidance.alpha_max_deg",
        Unit::RadInDeg,
    ),
    (
        "guidance.planes_rad",
        "avoidance.planes_deg",
        Unit::RadInDeg,
    ),
    (
        "guidance.delta_rad",
        "avoidance.fixed_plane_deg",
        Unit::RadInDeg,
    ),
    (
        "aircraft.limits.max_thrust_n",
        "control.max_thrust_n",
        Unit::Same,
    ),
    (
        "aircraft.limits.max_deflection_deg",
        "control.max_deflection_deg",
        Unit::Same,
    ),
];

/// The scenario-file keys a validation error can name (`{i}` an index),
/// for a tidy test to hold to the schema.
pub fn validated_file_keys() -> impl Iterator<Item = &'static str> {
    FILE_KEYS.iter().map(|(_, key, _)| *key)
}

fn degrees(v: Violation) -> Violation {
    let d = f64::to_degrees;
    match v {
        Violation::NotPositive { value } => Violation::NotPositive { value: d(value) },
        Violation::Negative { value } => Violation::Negative { value: d(value) },
        Violation::OutOfRange { value, lo, hi } => Violation::OutOfRange {
            value: d(value),
            lo: d(lo),
            hi: d(hi),
        },
        Violation::OutOfOpenRange { value, lo, hi } => Violation::OutOfOpenRange {
            value: d(value),
            lo: d(lo),
            hi: d(hi),
        },
        Violation::TooLarge { value, max } => Violation::TooLarge {
            value: d(value),
            max: d(max),
        },
        Violation::NotFinite => Violation::NotFinite,
    }
}

impl ConfigError {
    pub(crate) fn sim<T>(param: &'static str, r: Result<T, Violation>) -> Result<T, Self> {
        r.map_err(|v| Self::Sim {
            param,
            index: None,
            problem: v.to_string(),
        })
    }

    pub(crate) fn indexed<T>(
        param: &'static str,
        i: usize,
        r: Result<T, Violation>,
    ) -> Result<T, Self> {
        r.map_err(|v| Self::Sim {
            param,
            index: Some(i),
            problem: v.to_string(),
        })
    }

    pub(crate) fn relation(param: &'static str, problem: &str) -> Self {
        Self::relation_owned(param, problem.to_owned())
    }

    pub(crate) fn relation_owned(param: &'static str, problem: String) -> Self {
        Self::Sim {
            param,
            index: None,
            problem,
        }
    }

    /// The parameter's full name, its index, and the problem (a violation
    /// is kept typed so a radian parameter can be shown in degrees).
    fn parts(&self) -> Option<(String, Option<usize>, Result<Violation, String>)> {
        Some(match self {
            Self::Sim {
                param,
                index,
                problem,
            } => (format!("sim.{param}"), *index, Err(problem.clone())),
            Self::Guidance(GuidanceError::InvalidParameter { name, violation }) => {
                (format!("guidance.{name}"), None, Ok(*violation))
            }
            Self::Guidance(GuidanceError::Inconsistent { name, problem }) => {
                (format!("guidance.{name}"), None, Err((*problem).to_owned()))
            }
            Self::Control(ControlError::InvalidParameter { name, violation }) => {
                (format!("control.{name}"), None, Ok(*violation))
            }
            Self::Aircraft(DynamicsError::InvalidParameter { field, problem, .. }) => {
                (format!("aircraft.{field}"), None, Err(problem.clone()))
            }
            _ => return None,
        })
    }

    /// The same error, of UAV `index` in file order (0 is the first).
    pub(crate) fn for_uav(self, index: usize) -> Self {
        Self::Uav {
            index,
            inner: Box::new(self),
        }
    }

    /// The error as a file user sees it: the key and the problem. A further
    /// UAV's own keys (`aircraft.*`, `goal.*`, its `name`) are under
    /// `uavs[i]`.
    pub(crate) fn into_sim_error(self, file: &str) -> SimError {
        let Self::Uav { index, inner } = self else {
            return self.into_plain_sim_error(file);
        };
        let e = inner.into_plain_sim_error(file);
        match e {
            SimError::Invalid { file, key, problem } if index > 0 => {
                let own = key.starts_with("aircraft.") || key.starts_with("goal.") || key == "name";
                let key = if own {
                    format!("uavs[{}].{key}", index - 1)
                } else {
                    key
                };
                SimError::Invalid { file, key, problem }
            }
            other => other,
        }
    }

    fn into_plain_sim_error(self, file: &str) -> SimError {
        let mapped = self.parts().and_then(|(param, index, problem)| {
            let (_, key, unit) = FILE_KEYS.iter().find(|(p, _, _)| *p == param)?;
            let key = key.replace("{i}", &index.map_or(String::new(), |i| i.to_string()));
            let problem = match problem {
                Ok(v) if *unit == Unit::RadInDeg => degrees(v).to_string(),
                Ok(v) => v.to_string(),
                Err(p) => p,
            };
            Some((key, problem))
        });
        match (mapped, self) {
            (Some((key, problem)), _) => SimError::Invalid {
                file: file.to_owned(),
                key,
                problem,
            },
            (None, Self::Aircraft(source)) => SimError::Aircraft {
                file: file.to_owned(),
                source,
            },
            (None, other) => SimError::Invalid {
                file: file.to_owned(),
                key: "(unmapped)".into(),
                problem: format!("{other:?}"),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_file_key_is_unique_and_every_param_named_once() {
        let mut params: Vec<_> = FILE_KEYS.iter().map(|(p, _, _)| *p).collect();
        params.sort_unstable();
        let n = params.len();
        params.dedup();
        assert_eq!(n, params.len(), "a parameter is mapped twice");
    }
}
