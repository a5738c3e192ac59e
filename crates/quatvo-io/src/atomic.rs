//! One output file written whole or not at all: through a uniquely named
//! temporary sibling and a rename ([`write_atomic`]). The output sets of
//! `output.rs` and the plots both write through it.

use quatvo_sim::SimError;
use std::io::Write;
use std::path::Path;

pub(crate) fn io_at(path: &Path) -> impl Fn(std::io::Error) -> SimError + '_ {
    move |source| SimError::Io {
        path: path.display().to_string(),
        source,
    }
}

pub(crate) fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes `bytes` to `path` through a uniquely named temporary sibling and
/// a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SimError> {
    let io = io_at(path);
    let dir = parent_of(path);
    std::fs::create_dir_all(dir).map_err(&io)?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".quatvo-")
        .tempfile_in(dir)
        .map_err(&io)?;
    tmp.write_all(bytes).map_err(&io)?;
    // tempfile creates 0600; an output is as readable as any other file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(&io)?;
    }
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}
