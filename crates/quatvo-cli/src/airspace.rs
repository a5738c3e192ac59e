//! `quatvo airspace FILE --out DIR [--threads N] [--shard K/N] [--resume]`:
//! flies an airspace file (every density × arm, or a shard of those
//! cells), prints one progress line per simulated ten minutes on stderr
//! and the summary's table on stdout; `quatvo airspace merge DIR... --out
//! DIR` merges shards. Shards, checkpoints and the merge are
//! `quatvo_campaign::airspace_shard`'s (shared with the Python package).

use crate::args;
use clap::{ArgMatches, Command};
use quatvo_campaign::AirspaceRun;
use quatvo_campaign::airspace_out::ArmProgress;
use quatvo_campaign::airspace_shard::{self, FlyOptions};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

pub const HELP: &str = "\
Output files (in DIR, replaced as one set):
  <arm>/flights.parquet   one row per flight: flow, requested, spawn and end
                          times, how it ended (arrived, edge, duration), path
                          and direct route, extra path and time (arrived
                          flights), minimum separation (within DTHR), losses
  <arm>/los.parquet       one row per loss of separation (the NMAC cylinder
                          of the base's [separation]): the pair, start, end,
                          duration, minimum separation, intrusion depth,
                          where (the pair's midpoint at its least distance)
  <arm>/top-view.svg      the sector, every flight's track (a point every
                          10 s, or 20, 40, ... past 300,000 points) and
                          each loss of separation (red ×)
  summary.json            per arm: flight hours, conflicts, losses per flight
                          hour with an exact Poisson 95 % interval, time in
                          loss, the domino effect against `none`, mean and
                          p95 extra path and time, delayed spawns; the SHA-256
                          of every input
  summary.md              the same as tables
  <arm>/counts.json       what the summary is computed from
  shard.json              what `merge` needs: the cells, the SHA-256 of every
                          input
With [sweep], each density's arms are under rate-<flights per hour>/.
A cell is one density × one arm; --shard K/N flies cells
[(K-1)·C/N, K·C/N) and `quatvo airspace merge` puts shards together.
Each finished cell is kept in DIR.partial until the set is written;
--resume goes on from there. Results are the same bit for bit for any
--threads, any --shard split (merged) and any resume.";

/// The `airspace` command and its `merge`.
pub fn cli() -> Command {
    Command::new("airspace")
        .about("Fly an airspace file: traffic in a sector, every arm (and density)")
        .after_help(HELP)
        .args_conflicts_with_subcommands(true)
        .subcommand_negates_reqs(true)
        .arg(
            args::path("file", "The airspace file (TOML)")
                .value_name("FILE")
                .required(true),
        )
        .arg(args::out())
        .arg(args::threads())
        .arg(args::shard(
            "Fly only shard K of N (1-based) of the cells, for `merge`",
        ))
        .arg(args::resume(
            "Keep the cells (DIR.partial) an interrupted run finished",
        ))
        .subcommand(args::merge(
            "Merge the folders of an airspace run's shards into one",
        ))
}

/// Runs `quatvo airspace …`.
pub fn dispatch(m: &ArgMatches) -> ExitCode {
    let p = |m: &ArgMatches, k: &str| m.get_one::<PathBuf>(k).cloned().unwrap_or_default();
    if let Some(("merge", mm)) = m.subcommand() {
        let dirs = args::dirs(mm);
        return match airspace_shard::merge(&dirs, &p(mm, "out")) {
            Ok(s) => {
                println!(
                    "merged {} shard(s) into {}\n",
                    dirs.len(),
                    p(mm, "out").display()
                );
                print!("{}", quatvo_campaign::airspace_out::markdown(&s));
                ExitCode::SUCCESS
            }
            Err(e) => fail(e, 1),
        };
    }
    let shard = match m
        .get_one::<String>("shard")
        .map(|s| crate::campaign::parse_shard(s))
    {
        None => None,
        Some(Ok(kn)) => Some(kn),
        Some(Err(e)) => return fail(e, 64),
    };
    let opts = FlyOptions {
        shard,
        resume: m.get_flag("resume"),
    };
    let threads = m.get_one::<u16>("threads").map(|&t| usize::from(t));
    run(&p(m, "file"), &p(m, "out"), threads, opts)
}

fn fail(e: impl std::fmt::Display, code: u8) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(code)
}

/// Flies `file` into `out`.
fn run(file: &Path, out: &Path, threads: Option<usize>, opts: FlyOptions) -> ExitCode {
    let run = match AirspaceRun::from_path(file) {
        Ok(r) => r,
        Err(e) => return fail(e, 1),
    };
    let base = file.parent().unwrap_or(Path::new(".")).join(&run.file.base);
    let checked = quatvo_io::output::check_target(out)
        .and_then(|()| quatvo_io::output::check_not_input(out, &[file, base.as_path()]));
    if let Err(e) = checked {
        return fail(e, 1);
    }
    let pool = match rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
    {
        Ok(p) => p,
        Err(e) => return fail(e, 64),
    };
    let wall = Instant::now();
    let mut last = Instant::now();
    let mut arm_start = Instant::now();
    let name = run.file.name.clone();
    let mut progress = |label: &str, event: ArmProgress<'_>| {
        match event {
            ArmProgress::Start => arm_start = Instant::now(),
            ArmProgress::Kept => eprintln!("{name} {label}: kept from the checkpoints"),
            ArmProgress::Done => eprintln!(
                "{name} {label}: flown in {:.1} s",
                arm_start.elapsed().as_secs_f64()
            ),
            ArmProgress::Step(a) => {
                let t = a.time_s();
                if (t % 600.0).abs() < 1e-6 || last.elapsed().as_secs() >= 30 {
                    last = Instant::now();
                    eprintln!(
                        "{name} {label}: t = {t:.0} s, {} aloft, {} losses, wall {:.1} s",
                        a.aloft(),
                        a.counts().los_events,
                        wall.elapsed().as_secs_f64()
                    );
                }
            }
        }
        true
    };
    let summary = match pool.install(|| airspace_shard::fly_to_dir(&run, out, opts, &mut progress))
    {
        Ok(s) => s,
        Err(quatvo_campaign::CampaignError::Invalid { problem, .. }) if opts.shard.is_some() => {
            return fail(format!("--shard {problem}"), 64);
        }
        Err(e @ quatvo_campaign::CampaignError::Checkpoint(_)) => return fail(e, 1),
        Err(e) => {
            let partial = quatvo_campaign::checkpoint::partial_dir(out);
            if partial.exists() {
                eprintln!(
                    "note: the cells flown are kept in {}; --resume goes on from them",
                    partial.display()
                );
            }
            return fail(e, 2);
        }
    };
    let cells = (run.densities.len() * run.arms.len()) as u64;
    let (k, n) = opts.shard.unwrap_or((1, 1));
    let range = quatvo_campaign::shard::shard_range(cells, k, n).unwrap_or(0..cells);
    println!(
        "{}: {} density(ies) × {} arms (cells {}..{} of {cells}) in {:.1} s, wrote {}\n",
        run.file.name,
        run.densities.len(),
        run.arms.len(),
        range.start,
        range.end,
        wall.elapsed().as_secs_f64(),
        out.display()
    );
    print!("{}", quatvo_campaign::airspace_out::markdown(&summary));
    ExitCode::SUCCESS
}

/// `quatvo validate` on an airspace file (one with a `[traffic]` table):
/// reads and checks it as `quatvo airspace` does, flies nothing. `None`
/// when `path` is not an airspace file.
pub fn validate(path: &Path) -> Option<ExitCode> {
    let text = quatvo_io::input::read_text(path).ok()?;
    let table: toml::Table = toml::from_str(&text).ok()?;
    if !table.contains_key("traffic") {
        return None;
    }
    Some(match AirspaceRun::from_path(path) {
        Ok(run) => {
            let requested: usize = run
                .densities
                .iter()
                .map(|t| t.schedule().map_or(0, |s| s.len()))
                .sum();
            println!(
                "{}: ok (airspace {}, {} arm(s), {} density(ies), {requested} flights asked for)",
                path.display(),
                run.file.name,
                run.arms.len(),
                run.densities.len()
            );
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 1),
    })
}
