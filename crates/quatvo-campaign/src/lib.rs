//! quatvo-campaign: encounter campaigns, the field's way of judging an
//! avoidance system (fast-time Monte Carlo over many encounters, paired
//! arms, risk ratios).
//!
//! Owns the campaign file schema ([`Campaign`]), encounter draws keyed by
//! (seed, index) ([`draw()`]), the placement of the intruder against the
//! ownship's unequipped path and the flight of one arm to the early end
//! ([`encounter`]), the campaign's parallel run and summary
//! ([`campaign`]), the SHA-256 of every input a result is of
//! ([`provenance`]), shards and their merge ([`shard`]), and the
//! statistics ([`stats`]: Wilson intervals, the paired risk ratio,
//! Garwood's Poisson interval). Airspace files and their runs:
//! [`airspace_file`] ([`AirspaceRun`]), [`airspace_run`] (each arm, the
//! summary: losses per flight hour, the domino effect; the cells a folder
//! holds); checkpoints for `--resume` ([`checkpoint`]).
//!
//! With the default feature `outputs`: the campaign folder (runs.parquet,
//! summary.md and its plots: [`report`], [`rows`]) and shards ([`shard`]);
//! an airspace's folder, its shards, resume and merge (`airspace_out`,
//! `airspace_plot`, `airspace_shard`, `airspace_tracks`: each cell's
//! top view).
//!
//! Knows nothing about command lines or output formats beyond its own
//! summary's schema and folder.
//!
//! Invariants: encounter i depends only on (seed, i); results come in
//! encounter order whatever the thread count; every arm flies the same
//! encounters (paired).
//!
//! ```
//! use quatvo_campaign::stats::{wilson, Z95};
//! // 3 losses of separation in 1,000 encounters: the rate's 95 % interval.
//! let [lo, hi] = wilson(3, 1000, Z95);
//! assert!(lo > 0.0 && hi < 0.01);
//! ```

pub mod airspace_file;
#[cfg(feature = "outputs")]
pub mod airspace_out;
#[cfg(feature = "outputs")]
pub mod airspace_plot;
pub mod airspace_run;
#[cfg(feature = "outputs")]
pub mod airspace_shard;
#[cfg(feature = "outputs")]
pub mod airspace_tracks;
mod branch;
pub mod campaign;
pub mod checkpoint;
pub mod draw;
pub mod encounter;
pub mod error;
pub mod external;
pub mod file;
pub mod orca;
pub mod provenance;
#[cfg(feature = "outputs")]
pub mod report;
#[cfg(feature = "outputs")]
pub mod rows;
#[cfg(feature = "outputs")]
pub mod shard;
pub mod stats;
pub mod table;
pub mod vertical;

pub use airspace_file::{AirspaceFile, AirspaceRun};
pub use airspace_run::{AirspaceInfo, AirspaceSummary, fly_arm};
pub use campaign::{
    ArmSummary, Row, Summary, base_of, encounter_config, fly_range, fly_range_until, summarise,
};
pub use draw::{Draw, draw};
pub use encounter::ARM_VERTICAL_BOUND_M;
pub use file::{Arm, Campaign, CampaignError, CampaignFile, GeometrySection, IntrudersAvoid, Span};
pub use provenance::{InputFile, Provenance};
