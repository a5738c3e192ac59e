//! Writing run outputs: atomically (a temporary file in the same folder,
//! then a rename), so a reader never sees half a file.

use crate::closed_loop::RunResult;
use crate::error::SimError;
use crate::record::to_csv;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` through a temporary sibling and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SimError> {
    let io = |e: std::io::Error| SimError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp{}", std::process::id()));
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// Writes `trajectory.csv` and `summary.json` into `dir`.
pub fn write_run(dir: &Path, result: &RunResult, n_obstacles: usize) -> Result<(), SimError> {
    write_atomic(
        &dir.join("trajectory.csv"),
        to_csv(&result.records, n_obstacles).as_bytes(),
    )?;
    let json = serde_json::to_string_pretty(&result.summary).map_err(|e| SimError::Io {
        path: dir.join("summary.json").display().to_string(),
        message: e.to_string(),
    })?;
    write_atomic(&dir.join("summary.json"), json.as_bytes())
}
