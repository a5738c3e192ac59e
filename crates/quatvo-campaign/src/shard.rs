//! Shards: a campaign cut into encounter ranges, each flown on its own (a
//! process, a machine, a cluster worker), and merged back into the folder
//! one run would have written.
//!
//! A shard's folder is a campaign folder of its own (runs.parquet,
//! summary.json, summary.md and the plots over its encounters) plus
//! `shard.json` ([`ShardInfo`]: the campaign file's text, the provenance
//! of the results, and the encounter range). [`merge`] checks that the
//! shards are of the same inputs, naming the file that differs, and cover
//! its encounters once each. The command line and the
//! Python package both go through this module, so their folders are the
//! same bytes.

use crate::campaign::{Row, Summary, fly_range_until, summarise};
use crate::encounter::Base;
use crate::file::{Campaign, CampaignError, MAX_ENCOUNTERS};
use crate::provenance::Provenance;
use std::ops::Range;
use std::path::Path;

/// What `shard.json` holds.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShardInfo {
    /// The campaign file's text (so that a merge needs no other file).
    pub file_text: String,
    /// The base's protected radius r_ps, m (the reference line of
    /// summary.md's plot), so that writing a shard reads no other file.
    /// shard.json holds no path: the same inputs give the same bytes in a
    /// clone at any path.
    #[serde(default)]
    pub protected_radius_m: f64,
    /// What the rows are of: the SHA-256 of every input.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// The campaign's encounters in all.
    pub encounters: u64,
    /// This shard's encounters, [start, end).
    pub range: [u64; 2],
    /// Which shard it is, [K, N] (`--shard K/N`); absent for a whole
    /// campaign or a merge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<[u64; 2]>,
}

/// A flown shard: its description, its rows (encounter order, then arm
/// order) and their summary.
#[derive(Clone, Debug)]
pub struct Shard {
    /// `shard.json`.
    pub info: ShardInfo,
    /// The rows.
    pub rows: Vec<Row>,
    /// summary.json over these rows.
    pub summary: Summary,
}

fn argument(name: &str, problem: String) -> CampaignError {
    CampaignError::Invalid {
        file: "(arguments)".into(),
        key: name.into(),
        problem,
    }
}

pub(crate) fn merge_error(problem: impl Into<String>) -> CampaignError {
    CampaignError::Invalid {
        file: "(merge)".into(),
        key: "shards".into(),
        problem: problem.into(),
    }
}

/// Encounters of shard `k` of `n` (1 ≤ k ≤ n) of a campaign of `total`:
/// `[(k−1)·total/n, k·total/n)`, so the shards cover `0..total` once.
pub fn shard_range(total: u64, k: u64, n: u64) -> Result<Range<u64>, CampaignError> {
    if !(1 <= k && k <= n) {
        return Err(argument("shard", format!("{k}/{n}: K must be from 1 to N")));
    }
    let at = |i: u64| (u128::from(i) * u128::from(total) / u128::from(n)) as u64;
    Ok(at(k - 1)..at(k))
}

/// A campaign read from `path`, with its text (for the digest and
/// `shard.json`) and its folder; `encounters` replaces the file's count.
pub fn load(
    path: &Path,
    encounters: Option<u64>,
) -> Result<(Campaign, String, std::path::PathBuf), CampaignError> {
    let text = quatvo_io::input::read_text(path)?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_owned();
    let mut c = Campaign::from_toml_str(&text, &path.display().to_string(), Some(&dir))?;
    // The base is checked here, before any output or checkpoint exists.
    let base = crate::campaign::base_of(&c).map_err(|e| CampaignError::Base {
        file: path.display().to_string(),
        source: Box::new(e),
    })?;
    c.base_renamed = base.renamed.clone();
    if let Some(n) = encounters {
        if !(1..=MAX_ENCOUNTERS).contains(&n) {
            return Err(argument(
                "encounters",
                format!("must be from 1 to {MAX_ENCOUNTERS}, got {n}"),
            ));
        }
        if n > c.count && c.table.is_some() {
            return Err(argument(
                "encounters",
                format!("{n}: the table of encounters has {} rows", c.count),
            ));
        }
        c.count = n;
    }
    c.provenance = Some(provenance_of(&c, &base, &text, c.count)?);
    Ok((c, text, dir))
}

/// The provenance of `c`, read from `text` (the campaign file's bytes),
/// with its base and the files the base names as `base` read them (once:
/// what the campaign flies is what is digested).
pub fn provenance_of(
    c: &Campaign,
    base: &Base,
    text: &str,
    encounters: u64,
) -> Result<Provenance, CampaignError> {
    let name = Path::new(&c.origin)
        .file_name()
        .map_or_else(|| c.origin.clone(), |n| n.to_string_lossy().into_owned());
    let mut inputs = vec![
        crate::provenance::InputFile {
            role: "campaign".into(),
            path: name,
            sha256: crate::provenance::sha256_hex(text.as_bytes()),
        },
        crate::provenance::InputFile {
            role: "base".into(),
            path: c.file.base.clone(),
            sha256: base.sha256.clone(),
        },
    ];
    for (role, _, path, sha256) in &base.named {
        inputs.push(crate::provenance::InputFile {
            role: (*role).into(),
            path: path.clone(),
            sha256: sha256.clone(),
        });
    }
    if let (Some(t), crate::file::Encounters::Table(path)) = (&c.table, &c.file.encounters) {
        // Hashed when it was read: the rows flown are the bytes digested.
        inputs.push(crate::provenance::InputFile {
            role: "encounters".into(),
            path: path.clone(),
            sha256: t.sha256.clone(),
        });
    }
    Ok(Provenance::from_inputs(inputs, encounters))
}

impl Shard {
    /// Shard `k` of `n` of `c` (read from `text` by [`load`], which fills
    /// its provenance) over `range`, from its flown `rows`.
    pub fn new(
        c: &Campaign,
        text: &str,
        (k, n): (u64, u64),
        rows: Vec<Row>,
    ) -> Result<Self, CampaignError> {
        let range = shard_range(c.count, k, n)?;
        let provenance = match &c.provenance {
            Some(p) => p.clone(),
            None => {
                let base = Base::from_path(&c.base_path).map_err(|e| CampaignError::Base {
                    file: c.origin.clone(),
                    source: Box::new(e),
                })?;
                provenance_of(c, &base, text, c.count)?
            }
        };
        let summary = summarise(c, &provenance, &rows);
        let r_ps =
            Base::from_path(&c.base_path).map_or(0.0, |b| b.raw.avoidance.protected_radius_m);
        Ok(Self {
            info: ShardInfo {
                file_text: text.to_owned(),
                protected_radius_m: r_ps,
                provenance,
                encounters: c.count,
                range: [range.start, range.end],
                shard: (n > 1).then_some([k, n]),
            },
            rows,
            summary,
        })
    }

    /// Flies shard `k` of `n` of the campaign file at `path` on the current
    /// rayon pool, in memory (no checkpoints).
    pub fn fly(
        path: &Path,
        encounters: Option<u64>,
        k: u64,
        n: u64,
    ) -> Result<Self, CampaignError> {
        Self::fly_until(path, encounters, k, n, &|| {}, &|| false)
    }

    /// [`Self::fly`], calling `tick` once per encounter flown (from any
    /// thread), stopped once `stop` says so ([`crate::fly_range_until`]).
    pub fn fly_until(
        path: &Path,
        encounters: Option<u64>,
        k: u64,
        n: u64,
        tick: &(dyn Fn() + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<Self, CampaignError> {
        Self::fly_external(path, encounters, (k, n), (tick, stop), None)
    }

    /// [`Self::fly_until`] with the sources of the campaign's external
    /// arms (and their code's digests, which join its provenance).
    pub fn fly_external(
        path: &Path,
        encounters: Option<u64>,
        (k, n): (u64, u64),
        (tick, stop): (&(dyn Fn() + Sync), &(dyn Fn() -> bool + Sync)),
        external: Option<crate::external::ExternalArms>,
    ) -> Result<Self, CampaignError> {
        let (mut c, text, _) = load(path, encounters)?;
        if let (Some(x), Some(p)) = (&external, &c.provenance) {
            let mut inputs = p.inputs.clone();
            inputs.extend(x.inputs.iter().cloned());
            c.provenance = Some(Provenance::from_inputs(inputs, c.count));
        }
        c.external = external;
        let range = shard_range(c.count, k, n)?;
        let rows = fly_range_until(&c, range, tick, stop)?;
        Self::new(&c, &text, (k, n), rows)
    }

    /// The campaign this shard is of, re-read from its own text without
    /// reading any file it names (its base and table may not be where
    /// they were: a merge needs only the arms, the name and the seed).
    pub fn campaign(info: &ShardInfo) -> Result<Campaign, CampaignError> {
        Campaign::parse_unresolved(&info.file_text, "shard.json")
    }

    /// Rebuilds a shard from its `shard.json` and its rows (the summary is
    /// computed again, by the same code as when it was flown).
    pub fn from_parts(info: ShardInfo, rows: Vec<Row>) -> Result<Self, CampaignError> {
        let c = Self::campaign(&info)?;
        let summary = summarise(&c, &info.provenance, &rows);
        Ok(Self {
            info,
            rows,
            summary,
        })
    }

    /// `shard.json`'s text.
    pub fn info_json(&self) -> String {
        serde_json::to_string_pretty(&self.info).unwrap_or_default()
    }

    /// Writes the folder `out` as one set, then `shard.json` inside it.
    pub fn write(&self, out: &Path) -> Result<(), CampaignError> {
        let io = |e: quatvo_sim::SimError| CampaignError::Write {
            path: out.display().to_string(),
            source: Box::new(e),
        };
        let r_ps = self.info.protected_radius_m;
        crate::report::write_dir(out, &self.summary, &self.rows, r_ps).map_err(io)?;
        quatvo_io::output::write_atomic(&out.join("shard.json"), self.info_json().as_bytes())
            .map_err(io)
    }

    /// Reads a shard's folder back.
    pub fn read(dir: &Path) -> Result<Self, CampaignError> {
        let path = dir.join("shard.json");
        let text =
            quatvo_io::input::read_text(&path).map_err(|source| CampaignError::NotAFolder {
                dir: dir.display().to_string(),
                source,
            })?;
        let info: ShardInfo = serde_json::from_str(&text).map_err(|e| CampaignError::Parse {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        let rows = crate::rows::from_parquet(&dir.join("runs.parquet")).map_err(|problem| {
            CampaignError::Rows {
                path: dir.join("runs.parquet").display().to_string(),
                problem,
            }
        })?;
        Self::from_parts(info, rows)
    }
}

/// Checks that `ranges` (of shards) cover `0..total` once each; `units`
/// names what they count in the error.
pub(crate) fn check_cover(
    mut ranges: Vec<[u64; 2]>,
    total: u64,
    units: &str,
) -> Result<(), CampaignError> {
    ranges.sort_unstable();
    let mut next = 0;
    for r in &ranges {
        if r[0] < next {
            return Err(merge_error(format!(
                "{units} {}..{} are in more than one shard",
                r[0],
                next.min(r[1])
            )));
        }
        if r[0] > next {
            return Err(merge_error(format!(
                "{units} {next}..{} are in no shard",
                r[0]
            )));
        }
        next = r[1];
    }
    if next != total {
        return Err(merge_error(format!(
            "they cover {units} 0..{next} of {total}"
        )));
    }
    Ok(())
}

/// Merges shards of one campaign, in any order, into the whole: the rows in
/// encounter order and their summary. Errors when the shards are of
/// different campaigns or do not cover the encounters once each.
pub fn merge(shards: Vec<Shard>) -> Result<Shard, CampaignError> {
    let first = shards
        .first()
        .ok_or_else(|| merge_error("no shards to merge"))?
        .info
        .clone();
    for s in &shards {
        if let Some(d) = first.provenance.difference(&s.info.provenance) {
            return Err(merge_error(format!(
                "the shards of encounters {:?} and {:?} are of different inputs: {d}",
                first.range, s.info.range
            )));
        }
        if s.info.encounters != first.encounters {
            return Err(merge_error(format!(
                "the shards are of campaigns of {} and {} encounters",
                first.encounters, s.info.encounters
            )));
        }
    }
    let ranges: Vec<[u64; 2]> = shards.iter().map(|s| s.info.range).collect();
    check_cover(ranges, first.encounters, "encounters")?;
    let mut rows: Vec<Row> = shards.into_iter().flat_map(|s| s.rows).collect();
    rows.sort_by_key(|r| r.draw.index);
    let info = ShardInfo {
        range: [0, first.encounters],
        shard: None,
        ..first
    };
    Shard::from_parts(info, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ranges partition 0..total: every encounter in exactly one shard
    /// (brute-force count over small totals and shard counts).
    #[test]
    fn shard_ranges_partition_the_encounters_once_each() {
        for total in [1u64, 2, 7, 100, 101] {
            for n in 1..=9 {
                let mut count = vec![0u32; total as usize];
                for k in 1..=n {
                    for i in shard_range(total, k, n).unwrap() {
                        count[i as usize] += 1;
                    }
                }
                assert!(count.iter().all(|&c| c == 1), "{total} in {n}");
            }
        }
        assert!(shard_range(10, 0, 3).is_err());
        assert!(shard_range(10, 4, 3).is_err());
    }
}
