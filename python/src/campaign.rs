//! `quatvo.campaign`'s native half: a shard flown in memory, and shards as
//! (shard.json text, runs.parquet bytes) pairs, which pickle and travel
//! between processes; folders written by `quatvo_campaign::shard`, the
//! code the command line uses, so they hold the same bytes.

use crate::CampaignError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use quatvo_campaign::shard::{self, Shard, ShardInfo};
use std::path::Path;

/// A shard as Python sees it: (shard.json text, runs.parquet bytes,
/// summary.json text).
type Parts<'py> = (String, Bound<'py, PyBytes>, String);

fn err(e: impl std::fmt::Display) -> PyErr {
    CampaignError::new_err(e.to_string())
}

fn parts<'py>(py: Python<'py>, s: &Shard) -> PyResult<Parts<'py>> {
    let parquet =
        quatvo_campaign::rows::to_parquet(&s.rows, s.summary.seed, &s.summary.provenance.digest)
            .map_err(err)?;
    let summary = serde_json::to_string_pretty(&s.summary).map_err(err)?;
    Ok((s.info_json(), PyBytes::new(py, &parquet), summary))
}

fn from_parts(info_json: &str, parquet: Vec<u8>) -> PyResult<Shard> {
    let info: ShardInfo =
        serde_json::from_str(info_json).map_err(|e| err(format!("shard.json: {e}")))?;
    let rows = quatvo_campaign::rows::from_parquet_bytes(parquet)
        .map_err(|e| err(format!("runs.parquet: {e}")))?;
    Shard::from_parts(info, rows).map_err(err)
}

/// A whole-number argument as u64, or an error naming it.
fn count(name: &str, v: i64) -> PyResult<u64> {
    u64::try_from(v).map_err(|_| err(format!("`{name}` must be a whole number ≥ 1, got {v}")))
}

/// Flies shard `k` of `n` (1 ≤ k ≤ n) of the campaign file `path` on
/// `threads` threads (None: one per core), with the GIL released. Counts
/// come in as i64 so that a negative one gets an error naming it; the
/// ranges themselves are checked where they are defined (`shard_range`,
/// the campaign file's `encounters`).
#[pyfunction]
#[pyo3(signature = (path, k, n, encounters, threads))]
pub fn run_shard<'py>(
    py: Python<'py>,
    path: &str,
    k: i64,
    n: i64,
    encounters: Option<i64>,
    threads: Option<i64>,
) -> PyResult<Parts<'py>> {
    let (k, n) = (count("k", k)?, count("n", n)?);
    let encounters = encounters.map(|e| count("encounters", e)).transpose()?;
    let threads = match threads {
        None => None,
        Some(t @ 1..=1024) => Some(t as usize),
        Some(t) => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "`threads` must be from 1 to 1024, got {t}"
            )));
        }
    };
    // Read once up front for its warnings (the flight reads it again).
    let (c, _, _) = shard::load(Path::new(path), encounters).map_err(err)?;
    crate::run::warn_renamed(py, &c.base_renamed)?;
    let shard = py.detach(|| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| e.to_string())?;
        pool.install(|| Shard::fly(Path::new(path), encounters, k, n))
            .map_err(|e| e.to_string())
    });
    parts(py, &shard.map_err(err)?)
}

/// Writes a shard's folder `out` as one set (runs.parquet, summary.json,
/// summary.md, the plots, shard.json).
#[pyfunction]
pub fn write_shard(py: Python<'_>, info_json: &str, parquet: Vec<u8>, out: &str) -> PyResult<()> {
    let s = from_parts(info_json, parquet)?;
    py.detach(|| s.write(Path::new(out))).map_err(err)
}

/// Reads a shard's (or a whole campaign's) folder.
#[pyfunction]
pub fn read_shard<'py>(py: Python<'py>, dir: &str) -> PyResult<Parts<'py>> {
    let s = Shard::read(Path::new(dir)).map_err(err)?;
    parts(py, &s)
}

/// Merges shards given as (shard.json text, runs.parquet bytes) pairs, in
/// any order, into the whole campaign.
#[pyfunction]
pub fn merge_shards<'py>(py: Python<'py>, shards: Vec<(String, Vec<u8>)>) -> PyResult<Parts<'py>> {
    let list = shards
        .into_iter()
        .map(|(info, parquet)| from_parts(&info, parquet))
        .collect::<PyResult<Vec<_>>>()?;
    let whole = py.detach(|| shard::merge(list)).map_err(err)?;
    parts(py, &whole)
}
