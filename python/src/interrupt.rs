//! Long flights from Python, interruptible: the work runs on a thread of
//! its own while the calling thread, with the GIL released between looks,
//! checks for signals every [`SIGNAL_POLL`]. On Ctrl-C the work's stop
//! flag is set, the thread is joined, and the signal's exception
//! (`KeyboardInterrupt`) is raised. And the one check of a `threads`
//! argument.

use pyo3::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// How often a flight from Python looks for Ctrl-C.
pub const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(50);

/// Runs `work` (given its stop flag) to its end, or until Ctrl-C; a panic
/// in it is an error `panicked`.
pub fn run_polling<T: Send + 'static>(
    py: Python<'_>,
    panicked: &str,
    work: impl FnOnce(Arc<AtomicBool>) -> Result<T, String> + Send + 'static,
) -> PyResult<Result<T, String>> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let flight = std::thread::spawn(move || work(flag));
    while !flight.is_finished() {
        py.detach(|| std::thread::sleep(SIGNAL_POLL));
        if let Err(e) = py.check_signals() {
            stop.store(true, Ordering::Relaxed);
            let _ = py.detach(|| flight.join());
            return Err(e);
        }
    }
    flight
        .join()
        .map_err(|_| crate::CampaignError::new_err(panicked.to_owned()))
}

/// A `threads` argument: `None` (one per core) or 1 to 1024, else a
/// `ValueError` naming it.
pub fn threads(threads: Option<i64>) -> PyResult<Option<usize>> {
    match threads {
        None => Ok(None),
        Some(t @ 1..=1024) => Ok(Some(t as usize)),
        Some(t) => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "`threads` must be from 1 to 1024, got {t}"
        ))),
    }
}
