//! [`RenamedKey`]: an old key name a scenario used, kept with the
//! configuration as a warning for the user (it shapes nothing). The list
//! of renames and the renaming are `quatvo-io`'s.

use std::fmt;

/// An old key name that was read under its new name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RenamedKey {
    /// The key as written (`time.duration`, `obstacles[0].position`).
    pub old: String,
    /// Its new name (`time.duration_s`).
    pub new: String,
}

impl fmt::Display for RenamedKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` is now `{}`; the old name is read until quatvo 0.2",
            self.old, self.new
        )
    }
}
