//! The one error type of `quatvo-dynamics`.

/// Everything that can go wrong in the dynamics layer: bad aircraft files,
/// invalid parameters, non-finite states or inputs, and infeasible trims.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// An aircraft file could not be read.
    #[error("{path}: cannot read aircraft file: {message}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        message: String,
    },
    /// An aircraft file is not valid TOML for the schema (unknown or missing
    /// key, wrong type).
    #[error("{origin}: {message}")]
    Parse {
        /// The file (or built-in model name) the text came from.
        origin: String,
        /// The parser's message, which names the key.
        message: String,
    },
    /// A parameter is out of its valid range.
    #[error("{origin}: `{field}` {problem}")]
    InvalidParameter {
        /// The file (or built-in model name) the parameter came from.
        origin: String,
        /// The key, as written in the file (e.g. `mass.mass_kg`).
        field: String,
        /// What is wrong with it.
        problem: String,
    },
    /// No built-in aircraft has this name.
    #[error("unknown aircraft model `{name}` (built-in models: {known})")]
    UnknownModel {
        /// The name asked for.
        name: String,
        /// The names that exist.
        known: String,
    },
    /// An input to the plant is NaN or infinite.
    #[error("non-finite plant input `{input}`")]
    NonFiniteInput {
        /// Which input.
        input: &'static str,
    },
    /// The integrated state became NaN or infinite.
    #[error("non-finite aircraft state `{variable}`")]
    NonFiniteState {
        /// Which state variable.
        variable: &'static str,
    },
    /// A step size or other call argument is invalid.
    #[error("invalid argument `{name}`: {problem}")]
    InvalidArgument {
        /// The argument.
        name: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// No trim exists within the aircraft's limits.
    #[error("no trim: {reason}")]
    TrimInfeasible {
        /// Why.
        reason: String,
    },
}
