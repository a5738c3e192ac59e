//! The one error type of `quatvo-campaign`: campaign files, tables of
//! encounters, shards and merges. Every variant names its file and key.

/// What is wrong with a campaign file, a shard or a merge; the errors of
/// the layers below are its sources.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// The flight was stopped before it was done (Ctrl-C).
    #[error("interrupted: no result was written")]
    Interrupted,
    /// The checkpoints of an interrupted run cannot be resumed, or their
    /// folder cannot be written (the message names it and says why).
    #[error("{0}")]
    Checkpoint(String),
    /// A file could not be read.
    #[error(transparent)]
    Input(#[from] quatvo_io::input::InputError),
    /// A folder is not a campaign or shard folder.
    #[error("{dir}: not a campaign folder (no readable shard.json): {source}")]
    NotAFolder {
        /// The folder.
        dir: String,
        /// Why shard.json could not be read.
        #[source]
        source: quatvo_io::input::InputError,
    },
    /// A campaign folder could not be written.
    #[error("{path}: {source}")]
    Write {
        /// The folder.
        path: String,
        /// The writer's error.
        #[source]
        source: Box<quatvo_sim::SimError>,
    },
    /// runs.parquet could not be read back.
    #[error("{path}: {problem}")]
    Rows {
        /// The file.
        path: String,
        /// The reader's message.
        problem: String,
    },
    /// Not valid TOML for the schema (the parser's message names the key).
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// The parser's message.
        message: String,
    },
    /// A value is out of range.
    #[error("{file}: `{key}` {problem}")]
    Invalid {
        /// The file.
        file: String,
        /// The key, as written.
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// The base scenario does not load, or an encounter of it cannot be
    /// flown.
    #[error("{file}: `base`: {source}")]
    Base {
        /// The campaign file.
        file: String,
        /// The scenario loader's or the simulator's error.
        #[source]
        source: Box<quatvo_sim::SimError>,
    },
}
