//! `quatvo.airspace`'s native half: an airspace file flown into its output
//! folder by `quatvo_campaign::airspace_out`, the code the command line
//! uses, so the folder holds the same bytes; Ctrl-C stops it within a
//! simulated minute (nothing is written; [`crate::interrupt`]).

use crate::CampaignError;
use pyo3::prelude::*;
use quatvo_campaign::AirspaceRun;
use quatvo_campaign::airspace_out::{ArmProgress, fly_to_dir};
use std::path::Path;
use std::sync::atomic::Ordering;

fn err(e: impl std::fmt::Display) -> PyErr {
    CampaignError::new_err(e.to_string())
}

/// Flies the airspace file `path` into `out` on `threads` threads (None:
/// one per core), the GIL released; returns summary.json's text.
#[pyfunction]
#[pyo3(signature = (path, out, threads))]
pub fn run_airspace(
    py: Python<'_>,
    path: &str,
    out: &str,
    threads: Option<i64>,
) -> PyResult<String> {
    let threads = crate::interrupt::threads(threads)?;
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
    crate::interrupt::run_polling(py, "the airspace's flight panicked", move |flag| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| e.to_string())?;
        let mut go = |_: &str, _: ArmProgress<'_>| !flag.load(Ordering::Relaxed);
        pool.install(|| fly_to_dir(&run, &target, &mut go))
            .map_err(|e| e.to_string())
            .and_then(|s| serde_json::to_string_pretty(&s).map_err(|e| e.to_string()))
    })?
    .map_err(err)
}
