//! The error types of `quatvo-sim`: [`SimError`], what callers see, and
//! `ConfigError`, what validation finds. Each parameter's check names its
//! scenario key, so a `ConfigError` becomes a [`SimError::Invalid`] with no
//! table between them.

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
/// Every parameter's error names its scenario key where it is checked
/// (this crate's by [`ConfigError::Sim`]'s key, the lower crates' by their
/// [`quatvo_math::require::Param`]); nothing maps one name to another.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ConfigError {
    /// A parameter defined in this crate, by its scenario key (`{i}` takes
    /// the index).
    Sim {
        key: &'static str,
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

impl ConfigError {
    pub(crate) fn sim<T>(key: &'static str, r: Result<T, Violation>) -> Result<T, Self> {
        r.map_err(|v| Self::Sim {
            key,
            index: None,
            problem: v.to_string(),
        })
    }

    pub(crate) fn indexed<T>(
        key: &'static str,
        i: usize,
        r: Result<T, Violation>,
    ) -> Result<T, Self> {
        r.map_err(|v| Self::Sim {
            key,
            index: Some(i),
            problem: v.to_string(),
        })
    }

    pub(crate) fn relation(key: &'static str, problem: &str) -> Self {
        Self::relation_owned(key, problem.to_owned())
    }

    pub(crate) fn relation_owned(key: &'static str, problem: String) -> Self {
        Self::Sim {
            key,
            index: None,
            problem,
        }
    }

    /// The scenario key and the problem, in the key's unit; `None` for an
    /// aircraft model's own error.
    fn key_and_problem(&self) -> Option<(String, String)> {
        Some(match self {
            Self::Sim {
                key,
                index,
                problem,
            } => {
                let at = index.map_or(String::new(), |i| i.to_string());
                (key.replace("{i}", &at), problem.clone())
            }
            Self::Guidance(e) => (e.param().key.to_owned(), e.problem_in_key_unit()),
            Self::Control(ControlError::InvalidParameter { param, violation }) => {
                (param.key.to_owned(), param.shown(*violation).to_string())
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
        match (self.key_and_problem(), self) {
            (Some((key, problem)), _) => SimError::Invalid {
                file: file.to_owned(),
                key,
                problem,
            },
            (None, Self::Aircraft(source)) => SimError::Aircraft {
                file: file.to_owned(),
                source,
            },
            // A control law's input check, never a parameter's: a defect
            // (the fuzz counts it).
            (None, other) => SimError::Invalid {
                file: file.to_owned(),
                key: "(unmapped)".into(),
                problem: format!("{other:?}"),
            },
        }
    }
}
