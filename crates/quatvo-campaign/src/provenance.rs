//! The provenance of a campaign's results: SHA-256 of every input that
//! shapes them, so that a resume, a merge or a reader can tell whether two
//! results are of one campaign, and name the file that changed.
//!
//! The inputs are the campaign file, its base scenario, every file the
//! base names (aircraft files, recorded tracks) and the table of
//! encounters if it has one, each by its SHA-256, with
//! the quatvo version and the encounter count. The digest leaves paths
//! out, so the same files give the same digest in a clone at any path; the
//! paths, as the naming file gives them, are kept beside it for messages.

use sha2::{Digest, Sha256};

/// The version of quatvo that flew a campaign (part of its digest).
pub const QUATVO_VERSION: &str = env!("CARGO_PKG_VERSION");

/// One input of a campaign.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct InputFile {
    /// What it is: `campaign`, `base`, `aircraft`, `track` or `encounters`
    /// (a table of encounters).
    pub role: String,
    /// Its path as the file that names it gives it (the campaign file: its
    /// file name).
    pub path: String,
    /// SHA-256 of its bytes, hex.
    pub sha256: String,
}

/// What a campaign's results are of.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Provenance {
    /// SHA-256, hex, of the quatvo version, the encounter count and each
    /// input's role and SHA-256, in order (see the module's doc).
    pub digest: String,
    /// The version of quatvo.
    pub quatvo_version: String,
    /// The inputs, in order: the campaign file, its base, then the files
    /// the base names.
    pub inputs: Vec<InputFile>,
}

/// SHA-256 of `bytes`, as 64 hex digits.
#[must_use]
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The first 12 hex digits of a SHA-256, for messages.
fn short(sha256: &str) -> &str {
    sha256.get(..12).unwrap_or(sha256)
}

impl Provenance {
    /// The provenance of these inputs (their digest computed here).
    #[must_use]
    pub fn from_inputs(inputs: Vec<InputFile>, encounters: u64) -> Self {
        let mut canon = format!("quatvo {QUATVO_VERSION}\nencounters {encounters}\n");
        for f in &inputs {
            canon.push_str(&format!("{} {}\n", f.role, f.sha256));
        }
        Self {
            digest: sha256_hex(canon.as_bytes()),
            quatvo_version: QUATVO_VERSION.to_owned(),
            inputs,
        }
    }

    /// What differs between `self` (what was) and `now`, in words that
    /// name the file; `None` when they are of the same inputs.
    #[must_use]
    pub fn difference(&self, now: &Self) -> Option<String> {
        if self.digest == now.digest {
            return None;
        }
        if self.quatvo_version != now.quatvo_version {
            return Some(format!(
                "quatvo {} flew the one, quatvo {} the other",
                self.quatvo_version, now.quatvo_version
            ));
        }
        for (a, b) in self.inputs.iter().zip(&now.inputs) {
            if a.role != b.role || a.path != b.path {
                return Some(format!(
                    "the {} `{}` is `{}` in the other",
                    a.role, a.path, b.path
                ));
            }
            if a.sha256 != b.sha256 {
                return Some(format!(
                    "the {} file `{}` differs (SHA-256 {} → {})",
                    a.role,
                    a.path,
                    short(&a.sha256),
                    short(&b.sha256)
                ));
            }
        }
        if self.inputs.len() != now.inputs.len() {
            let named = |p: &Self| {
                p.inputs
                    .iter()
                    .filter(|f| f.role == "aircraft" || f.role == "track")
                    .count()
            };
            return Some(format!(
                "the base names {} files in the one and {} in the other",
                named(self),
                named(now)
            ));
        }
        Some("the encounter counts differ".into())
    }
}
