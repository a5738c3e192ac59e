//! [`InputError`]: why a user file could not be read. The reading itself
//! is `quatvo-io`'s; the type is here so that [`crate::SimError`], the one
//! error of the stack, can carry it.

/// Why a user file could not be read. Its `Display` never quotes the file.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The path is the empty string.
    #[error("the path is empty")]
    Empty,
    /// Not a regular file (a folder, a device such as `/dev/zero`, a FIFO).
    #[error("{path}: is not a regular file")]
    NotAFile {
        /// The path.
        path: String,
    },
    /// Larger than the cap.
    #[error("{path}: is larger than {max} bytes")]
    TooLarge {
        /// The path.
        path: String,
        /// The cap, bytes.
        max: u64,
    },
    /// Not UTF-8 text.
    #[error("{path}: is not UTF-8 text")]
    NotText {
        /// The path.
        path: String,
    },
    /// Resolves outside the folder it must stay within.
    #[error(
        "{path}: is outside {dir} (the folder of the file that names it); copy it into \
         that folder, or pass --allow-outside to `quatvo run` or `validate`"
    )]
    Outside {
        /// The path, as given.
        path: String,
        /// The folder.
        dir: String,
    },
    /// What the operating system said.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The error.
        source: std::io::Error,
    },
}

impl InputError {
    /// The path it is about (`None` for an empty one).
    #[must_use]
    pub fn path(&self) -> Option<&str> {
        match self {
            InputError::Empty => None,
            InputError::NotAFile { path }
            | InputError::TooLarge { path, .. }
            | InputError::NotText { path }
            | InputError::Outside { path, .. }
            | InputError::Io { path, .. } => Some(path),
        }
    }
}
