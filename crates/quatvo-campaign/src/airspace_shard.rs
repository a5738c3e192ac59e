//! An airspace run's folder as one set, put together from cells (one
//! density × one arm each, [`AirspaceInfo`]): flown whole or as a shard
//! (`--shard K/N`: cells `[(K−1)·C/N, K·C/N)`), checkpointed one cell at a
//! time in `DIR.partial` (`--resume` keeps the cells an interrupted run
//! finished), and merged back ([`merge`]) into the folder one run writes,
//! byte for byte.
//!
//! Every folder (whole, shard or merge) holds its cells' folders
//! (`flights.parquet`, `los.parquet`, `counts.json`), `shard.json` (the
//! [`AirspaceInfo`]) and the summary of its cells. A cell depends only on
//! the inputs and its index, so the split and the resume change nothing.
//! The command line and the Python package both come through here.

use crate::CampaignError;
use crate::airspace_file::AirspaceRun;
use crate::airspace_out::{ArmProgress, COUNTS, fly_cell, write_summary};
use crate::airspace_run::{AirspaceInfo, AirspaceSummary, summarise};
use crate::checkpoint::{Key, partial_dir};
use crate::shard::{check_cover, merge_error, shard_range};
use quatvo_io::output::{OutputSet, write_atomic};
use quatvo_sim::{AirspaceCounts, SimError};
use std::path::{Path, PathBuf};

/// How to fly an airspace file.
#[derive(Clone, Copy, Debug, Default)]
pub struct FlyOptions {
    /// Only shard K of N (1-based); `None`: every cell.
    pub shard: Option<(u64, u64)>,
    /// Keep the cells of an interrupted run of the same inputs and range.
    pub resume: bool,
}

fn write_err(path: &Path, e: impl std::fmt::Display) -> CampaignError {
    CampaignError::Write {
        path: path.display().to_string(),
        source: Box::new(SimError::Output {
            path: path.display().to_string(),
            problem: e.to_string(),
        }),
    }
}

fn cell_folder(partial: &Path, j: u64) -> PathBuf {
    partial.join(format!("cell-{j}"))
}

/// Flies `run` (or its shard) into `dir` as one set; `progress(label,
/// event)` is told how far it got and stops the run by returning false.
/// Each finished cell is kept in `DIR.partial` until the set is written,
/// so an interrupted run resumes from its last whole cell.
///
/// # Errors
/// A shard out of range, checkpoints that cannot be resumed, a flight that
/// cannot be flown, an interruption, or any write.
pub fn fly_to_dir(
    run: &AirspaceRun,
    dir: &Path,
    opts: FlyOptions,
    progress: &mut dyn FnMut(&str, ArmProgress<'_>) -> bool,
) -> Result<AirspaceSummary, CampaignError> {
    let mut info = AirspaceInfo::whole(run);
    if let Some((k, n)) = opts.shard {
        let r = shard_range(info.cells, k, n)?;
        info.range = [r.start, r.end];
        info.shard = (n > 1).then_some([k, n]);
    }
    let partial = partial_dir(dir);
    let key = Key {
        provenance: info.provenance.clone(),
        count: info.cells,
        range: info.range,
    };
    key.ready(&partial, opts.resume, "cells")
        .map_err(CampaignError::Checkpoint)?;
    let mut cells = Vec::new();
    for j in info.range[0]..info.range[1] {
        let done = cell_folder(&partial, j);
        if done.join(COUNTS).is_file() {
            progress(&info.label(j), ArmProgress::Kept);
        } else if let Err(e) = fly_one(run, &info, j, &done, progress) {
            let kept = (info.range[0]..j).any(|i| cell_folder(&partial, i).exists());
            if !kept && !opts.resume {
                let _ = std::fs::remove_dir_all(&partial);
            }
            return Err(e);
        }
        cells.push((j, done));
    }
    let summary = write_set(dir, &info, &cells)?;
    let _ = std::fs::remove_dir_all(&partial);
    Ok(summary)
}

/// Flies cell `j` into `done`, through a temporary folder beside it.
fn fly_one(
    run: &AirspaceRun,
    info: &AirspaceInfo,
    j: u64,
    done: &Path,
    progress: &mut dyn FnMut(&str, ArmProgress<'_>) -> bool,
) -> Result<(), CampaignError> {
    let tmp = done.with_extension("tmp");
    let _ = std::fs::remove_dir_all(&tmp);
    let _ = std::fs::remove_dir_all(done);
    std::fs::create_dir_all(&tmp).map_err(|e| write_err(&tmp, e))?;
    let flown = fly_cell(run, info, j, &tmp, progress)
        .and_then(|_| std::fs::rename(&tmp, done).map_err(|e| write_err(done, e)));
    if flown.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    flown
}

/// A cell's counts, as its counts.json holds them.
fn read_counts(path: &Path) -> Result<AirspaceCounts, CampaignError> {
    let text = quatvo_io::input::read_text(path)?;
    serde_json::from_str(&text).map_err(|e| CampaignError::Parse {
        file: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Writes `dir` as one set: each cell's files copied from its folder
/// (cells: index, folder), shard.json and the summary of those cells,
/// computed from the counts as written.
fn write_set(
    dir: &Path,
    info: &AirspaceInfo,
    cells: &[(u64, PathBuf)],
) -> Result<AirspaceSummary, CampaignError> {
    let sim = |e: SimError| CampaignError::Write {
        path: dir.display().to_string(),
        source: Box::new(e),
    };
    let set = OutputSet::begin(dir).map_err(sim)?;
    let mut results = Vec::with_capacity(cells.len());
    for (j, from) in cells {
        let to = set.path().join(info.cell_dir(*j));
        std::fs::create_dir_all(&to).map_err(|e| write_err(&to, e))?;
        let mut names: Vec<_> = std::fs::read_dir(from)
            .map_err(|e| write_err(from, e))?
            .flatten()
            .map(|e| e.file_name())
            .collect();
        names.sort();
        for name in names {
            std::fs::copy(from.join(&name), to.join(&name))
                .map_err(|e| write_err(&from.join(&name), e))?;
        }
        results.push((*j, read_counts(&to.join(COUNTS))?));
    }
    let summary = summarise(info, &results);
    write_summary(set.path(), &summary).map_err(sim)?;
    let json = serde_json::to_string_pretty(info).map_err(|e| write_err(dir, e))?;
    write_atomic(&set.path().join("shard.json"), json.as_bytes()).map_err(sim)?;
    set.commit().map_err(sim)?;
    Ok(summary)
}

/// Reads an airspace folder's `shard.json`.
///
/// # Errors
/// A folder without one, or one that is not an airspace's.
pub fn read_info(dir: &Path) -> Result<AirspaceInfo, CampaignError> {
    let path = dir.join("shard.json");
    let text = quatvo_io::input::read_text(&path).map_err(|source| CampaignError::NotAFolder {
        dir: dir.display().to_string(),
        source,
    })?;
    let info: AirspaceInfo = serde_json::from_str(&text).map_err(|e| CampaignError::Parse {
        file: path.display().to_string(),
        message: format!("not an airspace folder's shard.json: {e}"),
    })?;
    check_info(&info).map_err(|(key, problem)| CampaignError::Invalid {
        file: path.display().to_string(),
        key: key.into(),
        problem,
    })?;
    Ok(info)
}

/// What a shard.json read from disk must hold before its cells are named
/// (every index in range, every folder name plain): a hand-edited one
/// gets an error naming the key, not a panic or a path outside the set.
fn check_info(i: &AirspaceInfo) -> Result<(), (&'static str, String)> {
    if i.arms.is_empty() || i.rates_per_hour.is_empty() {
        return Err(("arms", "and `rates_per_hour` must not be empty".into()));
    }
    if let Some(a) = i
        .arms
        .iter()
        .find(|a| !quatvo_sim::traffic::is_plain_name(&a.replace(':', "-")))
    {
        return Err(("arms", format!("`{a}` is not an arm's name")));
    }
    if let Some(r) = i
        .rates_per_hour
        .iter()
        .find(|r| !(r.is_finite() && **r > 0.0))
    {
        return Err(("rates_per_hour", format!("{r} is not a positive rate")));
    }
    let cells = (i.arms.len() * i.rates_per_hour.len()) as u64;
    if i.cells != cells {
        return Err((
            "cells",
            format!("is {}, not densities × arms = {cells}", i.cells),
        ));
    }
    if !(i.range[0] <= i.range[1] && i.range[1] <= cells) {
        return Err(("range", format!("{:?} is not within 0..{cells}", i.range)));
    }
    Ok(())
}

/// Merges the folders of an airspace run's shards, in any order, into
/// `out`: the folder one run writes, byte for byte. Errors when they are
/// of different inputs, miss or repeat a cell, or when `out` is one of
/// them.
///
/// # Errors
/// As said, and any read or write.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<AirspaceSummary, CampaignError> {
    let io = |e: SimError| CampaignError::Write {
        path: out.display().to_string(),
        source: Box::new(e),
    };
    for (i, d) in dirs.iter().enumerate() {
        let same = |e: &PathBuf| std::fs::canonicalize(e).ok() == std::fs::canonicalize(d).ok();
        if dirs[..i].iter().any(same) {
            return Err(merge_error(format!("{}: is given twice", d.display())));
        }
    }
    let inputs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    quatvo_io::output::check_target(out)
        .and_then(|()| quatvo_io::output::check_not_input(out, &inputs))
        .map_err(io)?;
    let infos = dirs
        .iter()
        .map(|d| read_info(d))
        .collect::<Result<Vec<_>, _>>()?;
    let first = infos
        .first()
        .ok_or_else(|| merge_error("no shards to merge"))?;
    for (d, i) in dirs.iter().zip(&infos) {
        if let Some(diff) = first.provenance.difference(&i.provenance) {
            return Err(merge_error(format!(
                "{} and {} are of different inputs: {diff}",
                dirs[0].display(),
                d.display()
            )));
        }
    }
    check_cover(
        infos.iter().map(|i| i.range).collect(),
        first.cells,
        "cells",
    )?;
    let mut cells: Vec<(u64, PathBuf)> = dirs
        .iter()
        .zip(&infos)
        .flat_map(|(d, i)| (i.range[0]..i.range[1]).map(move |j| (j, d.join(i.cell_dir(j)))))
        .collect();
    cells.sort_by_key(|(j, _)| *j);
    let whole = AirspaceInfo {
        range: [0, first.cells],
        shard: None,
        ..first.clone()
    };
    write_set(out, &whole, &cells)
}
