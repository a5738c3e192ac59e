//! Reading the files a user names: bounded in size, regular files only,
//! and (for the files a scenario or campaign names) kept within the folder
//! of the file that names them.
//!
//! Every user file quatvo reads (scenarios, aircraft files, recorded
//! tracks, campaign files and their bases, `.daa` files, runs.parquet)
//! goes through [`read_text`] or [`read_bytes`], so `/dev/zero`, a FIFO or a
//! 10 GB file is refused before it is read, and a file that grows while it
//! is read stops at the cap. Errors name the path and never quote the
//! file's contents.

use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest user text file read (scenario, aircraft, track, campaign,
/// `.daa`), bytes: 64 MiB, far above any real encounter (a 10-hour track
/// at 10 Hz is about 15 MB).
pub const MAX_TEXT_BYTES: u64 = 64 << 20;

/// The largest binary input read (a shard's runs.parquet), bytes: 4 GiB.
pub const MAX_BINARY_BYTES: u64 = 4 << 30;

pub use quatvo_sim::InputError;

fn io(path: &Path) -> impl Fn(std::io::Error) -> InputError + '_ {
    move |source| InputError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Reads at most `max` bytes of the regular file `path`.
pub fn read_bytes(path: &Path, max: u64) -> Result<Vec<u8>, InputError> {
    if path.as_os_str().is_empty() {
        return Err(InputError::Empty);
    }
    let shown = || path.display().to_string();
    // The type is looked at before the file is opened: opening a FIFO
    // would block.
    let meta = std::fs::metadata(path).map_err(io(path))?;
    if !meta.is_file() {
        return Err(InputError::NotAFile { path: shown() });
    }
    if meta.len() > max {
        return Err(InputError::TooLarge { path: shown(), max });
    }
    let file = std::fs::File::open(path).map_err(io(path))?;
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    file.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(io(path))?;
    if bytes.len() as u64 > max {
        return Err(InputError::TooLarge { path: shown(), max });
    }
    Ok(bytes)
}

/// Reads the UTF-8 text file `path` (at most [`MAX_TEXT_BYTES`]); a
/// leading byte-order mark is dropped.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    text_of(path, read_bytes(path, MAX_TEXT_BYTES)?)
}

/// The UTF-8 text of `bytes` read from `path` (for messages); a leading
/// byte-order mark is dropped.
pub fn text_of(path: &Path, bytes: Vec<u8>) -> Result<String, InputError> {
    let mut text = String::from_utf8(bytes).map_err(|_| InputError::NotText {
        path: path.display().to_string(),
    })?;
    if text.starts_with('\u{feff}') {
        text.drain(..'\u{feff}'.len_utf8());
    }
    Ok(text)
}

/// `p` as named by a file in the folder `dir` (`None`: the working
/// folder): relative paths are taken from `dir`. With `confine`, the file
/// must exist and resolve (after `..` and symbolic links) within `dir`.
pub fn resolve(p: &str, dir: Option<&Path>, confine: bool) -> Result<PathBuf, InputError> {
    if p.is_empty() {
        return Err(InputError::Empty);
    }
    let base = dir
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let path = PathBuf::from(p);
    let path = if path.is_absolute() {
        path
    } else {
        base.join(path)
    };
    if confine {
        let inside = std::fs::canonicalize(base).map_err(io(base))?;
        let target = std::fs::canonicalize(&path).map_err(io(&path))?;
        if !target.starts_with(&inside) {
            return Err(InputError::Outside {
                path: p.to_owned(),
                dir: base.display().to_string(),
            });
        }
    }
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dev_zero_is_refused_without_reading_it() {
        // /dev/zero never ends: a read without the type check grows
        // without bound (the oracle: the kernel's character device).
        if Path::new("/dev/zero").exists() {
            let e = read_text(Path::new("/dev/zero")).unwrap_err();
            assert!(matches!(e, InputError::NotAFile { .. }), "{e}");
        }
    }

    #[test]
    fn a_file_over_the_cap_is_refused_and_a_bom_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f.txt");
        std::fs::write(&p, b"0123456789").unwrap();
        assert!(matches!(
            read_bytes(&p, 9).unwrap_err(),
            InputError::TooLarge { max: 9, .. }
        ));
        assert_eq!(read_bytes(&p, 10).unwrap().len(), 10);
        std::fs::write(&p, "\u{feff}a,b\n").unwrap();
        assert_eq!(read_text(&p).unwrap(), "a,b\n");
        assert!(matches!(
            read_text(dir.path()).unwrap_err(),
            InputError::NotAFile { .. }
        ));
        assert!(matches!(
            read_text(Path::new("")).unwrap_err(),
            InputError::Empty
        ));
    }

    #[test]
    fn confinement_refuses_dot_dot_and_symlinks_out_of_the_folder() {
        let root = tempfile::tempdir().unwrap();
        let inner = root.path().join("scn");
        std::fs::create_dir(&inner).unwrap();
        std::fs::write(root.path().join("secret.txt"), "x").unwrap();
        std::fs::write(inner.join("ok.csv"), "x").unwrap();
        assert!(resolve("ok.csv", Some(&inner), true).is_ok());
        let e = resolve("../secret.txt", Some(&inner), true).unwrap_err();
        assert!(matches!(e, InputError::Outside { .. }), "{e}");
        let abs = root.path().join("secret.txt");
        let e = resolve(abs.to_str().unwrap(), Some(&inner), true).unwrap_err();
        assert!(matches!(e, InputError::Outside { .. }), "{e}");
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(root.path().join("secret.txt"), inner.join("l")).unwrap();
            let e = resolve("l", Some(&inner), true).unwrap_err();
            assert!(matches!(e, InputError::Outside { .. }), "{e}");
        }
        assert!(resolve("../secret.txt", Some(&inner), false).is_ok());
    }
}
