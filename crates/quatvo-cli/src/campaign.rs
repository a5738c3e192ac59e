//! `quatvo campaign FILE --out DIR [--encounters N] [--threads N]
//! [--shard K/N] [--resume] [--chunk N]` and `quatvo campaign merge DIR...
//! --out DIR`.
//!
//! The shards, their folders and the merge are `quatvo_campaign::shard`'s
//! (shared with the Python package); this file adds the command line, the
//! thread pool, the progress bar and the checkpoints of `--resume`.

use quatvo_campaign::checkpoint::{Key, partial_dir};
use quatvo_campaign::shard::{self, Shard};
use quatvo_campaign::{Campaign, fly_range};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn fail(msg: impl std::fmt::Display, code: u8) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(code)
}

/// Parses `K/N` (the range check is `shard::shard_range`'s).
pub fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let (k, n) = s.split_once('/').ok_or("--shard must be K/N, as 2/8")?;
    let (k, n): (u64, u64) = (
        k.parse().map_err(|_| "--shard: K is not a whole number")?,
        n.parse().map_err(|_| "--shard: N is not a whole number")?,
    );
    Ok((k, n))
}

/// Options of a campaign run.
pub struct RunArgs {
    /// The campaign file.
    pub file: PathBuf,
    /// The output folder.
    pub out: PathBuf,
    /// Replaces the file's `encounters`.
    pub encounters: Option<u64>,
    /// Worker threads (default: rayon's, one per core).
    pub threads: Option<usize>,
    /// `K/N`.
    pub shard: Option<String>,
    /// Keep the checkpoints of an interrupted run of the same campaign.
    pub resume: bool,
    /// Encounters per checkpoint.
    pub chunk: u64,
}

/// `quatvo campaign FILE …`.
pub fn run(a: &RunArgs) -> ExitCode {
    let (c, text, _) = match shard::load(&a.file, a.encounters) {
        Ok(x) => x,
        Err(quatvo_campaign::CampaignError::Invalid { file, key, problem })
            if file == "(arguments)" && key == "encounters" =>
        {
            return fail(format!("--encounters {problem}"), 64);
        }
        Err(e) => return fail(e, 1),
    };
    for r in &c.base_renamed {
        eprintln!("warning: {}: {r}", c.base_path.display());
    }
    let (k, n) = match a.shard.as_deref().map(parse_shard).transpose() {
        Ok(s) => s.unwrap_or((1, 1)),
        Err(e) => return fail(e, 64),
    };
    let range = match shard::shard_range(c.count, k, n) {
        Ok(r) => r,
        Err(quatvo_campaign::CampaignError::Invalid { problem, .. }) => {
            return fail(format!("--shard {problem}"), 64);
        }
        Err(e) => return fail(e, 64),
    };
    let checked = quatvo_io::output::check_target(&a.out).and_then(|()| {
        quatvo_io::output::check_not_input(&a.out, &[a.file.as_path(), c.base_path.as_path()])
    });
    if let Err(e) = checked {
        return fail(e, 1);
    }
    let pool = match rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
    {
        Ok(p) => p,
        Err(e) => return fail(e, 64),
    };
    let Some(provenance) = c.provenance.clone() else {
        return fail("the campaign's inputs were not read", 1);
    };
    let key = Key {
        provenance,
        count: c.count,
        range: [range.start, range.end],
    };
    let wall = std::time::Instant::now();
    let partial = partial_dir(&a.out);
    let rows = match pool.install(|| fly_chunked(&c, range.clone(), &partial, &key, a)) {
        Ok(r) => r,
        Err(e) => {
            // Nothing to resume from: leave no checkpoint folder behind.
            if chunks_in(&partial).is_empty() && !a.resume {
                let _ = std::fs::remove_dir_all(&partial);
            }
            return fail(e, 1);
        }
    };
    let s = match Shard::new(&c, &text, (k, n), rows) {
        Ok(s) => s,
        Err(e) => return fail(e, 1),
    };
    if let Err(e) = s.write(&a.out) {
        return fail(e, 1);
    }
    let _ = std::fs::remove_dir_all(&partial);
    println!(
        "{}: {} encounters × {} arms in {:.1} s, wrote {}",
        c.file.name,
        range.end - range.start,
        c.arms.len(),
        wall.elapsed().as_secs_f64(),
        a.out.display()
    );
    for (name, arm) in &s.summary.arms {
        println!(
            "  {name:<12} LoS {:>6} ({:.4}), risk ratio {}",
            arm.los,
            arm.los_rate,
            match (arm.risk_ratio, arm.risk_ratio_ci95) {
                (Some(0.0), Some([_, hi])) => format!("< {hi:.4} (upper bound)"),
                (Some(r), Some([lo, hi])) => format!("{r:.4} ({lo:.4}-{hi:.4})"),
                (Some(r), None) => format!("{r:.3}"),
                (None, _) => "-".into(),
            }
        );
    }
    if s.summary.failed > 0 {
        eprintln!(
            "warning: {} encounters could not be flown; no statistic counts them, and their \
             rows in runs.parquet say why (`error`)",
            s.summary.failed
        );
        // The set is whole, but not every encounter was flown: exit 2.
        return ExitCode::from(2);
    }
    ExitCode::SUCCESS
}

/// The checkpoint file of encounters `start..end`.
fn chunk_name(start: u64, end: u64) -> String {
    format!("rows-{start}-{end}.parquet")
}

/// The checkpoints in `partial`, by their first encounter: (end, file).
fn chunks_in(partial: &Path) -> std::collections::BTreeMap<u64, (u64, PathBuf)> {
    let mut out = std::collections::BTreeMap::new();
    for e in std::fs::read_dir(partial).into_iter().flatten().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let range = name
            .strip_prefix("rows-")
            .and_then(|r| r.strip_suffix(".parquet"))
            .and_then(|r| r.split_once('-'))
            .and_then(|(a, b)| Some((a.parse::<u64>().ok()?, b.parse::<u64>().ok()?)));
        if let Some((start, end)) = range.filter(|(a, b)| a < b) {
            out.insert(start, (end, e.path()));
        }
    }
    out
}

/// Flies `range` in chunks of at most `a.chunk` encounters, each written
/// to `partial` as `rows-<start>-<end>.parquet` when done. With
/// `--resume`, the checkpoints of an interrupted run of the same inputs,
/// count and range (`key`) are read instead of flown again, whatever chunk
/// size wrote them, and the gaps between them are flown; checkpoints of
/// anything else are refused with the reason (the file that changed).
/// Without it, any old checkpoints are dropped. Encounters are
/// deterministic, so a resumed run gives the same rows as an uninterrupted
/// one.
fn fly_chunked(
    c: &Campaign,
    range: std::ops::Range<u64>,
    partial: &Path,
    key: &Key,
    a: &RunArgs,
) -> Result<Vec<quatvo_campaign::Row>, String> {
    key.ready(partial, a.resume, "encounters")?;
    let kept = chunks_in(partial);
    let bar = crate::progress::Progress::new(&c.file.name, range.end - range.start);
    let mut rows = Vec::new();
    let mut start = range.start;
    while start < range.end {
        let chunk = match kept.get(&start).filter(|(end, _)| *end <= range.end) {
            Some((end, file)) => {
                let r = quatvo_campaign::rows::from_parquet(file)?;
                let want = (end - start) * c.arms.len() as u64;
                if r.len() as u64 != want {
                    return Err(format!(
                        "{}: holds {} rows, not {want}; remove the checkpoints",
                        file.display(),
                        r.len()
                    ));
                }
                bar.inc(end - start);
                start = *end;
                r
            }
            None => {
                let next_kept = kept
                    .range(start + 1..)
                    .next()
                    .map_or(range.end, |(s, _)| *s);
                let end = (start + a.chunk).min(range.end).min(next_kept);
                let r = fly_range(c, start..end, &|| bar.inc(1)).map_err(|e| e.to_string())?;
                let digest = &key.provenance.digest;
                let bytes = quatvo_campaign::rows::to_parquet(&r, c.file.seed, digest)?;
                let file = partial.join(chunk_name(start, end));
                quatvo_io::output::write_atomic(&file, &bytes).map_err(|e| e.to_string())?;
                start = end;
                r
            }
        };
        rows.extend(chunk);
    }
    bar.finish();
    Ok(rows)
}

/// `quatvo campaign merge DIR... --out DIR`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> ExitCode {
    match merge_inner(dirs, out) {
        Ok(n) => {
            println!(
                "merged {} shard(s), {n} encounters, into {}",
                dirs.len(),
                out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 1),
    }
}

fn merge_inner(dirs: &[PathBuf], out: &Path) -> Result<u64, String> {
    for (i, d) in dirs.iter().enumerate() {
        let same = |e: &PathBuf| std::fs::canonicalize(e).ok() == std::fs::canonicalize(d).ok();
        if dirs[..i].iter().any(same) {
            return Err(format!("{}: is given twice", d.display()));
        }
    }
    let inputs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    quatvo_io::output::check_target(out)
        .and_then(|()| quatvo_io::output::check_not_input(out, &inputs))
        .map_err(|e| e.to_string())?;
    merge_shards(dirs, out).map_err(|e| e.to_string())
}

fn merge_shards(dirs: &[PathBuf], out: &Path) -> Result<u64, quatvo_campaign::CampaignError> {
    let shards = dirs
        .iter()
        .map(|d| Shard::read(d))
        .collect::<Result<Vec<_>, _>>()?;
    let whole = shard::merge(shards)?;
    whole.write(out)?;
    Ok(whole.info.encounters)
}
