//! The one error type of `quatvo-sim`.

use quatvo_dynamics::DynamicsError;

/// What can go wrong loading a scenario or running it.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        message: String,
    },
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
        /// The key, as written (`time.plant_step`, `obstacles[1].position`).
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
