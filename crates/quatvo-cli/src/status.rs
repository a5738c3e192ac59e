//! `quatvo campaign status DIR...`: how far the shards of a campaign got.
//! Each folder is done (its `shard.json`), interrupted (checkpoints in
//! `DIR.partial`, resumable), or not flown; then the shards that are done
//! are checked to be of the same inputs, and the shards and encounters
//! still missing are listed. Reads only `shard.json` files, checkpoint
//! keys and checkpoint names: a status of a thousand shards is quick.

use quatvo_campaign::shard::ShardInfo;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Exit code when something is missing (0: complete, ready to merge).
pub const INCOMPLETE: u8 = 3;

/// One folder's state.
enum State {
    Done(ShardInfo),
    Interrupted { checkpointed: u64, of: u64 },
    NotFlown,
    Unreadable(String),
}

/// Encounters checkpointed in `partial`, and the range its key is of.
fn checkpointed(partial: &Path) -> Option<(u64, u64)> {
    let key = std::fs::read_to_string(partial.join("key")).ok()?;
    let key: serde_json::Value = serde_json::from_str(&key).ok()?;
    let range = key["range"].as_array()?;
    let of = range.get(1)?.as_u64()? - range.first()?.as_u64()?;
    let mut done = 0;
    for e in std::fs::read_dir(partial).ok()?.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let span = name
            .strip_prefix("rows-")
            .and_then(|r| r.strip_suffix(".parquet"))
            .and_then(|r| r.split_once('-'))
            .and_then(|(a, b)| Some((a.parse::<u64>().ok()?, b.parse::<u64>().ok()?)));
        if let Some((a, b)) = span.filter(|(a, b)| a < b) {
            done += b - a;
        }
    }
    Some((done.min(of), of))
}

fn state(dir: &Path) -> State {
    let info = dir.join("shard.json");
    if info.exists() {
        return match quatvo_io::input::read_text(&info) {
            Ok(text) => serde_json::from_str(&text).map_or_else(
                |e| State::Unreadable(format!("shard.json: {e}")),
                State::Done,
            ),
            Err(e) => State::Unreadable(e.to_string()),
        };
    }
    match checkpointed(&quatvo_campaign::checkpoint::partial_dir(dir)) {
        Some((checkpointed, of)) => State::Interrupted { checkpointed, of },
        None => State::NotFlown,
    }
}

/// The encounter ranges of 0..total that no shard holds.
fn gaps(mut ranges: Vec<[u64; 2]>, total: u64) -> Vec<[u64; 2]> {
    ranges.sort_unstable();
    let (mut out, mut next) = (Vec::new(), 0);
    for r in ranges {
        if r[0] > next {
            out.push([next, r[0]]);
        }
        next = next.max(r[1]);
    }
    if next < total {
        out.push([next, total]);
    }
    out
}

/// What the shards that are done say together: lines, and whether the
/// campaign is complete.
fn summary(done: &[(&Path, &ShardInfo)]) -> (Vec<String>, bool) {
    let Some((first_dir, first)) = done.first() else {
        return (vec!["no shard is done".into()], false);
    };
    let mut lines = Vec::new();
    let mut ok = true;
    for (d, s) in &done[1..] {
        if let Some(why) = first.provenance.difference(&s.provenance) {
            lines.push(format!(
                "{}: not of {}'s inputs: {why}",
                d.display(),
                first_dir.display()
            ));
            ok = false;
        }
    }
    let holes = gaps(
        done.iter().map(|(_, s)| s.range).collect(),
        first.encounters,
    );
    let n = first.shard.map(|s| s[1]);
    let same_n = |n: &u64| done.iter().all(|(_, s)| s.shard.map(|x| x[1]) == Some(*n));
    if let Some(n) = n.filter(same_n) {
        let have: Vec<u64> = done
            .iter()
            .filter_map(|(_, s)| s.shard.map(|x| x[0]))
            .collect();
        let missing: Vec<String> = (1..=n)
            .filter(|k| !have.contains(k))
            .map(|k| format!("{k}/{n}"))
            .collect();
        if !missing.is_empty() {
            lines.push(format!("missing shards: {}", missing.join(", ")));
        }
    }
    for [a, b] in &holes {
        lines.push(format!(
            "missing encounters: {a}..{b} of {}",
            first.encounters
        ));
    }
    let complete = ok && holes.is_empty();
    if complete {
        lines.push(format!(
            "complete: {} encounters of inputs {}; `quatvo campaign merge` them",
            first.encounters,
            first.provenance.digest.get(..12).unwrap_or_default()
        ));
    }
    (lines, complete)
}

/// `quatvo campaign status DIR...`.
pub fn status(dirs: &[PathBuf]) -> ExitCode {
    let states: Vec<(PathBuf, State)> = dirs.iter().map(|d| (d.clone(), state(d))).collect();
    for (d, s) in &states {
        let line = match s {
            State::Done(i) => {
                let which = i
                    .shard
                    .map_or("whole".into(), |[k, n]| format!("shard {k}/{n}"));
                format!(
                    "{which}, encounters {}..{} of {}: done",
                    i.range[0], i.range[1], i.encounters
                )
            }
            State::Interrupted { checkpointed, of } => format!(
                "interrupted, {checkpointed} of {of} encounters checkpointed: run it again with --resume"
            ),
            State::NotFlown => "not flown".into(),
            State::Unreadable(e) => format!("unreadable: {e}"),
        };
        println!("{}: {line}", d.display());
    }
    let done: Vec<(&Path, &ShardInfo)> = states
        .iter()
        .filter_map(|(d, s)| match s {
            State::Done(i) => Some((d.as_path(), i)),
            _ => None,
        })
        .collect();
    let (lines, complete) = summary(&done);
    for l in lines {
        println!("{l}");
    }
    let all_done = done.len() == states.len();
    if complete && all_done {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(INCOMPLETE)
    }
}

#[cfg(test)]
mod tests {
    use super::gaps;

    /// The gaps of a few covers, against the encounters counted one by one.
    #[test]
    fn gaps_are_the_encounters_no_range_holds() {
        let cases: [(Vec<[u64; 2]>, u64); 4] = [
            (vec![[0, 5], [5, 10]], 10),
            (vec![[5, 10]], 12),
            (vec![[2, 4], [0, 1], [8, 9]], 10),
            (vec![], 3),
        ];
        for (ranges, total) in cases {
            let held = |i: u64| ranges.iter().any(|r| r[0] <= i && i < r[1]);
            let brute: Vec<u64> = (0..total).filter(|&i| !held(i)).collect();
            let from_gaps: Vec<u64> = gaps(ranges.clone(), total)
                .iter()
                .flat_map(|[a, b]| *a..*b)
                .collect();
            assert_eq!(brute, from_gaps, "{ranges:?} of {total}");
        }
    }
}
