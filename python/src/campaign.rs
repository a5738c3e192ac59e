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
#[pyo3(signature = (path, k, n, encounters, threads, progress=None, policies=None, policy_sha256=None))]
#[allow(clippy::too_many_arguments)]
pub fn run_shard<'py>(
    py: Python<'py>,
    path: &str,
    k: i64,
    n: i64,
    encounters: Option<i64>,
    threads: Option<i64>,
    progress: Option<Bound<'py, PyAny>>,
    policies: Option<std::collections::BTreeMap<String, Py<PyAny>>>,
    policy_sha256: Option<std::collections::BTreeMap<String, String>>,
) -> PyResult<Parts<'py>> {
    let (k, n) = (count("k", k)?, count("n", n)?);
    let encounters = encounters.map(|e| count("encounters", e)).transpose()?;
    let threads = crate::interrupt::threads(threads)?;
    // Read once up front for its warnings (the flight reads it again).
    let (c, _, _) = shard::load(Path::new(path), encounters).map_err(err)?;
    crate::run::warn_renamed(py, &c.base_renamed)?;
    let range = shard::shard_range(c.count, k, n).map_err(err)?;
    let total = range.end - range.start;
    let failure = crate::policy::Failure::default();
    let external = policies.map(|p| external_arms(p, policy_sha256.unwrap_or_default(), &failure));
    let shard = fly_interruptible(
        py,
        path,
        encounters,
        (k, n, total),
        threads,
        progress.as_ref(),
        (external, failure.clone()),
    );
    failure.raise()?;
    parts(py, &shard?)
}

/// The external arms of `policies` (arm name → callable), their code's
/// digests `sha256` (arm name → hex), their errors to `failure`.
fn external_arms(
    policies: std::collections::BTreeMap<String, Py<PyAny>>,
    sha256: std::collections::BTreeMap<String, String>,
    failure: &crate::policy::Failure,
) -> quatvo_campaign::external::ExternalArms {
    let inputs = policies
        .keys()
        .map(|name| quatvo_campaign::InputFile {
            role: "policy".into(),
            path: name.clone(),
            sha256: sha256.get(name).cloned().unwrap_or_default(),
        })
        .collect();
    let failure = failure.clone();
    let make = move |name: &str, g: &quatvo_guidance::GuidanceConfig| {
        let f = policies
            .get(name)
            .ok_or_else(|| format!("no Python callable was given for `{name}`"))?;
        let f = Python::attach(|py| f.clone_ref(py));
        let source = crate::policy::PyPolicy::new(f, g, failure.clone());
        Ok(Box::new(source) as Box<dyn quatvo_guidance::VelocitySource>)
    };
    quatvo_campaign::external::ExternalArms {
        make: std::sync::Arc::new(make),
        inputs,
    }
}

/// Shard `k` of `n` (of `total` encounters) flown interruptibly
/// ([`crate::interrupt::run_polling`]): on Ctrl-C no further encounter
/// starts; `progress(done, total, "encounters")` is told how many are
/// flown.
fn fly_interruptible(
    py: Python<'_>,
    path: &str,
    encounters: Option<u64>,
    (k, n, total): (u64, u64, u64),
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
    (external, failure): (
        Option<quatvo_campaign::external::ExternalArms>,
        crate::policy::Failure,
    ),
) -> PyResult<Shard> {
    use std::sync::atomic::{AtomicU64, Ordering};
    let owned = path.to_owned();
    let panicked = "the campaign's flight panicked";
    crate::interrupt::run_polling(py, panicked, progress, move |flag, report| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| e.to_string())?;
        let flown = AtomicU64::new(0);
        report.set(0, total, "encounters");
        let tick = || {
            report.set(
                flown.fetch_add(1, Ordering::Relaxed) + 1,
                total,
                "encounters",
            )
        };
        let stop = || flag.load(Ordering::Relaxed) || failure.stop.load(Ordering::Relaxed);
        pool.install(|| {
            Shard::fly_external(
                Path::new(&owned),
                encounters,
                (k, n),
                (&tick, &stop),
                external,
            )
        })
        .map_err(|e| e.to_string())
    })?
    .map_err(err)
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

/// The most encounters `draws` gives at once (10⁷ rows, about 720 MB).
const MAX_DRAWS: u64 = 10_000_000;

/// The first `n` encounters of the campaign file `path` (all of them:
/// `None`), as drawn or as its table gives them, without flying them: one
/// numpy column per quantity, named as a table of encounters names them
/// (`id`, the six `[geometry]` keys with the angle in degrees, `side`),
/// and `noise_seed`. A drawn encounter that would start within d_safe is
/// drawn again when it is flown (runs.parquet's `redraws`); these are the
/// first draws.
#[pyfunction]
#[pyo3(signature = (path, n))]
pub fn draws<'py>(
    py: Python<'py>,
    path: &str,
    n: Option<i64>,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    use numpy::PyArray1;
    let c = quatvo_campaign::Campaign::from_path(Path::new(path)).map_err(err)?;
    let n = match n {
        None => c.count,
        Some(v) => count("n", v)?,
    };
    if n > MAX_DRAWS || (c.table.is_some() && n > c.count) {
        return Err(err(format!(
            "`n` is {n}: at most {} here",
            if c.table.is_some() {
                c.count
            } else {
                MAX_DRAWS
            }
        )));
    }
    let d: Vec<quatvo_campaign::Draw> = (0..n).filter_map(|i| c.draw(i)).collect();
    let out = pyo3::types::PyDict::new(py);
    let f = |g: fn(&quatvo_campaign::Draw) -> f64| d.iter().map(g).collect::<Vec<f64>>();
    let ids: Vec<u64> = d.iter().map(|x| x.table_id.unwrap_or(x.index)).collect();
    out.set_item("id", PyArray1::from_vec(py, ids))?;
    out.set_item(
        "time_to_cpa_s",
        PyArray1::from_vec(py, f(|x| x.time_to_cpa_s)),
    )?;
    out.set_item(
        "horizontal_miss_m",
        PyArray1::from_vec(py, f(|x| x.horizontal_miss_m)),
    )?;
    out.set_item("side", PyArray1::from_vec(py, f(|x| x.side)))?;
    out.set_item(
        "vertical_miss_m",
        PyArray1::from_vec(py, f(|x| x.vertical_miss_m)),
    )?;
    let deg = f(|x| x.approach_angle_rad.to_degrees());
    out.set_item("approach_angle_deg", PyArray1::from_vec(py, deg))?;
    out.set_item(
        "intruder_speed_m_s",
        PyArray1::from_vec(py, f(|x| x.intruder_speed_m_s)),
    )?;
    out.set_item(
        "intruder_climb_m_s",
        PyArray1::from_vec(py, f(|x| x.intruder_climb_m_s)),
    )?;
    let rate = f(|x| x.manoeuvre.turn_rate_rad_s.to_degrees());
    out.set_item("intruder_turn_rate_deg_s", PyArray1::from_vec(py, rate))?;
    out.set_item(
        "intruder_climb_change_m_s",
        PyArray1::from_vec(py, f(|x| x.manoeuvre.climb_change_m_s)),
    )?;
    out.set_item(
        "manoeuvre_before_cpa_s",
        PyArray1::from_vec(py, f(|x| x.manoeuvre.before_cpa_s)),
    )?;
    let seeds: Vec<u64> = d.iter().map(|x| x.noise_seed).collect();
    out.set_item("noise_seed", PyArray1::from_vec(py, seeds))?;
    Ok(out)
}
