//! `quatvo.airspace`'s native half: an airspace file flown into its output
//! folder by `quatvo_campaign::airspace_out`, the code the command line
//! uses, so the folder holds the same bytes; Ctrl-C stops it within a
//! simulated minute (nothing is written; [`crate::interrupt`]).

use crate::CampaignError;
use pyo3::prelude::*;
use quatvo_campaign::AirspaceRun;
use quatvo_campaign::airspace_out::ArmProgress;
use quatvo_campaign::airspace_shard::{self, FlyOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

fn err(e: impl std::fmt::Display) -> PyErr {
    CampaignError::new_err(e.to_string())
}

/// Flies the airspace file `path` (or shard `k` of `n` of its cells) into
/// `out` on `threads` threads (None: one per core), the GIL released,
/// going on from the cells of an interrupted run with `resume`; returns
/// summary.json's text.
#[pyfunction]
#[pyo3(signature = (path, out, threads, shard, resume, progress=None))]
pub fn run_airspace(
    py: Python<'_>,
    path: &str,
    out: &str,
    threads: Option<i64>,
    shard: Option<(i64, i64)>,
    resume: bool,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<String> {
    let threads = crate::interrupt::threads(threads)?;
    let shard = match shard {
        None => None,
        Some((k, n)) if k >= 1 && n >= 1 => Some((k as u64, n as u64)),
        Some((k, n)) => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "`shard` must be (k, n) with 1 <= k <= n, got ({k}, {n})"
            )));
        }
    };
    let opts = FlyOptions { shard, resume };
    let run = AirspaceRun::from_path(Path::new(path)).map_err(err)?;
    let base = Path::new(path)
        .parent()
        .unwrap_or(Path::new("."))
        .join(&run.file.base);
    let target = Path::new(out);
    quatvo_io::output::check_target(target)
        .and_then(|()| quatvo_io::output::check_not_input(target, &[Path::new(path), &base]))
        .map_err(err)?;
    let target = target.to_owned();
    let cells = (run.densities.len() * run.arms.len()) as u64;
    let (k, n) = opts.shard.unwrap_or((1, 1));
    let range = quatvo_campaign::shard::shard_range(cells, k, n).unwrap_or(0..cells);
    let duration_s = run.file.traffic.duration_s;
    let total_s = ((range.end - range.start) as f64 * duration_s).round() as u64;
    let panicked = "the airspace's flight panicked";
    crate::interrupt::run_polling(py, panicked, progress.as_ref(), move |flag, report| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| e.to_string())?;
        // Progress in simulated seconds over the shard's cells.
        let mut finished = 0.0;
        let mut go = |label: &str, event: ArmProgress<'_>| {
            let now = match event {
                ArmProgress::Start => finished,
                ArmProgress::Step(a) => finished + a.time_s(),
                ArmProgress::Done | ArmProgress::Kept => {
                    finished += duration_s;
                    finished
                }
            };
            report.set(now.round() as u64, total_s, label);
            !flag.load(Ordering::Relaxed)
        };
        pool.install(|| airspace_shard::fly_to_dir(&run, &target, opts, &mut go))
            .map_err(|e| e.to_string())
            .and_then(|s| serde_json::to_string_pretty(&s).map_err(|e| e.to_string()))
    })?
    .map_err(err)
}

/// Merges the shards' folders `dirs` into `out`; returns summary.json's
/// text.
#[pyfunction]
pub fn merge_airspace(py: Python<'_>, dirs: Vec<String>, out: &str) -> PyResult<String> {
    let dirs: Vec<PathBuf> = dirs.into_iter().map(PathBuf::from).collect();
    let out = PathBuf::from(out);
    py.detach(|| airspace_shard::merge(&dirs, &out))
        .map_err(err)
        .and_then(|s| serde_json::to_string_pretty(&s).map_err(err))
}
