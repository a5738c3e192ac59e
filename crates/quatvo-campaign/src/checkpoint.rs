//! Checkpoints of an interrupted run, kept in `DIR.partial` beside its
//! output folder `DIR` for `--resume`: a campaign's encounter chunks, an
//! airspace's cells. [`Key`] says what they are of, and a resume takes them
//! only for the same inputs, count and range ([`Key::refusal`] names the
//! file that changed).

use crate::provenance::Provenance;
use std::path::{Path, PathBuf};

/// Where a run keeps its checkpoints: `DIR.partial` beside `DIR`.
#[must_use]
pub fn partial_dir(out: &Path) -> PathBuf {
    let mut name = out.file_name().unwrap_or_default().to_owned();
    name.push(".partial");
    out.with_file_name(name)
}

/// What the checkpoints of a run are of (`DIR.partial/key`, JSON).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Key {
    /// The SHA-256 of every input.
    pub provenance: Provenance,
    /// The run's units in all (encounters, or an airspace's cells).
    pub count: u64,
    /// This run's units, [start, end).
    pub range: [u64; 2],
}

impl Key {
    /// Why checkpoints of `old` cannot be resumed as `self`, if they
    /// cannot; `units` names what is counted ("encounters", "cells").
    #[must_use]
    pub fn refusal(&self, old: Option<&Self>, units: &str) -> Option<String> {
        let Some(old) = old else {
            return Some("they are of another run or an older quatvo".into());
        };
        if old.count != self.count || old.range != self.range {
            return Some(format!(
                "they are of {units} {:?} of {}, this run is of {:?} of {}",
                old.range, old.count, self.range, self.count
            ));
        }
        old.provenance
            .difference(&self.provenance)
            .map(|d| format!("since they were written, {d}"))
    }

    /// Readies `partial` for a run of `self`: with `resume`, keeps what is
    /// there when it is of the same run (an error saying why not, when it
    /// is not); without, removes it. Then writes the key.
    ///
    /// # Errors
    /// Checkpoints that cannot be resumed, or a folder that cannot be
    /// written.
    pub fn ready(&self, partial: &Path, resume: bool, units: &str) -> Result<(), String> {
        let key_file = partial.join("key");
        let old: Option<Self> = std::fs::read_to_string(&key_file)
            .ok()
            .and_then(|k| serde_json::from_str(&k).ok());
        let refusal = self.refusal(old.as_ref(), units);
        if resume && partial.exists() {
            if let Some(why) = &refusal {
                return Err(format!(
                    "{}: the checkpoints cannot be resumed: {why}; remove them or run without \
                     --resume",
                    partial.display()
                ));
            }
        }
        if !resume || refusal.is_some() {
            let _ = std::fs::remove_dir_all(partial);
        }
        std::fs::create_dir_all(partial).map_err(|e| format!("{}: {e}", partial.display()))?;
        let json = serde_json::to_string_pretty(self).map_err(|e| e.to_string())?;
        quatvo_io::output::write_atomic(&key_file, json.as_bytes()).map_err(|e| e.to_string())
    }
}
