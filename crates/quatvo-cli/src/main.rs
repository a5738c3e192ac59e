//! `quatvo`: the command-line front end.
//!
//! - `quatvo run SCENARIO [--out DIR] [--no-plots]` flies a scenario and
//!   writes its output folder (default `out/<name>/`) as one set.
//! - `quatvo validate SCENARIO` checks a scenario file: it accepts only
//!   what `run` can fly.
//! - `quatvo import-daa FILE.daa --template SCENARIO --out NEW.toml` turns
//!   a DAIDALUS encounter into a scenario (and its recorded tracks);
//!   `quatvo run … --daa OUT.daa` writes a run's traffic as `.daa`.
//! - `quatvo campaign FILE --out DIR [--encounters N] [--threads N]
//!   [--shard K/N]` flies an encounter campaign; `quatvo campaign merge
//!   DIR... --out DIR` merges its shards; `quatvo campaign status DIR...`
//!   says which are done, interrupted or missing (exit 3 until complete).
//!
//! - `quatvo airspace FILE --out DIR [--threads N] [--shard K/N]
//!   [--resume]` flies an airspace file: traffic spawned into a sector,
//!   every arm, every density; `quatvo airspace merge DIR... --out DIR`
//!   merges its shards.
//!
//! Exit codes: 0 success, 1 bad input, 2 simulation failure (for a
//! campaign: some encounters could not be flown, and the set, written
//! whole, says which), 3 a campaign not yet complete (`status`), 64 usage
//! error.

mod airspace;
mod args;
mod campaign;
mod progress;
mod status;

use clap::{Arg, ArgAction, Command};
use quatvo_io::LoadScenario as _;
use quatvo_io::{ScenarioFile, input, output};
use quatvo_sim::{SimConfig, SimError, Summary};
use std::path::PathBuf;
use std::process::ExitCode;

const RUN_HELP: &str = "\
Output files (in DIR, replaced as one set):
  trajectory.csv  samples at the record interval; a header with units
  guidance.csv    one row per guidance step: mode, reason, lambda, plane,
                  Fig. 5 case, selection source, v_avo
  summary.json    metrics: arrival, minimum separation, avoidance, saturation,
                  the physical limit (avoidable), every UAV (uavs)
  trajectory-<name>.csv, guidance-<name>.csv   the same for each further
                  UAV ([[uavs]]); the first UAV's are the two above
  trajectory.svg, distance.svg, states.svg   plots (unless --no-plots)
With --daa OUT.daa, the run's traffic (every UAV, the first as the ownship,
and every obstacle) at each recorded sample, in DAIDALUS's Euclidean form
(x east, y north, z up; m, m/s, s).

Exit codes:
  0   success
  1   bad input (the message names the file, the key and the problem)
  2   the simulation failed (the message names the time and the variable);
      for a campaign, some encounters could not be flown (the output set is
      whole, and their rows in runs.parquet carry `error`)
  64  usage error";

/// `--allow-outside`: read the files a scenario names outside its folder.
fn allow_outside() -> Arg {
    Arg::new("allow-outside")
        .long("allow-outside")
        .help("Read aircraft files and tracks outside the scenario's folder too")
        .action(ArgAction::SetTrue)
}

/// The command line (clap's builder API: no derive macro, so the build
/// needs no second major version of syn).
fn cli() -> Command {
    let scenario = || {
        Arg::new("scenario")
            .help("The scenario file (TOML)")
            .value_name("SCENARIO")
            .required(true)
            .value_parser(clap::value_parser!(PathBuf))
    };
    Command::new("quatvo")
        .version(env!("CARGO_PKG_VERSION"))
        .about("quatvo: 3D velocity-obstacle guidance for fixed-wing UAVs")
        .subcommand_required(true)
        .arg_required_else_help(true)
        .subcommand(
            Command::new("run")
                .about("Fly a scenario; write its output folder")
                .after_help(RUN_HELP)
                .arg(scenario())
                .arg(
                    Arg::new("out")
                        .long("out")
                        .help("Output folder (default: out/<scenario name>/)")
                        .value_name("DIR")
                        .value_parser(clap::builder::NonEmptyStringValueParser::new()),
                )
                .arg(
                    Arg::new("no-plots")
                        .long("no-plots")
                        .help("Skip the SVG plots")
                        .action(ArgAction::SetTrue),
                )
                .arg(allow_outside())
                .arg(
                    Arg::new("daa")
                        .long("daa")
                        .help("Also write the run's traffic as a DAIDALUS .daa file")
                        .value_name("OUT.daa")
                        .value_parser(clap::value_parser!(PathBuf)),
                ),
        )
        .subcommand(campaign_cli())
        .subcommand(airspace::cli())
        .subcommand(
            Command::new("import-daa")
                .about("Turn a DAIDALUS .daa encounter into a scenario file")
                .after_help(IMPORT_HELP)
                .arg(
                    Arg::new("daa")
                        .help("The encounter (.daa)")
                        .value_name("FILE.daa")
                        .required(true)
                        .value_parser(clap::value_parser!(PathBuf)),
                )
                .arg(
                    Arg::new("template")
                        .long("template")
                        .help("The scenario that gives the aircraft, goal distance, gains and settings")
                        .value_name("SCENARIO")
                        .required(true)
                        .value_parser(clap::value_parser!(PathBuf)),
                )
                .arg(
                    Arg::new("out")
                        .long("out")
                        .help("The new scenario file; its recorded tracks go beside it")
                        .value_name("NEW.toml")
                        .required(true)
                        .value_parser(clap::value_parser!(PathBuf)),
                ),
        )
        .subcommand(
            Command::new("validate")
                .about("Check a scenario (or airspace) file and print what is wrong with it")
                .arg(scenario())
                .arg(allow_outside()),
        )
}

const CAMPAIGN_HELP: &str = "\
Output files (in DIR, replaced as one set):
  runs.parquet    one row per encounter and arm: the draw (and its
                  redraws), the minimum separations, LoS, NMAC, loss of
                  well clear, alerts, mode switches, saturation, end time,
                  extra time and path against `none`, the physical limit
  summary.json    per arm: los, los_rate, los_rate_ci95 (Wilson),
                  risk_ratio, risk_ratio_ci95 (exact conditional), induced,
                  unresolved, the same for nmac_* and lowc_* (the field's
                  volumes), mean/p95 extra time, alert and nuisance-alert
                  rates; the SHA-256 of every input (digest, inputs)
  summary.md      the same as a table, with min-separation-cdf.svg,
                  risk-ratio.svg and miss-vs-angle-<arm>.svg
  shard.json      what `merge` needs: the file, the SHA-256 of every input,
                  the range and K/N
While it runs, finished chunks of encounters are kept in DIR.partial;
--resume goes on from them after an interruption (removed at the end), and
is refused if an input changed. Progress: a bar on a terminal, plain lines
otherwise (batch logs). `quatvo campaign status DIR...` lists what is done,
interrupted and missing.
Results are the same for any --threads, any --shard split (merged) and
any interruption (resumed).";

fn campaign_cli() -> Command {
    Command::new("campaign")
        .about("Fly an encounter campaign (or merge its shards)")
        .after_help(CAMPAIGN_HELP)
        .args_conflicts_with_subcommands(true)
        .subcommand_negates_reqs(true)
        .arg(
            args::path("file", "The campaign file (TOML)")
                .value_name("FILE")
                .required(true),
        )
        .arg(args::out())
        .arg(
            Arg::new("encounters")
                .long("encounters")
                .help("Replaces the file's number of encounters")
                .value_name("N")
                .value_parser(clap::value_parser!(u64)),
        )
        .arg(args::threads())
        .arg(args::shard("Fly only shard K of N (1-based), for `merge`"))
        .arg(args::resume(
            "Go on from the checkpoints (DIR.partial) of an interrupted run",
        ))
        .arg(
            Arg::new("chunk")
                .long("chunk")
                .help("Encounters per checkpoint (default 256)")
                .value_name("N")
                .default_value("256")
                .value_parser(clap::value_parser!(u64).range(1..)),
        )
        .subcommand(
            Command::new("status")
                .about(
                    "How far a campaign's shards got: done, interrupted or not flown, and \
                     the shards and encounters missing (exit 0: complete, 3: not yet)",
                )
                .arg(
                    args::path("dirs", "The shards' output folders")
                        .value_name("DIR")
                        .num_args(1..)
                        .required(true),
                ),
        )
        .subcommand(args::merge(
            "Merge the folders of a campaign's shards into one",
        ))
}

fn campaign_cmd(m: &clap::ArgMatches) -> ExitCode {
    let p = |m: &clap::ArgMatches, k: &str| m.get_one::<PathBuf>(k).cloned().unwrap_or_default();
    if let Some(("status", mm)) = m.subcommand() {
        return status::status(&args::dirs(mm));
    }
    if let Some(("merge", mm)) = m.subcommand() {
        return campaign::merge(&args::dirs(mm), &p(mm, "out"));
    }
    campaign::run(&campaign::RunArgs {
        file: p(m, "file"),
        out: p(m, "out"),
        encounters: m.get_one::<u64>("encounters").copied(),
        threads: m.get_one::<u16>("threads").map(|&t| usize::from(t)),
        shard: m.get_one::<String>("shard").cloned(),
        resume: m.get_flag("resume"),
        chunk: m.get_one::<u64>("chunk").copied().unwrap_or(256),
    })
}

/// EX_USAGE of sysexits.h.
const EXIT_USAGE: u8 = 64;

fn exit_for(e: &SimError) -> ExitCode {
    eprintln!("error: {e}");
    if e.is_input_error() {
        ExitCode::from(1)
    } else {
        ExitCode::from(2)
    }
}

fn print_summary(m: &Summary, dir: &std::path::Path, wall_s: f64) {
    let opt = |v: Option<f64>, unit: &str| v.map_or("-".to_owned(), |x| format!("{x:.2} {unit}"));
    println!(
        "{}: {:?} after {:.2} s",
        m.scenario, m.outcome, m.sim_time_s
    );
    println!("  arrival time        {}", opt(m.arrival_time_s, "s"));
    println!(
        "  min separation      {} at {} (r_ps = {} m){}",
        opt(m.min_separation_m, "m"),
        opt(m.min_separation_time_s, "s"),
        m.protected_radius_m,
        if m.conflict { "  CONFLICT" } else { "" }
    );
    let iv: Vec<String> = m
        .avoidance_intervals_s
        .iter()
        .map(|[a, b]| format!("{a:.1}-{b:.1} s"))
        .collect();
    let iv = if iv.is_empty() {
        "-".into()
    } else {
        iv.join(", ")
    };
    println!("  avoidance           {iv}");
    match (m.avoidable, m.avoidable_margin_m) {
        (Some(true), Some(x)) => println!("  physical limit      avoidable (margin {x:.1} m)"),
        (Some(false), Some(x)) => println!(
            "  physical limit      PHYSICALLY UNAVOIDABLE: the best manoeuvre within the \
             load-factor limit misses r_ps by {:.1} m",
            -x
        ),
        _ => println!("  physical limit      - (no threat)"),
    }
    if m.uavs.len() > 1 {
        for u in &m.uavs {
            println!(
                "  {:<18}  arrival {}, min separation {}{}",
                u.name,
                opt(u.arrival_time_s, "s"),
                opt(u.min_separation_m, "m"),
                if u.conflict { "  CONFLICT" } else { "" }
            );
        }
    }
    println!(
        "  peak thrust         {:.1} N, peak deflection {:.2} deg",
        m.max_thrust_n, m.max_abs_deflection_deg
    );
    println!(
        "  saturated           {:.2} s (thrust {:.2} s, surfaces {:.2} s)",
        m.saturated_time_s, m.thrust_saturated_time_s, m.surface_saturated_time_s
    );
    println!("  wall time           {wall_s:.3} s");
    println!("  wrote               {}", dir.display());
}

const IMPORT_HELP: &str = "\
The ownship (the first aircraft of the file) starts at its first state,
wings level along its velocity, and flies at its own speed to a goal ahead
on its first track, as far from it as the template's goal is from the
template's start. Every other aircraft becomes an intruder: a recorded track
NEW-<name>.csv beside NEW.toml (t_s,x_n_m,y_n_m,z_n_m) when it has two or more
states, else constant velocity. Geodetic files (lat lon alt trk gs vs) are
placed in the NED frame at the ownship's first latitude and longitude,
height 0 (WGS-84). The units rows are honoured (deg, ft, nmi, m, knot, fpm,
m/s, s, ms, ...).";

/// `quatvo import-daa`: the scenario, its tracks and (when the template
/// names an aircraft file) a copy of that file, written into a temporary
/// folder beside `out`, validated there, then moved into place; nothing is
/// left behind when anything fails.
fn import_daa(
    daa: &std::path::Path,
    template: &std::path::Path,
    out: &std::path::Path,
) -> ExitCode {
    match import_daa_inner(daa, template, out) {
        Ok(lines) => {
            for l in lines {
                println!("{l}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// The body of [`import_daa`]: the lines to print, or the error.
fn import_daa_inner(
    daa: &std::path::Path,
    template: &std::path::Path,
    out: &std::path::Path,
) -> Result<Vec<String>, String> {
    output::check_not_input(out, &[daa, template]).map_err(|e| e.to_string())?;
    refuse_link(out)?;
    let text = input::read_text(daa).map_err(|e| e.to_string())?;
    let parsed = quatvo_io::daa::read_daa(&text).map_err(|e| format!("{}: {e}", daa.display()))?;
    let tpl_text = input::read_text(template).map_err(|e| e.to_string())?;
    let tpl = ScenarioFile::parse(&tpl_text, &template.display().to_string())
        .map_err(|e| e.to_string())?;
    for r in &tpl.renamed {
        eprintln!("warning: {}: {r}", template.display());
    }
    let tpl = tpl.scenario;
    let stem = out
        .file_stem()
        .map_or("imported".into(), |s| s.to_string_lossy().into_owned());
    let mut imp = quatvo_io::daa::to_scenario(&parsed, &tpl, &stem)
        .map_err(|e| format!("{}: {e}", daa.display()))?;
    imp.scenario.name = stem.clone();
    imp.scenario.description = format!(
        "Imported from {} with the template {}",
        daa.display(),
        template.display()
    );
    let mut files = imp.tracks.clone();
    // The template's aircraft file goes beside the new scenario, so that
    // the scenario names only files in its own folder.
    if imp.scenario.aircraft.model.ends_with(".toml") {
        let from = input::resolve(&imp.scenario.aircraft.model, template.parent(), false)
            .and_then(|p| input::read_text(&p))
            .map_err(|e| format!("{}: `aircraft.model`: {e}", template.display()))?;
        let name = format!("{stem}-aircraft.toml");
        imp.scenario.aircraft.model.clone_from(&name);
        files.push((name, from));
    }
    let toml = imp.scenario.to_toml_string().map_err(|e| e.to_string())?;
    let dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    for (name, _) in &files {
        let target = dir.join(name);
        output::check_not_input(&target, &[daa, template]).map_err(|e| e.to_string())?;
        refuse_link(&target)?;
    }
    let file_name = out
        .file_name()
        .map(std::ffi::OsStr::to_os_string)
        .unwrap_or_default();
    files.push((file_name.to_string_lossy().into_owned(), toml));
    write_validated_set(dir, &files, &imp.scenario, &out.display().to_string())?;
    let mut lines: Vec<String> = imp.notes.iter().map(|n| format!("note: {n}")).collect();
    lines.push(format!(
        "{}: {} aircraft from {} ({} recorded track(s)); ownship `{}`",
        out.display(),
        parsed.names().len(),
        daa.display(),
        imp.tracks.len(),
        parsed.ownship()
    ));
    Ok(lines)
}

/// Refuses an output path that is a symbolic link (it would be replaced).
fn refuse_link(path: &std::path::Path) -> Result<(), String> {
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(format!(
            "{}: is a symbolic link; name the file itself (the link would be replaced)",
            path.display()
        ));
    }
    Ok(())
}

/// Writes `files` (name, text) into a temporary folder in `dir`, checks
/// that `scenario` loads from there, then moves each file into `dir`.
fn write_validated_set(
    dir: &std::path::Path,
    files: &[(String, String)],
    scenario: &ScenarioFile,
    shown: &str,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let tmp = tempfile_dir(dir)?;
    for (name, text) in files {
        std::fs::write(tmp.path().join(name), text).map_err(|e| format!("{name}: {e}"))?;
    }
    SimConfig::from_file(scenario, shown, Some(tmp.path())).map_err(|e| e.to_string())?;
    for (name, _) in files {
        std::fs::rename(tmp.path().join(name), dir.join(name))
            .map_err(|e| format!("{}: {e}", dir.join(name).display()))?;
    }
    Ok(())
}

fn tempfile_dir(dir: &std::path::Path) -> Result<tempfile::TempDir, String> {
    tempfile::Builder::new()
        .prefix(".quatvo-import-")
        .tempdir_in(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))
}

/// Reads and validates `scenario`, with the files it names (they must lie
/// in its folder unless `allow_outside`), and returns them for the output
/// checks.
fn load(
    scenario: &std::path::Path,
    allow_outside: bool,
) -> Result<(SimConfig, Vec<PathBuf>), SimError> {
    let shown = scenario.display().to_string();
    let text = input::read_text(scenario)?;
    let parsed = ScenarioFile::parse(&text, &shown)?;
    let raw = parsed.scenario;
    let at = quatvo_io::scenario::InputDir {
        dir: scenario.parent(),
        allow_outside,
        frozen: None,
    };
    let config = SimConfig::from_file_in(&raw, &shown, at)?.with_renamed_keys(parsed.renamed);
    for r in config.renamed_keys() {
        eprintln!("warning: {shown}: {r}");
    }
    let mut inputs = raw.input_paths(scenario.parent());
    inputs.push(scenario.to_owned());
    Ok((config, inputs))
}

fn run(
    scenario: &std::path::Path,
    out: Option<String>,
    no_plots: bool,
    daa: Option<PathBuf>,
    allow_outside: bool,
) -> ExitCode {
    let (config, inputs) = match load(scenario, allow_outside) {
        Ok(s) => s,
        Err(e) => return exit_for(&e),
    };
    let inputs: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
    let dir = out.map_or_else(|| PathBuf::from("out").join(config.name()), PathBuf::from);
    let checked = output::check_target(&dir)
        .and_then(|()| output::check_not_input(&dir, &inputs))
        .and_then(|()| match &daa {
            Some(d) => output::check_not_input(d, &inputs).and_then(|()| {
                refuse_link(d).map_err(|problem| SimError::Output {
                    path: d.display().to_string(),
                    problem,
                })
            }),
            None => Ok(()),
        });
    if let Err(e) = checked {
        return exit_for(&e);
    }
    let wall = std::time::Instant::now();
    let mut traffic = quatvo_io::daa::DaaTraffic::new(&config);
    let mut extra: Vec<&mut dyn quatvo_sim::Observer> = Vec::new();
    if daa.is_some() {
        extra.push(&mut traffic);
    }
    let flown = output::fly_to_dir_with(&config, &dir, !no_plots, &mut extra);
    drop(extra);
    let flown = flown.and_then(|s| match &daa {
        Some(path) => output::write_atomic(path, traffic.finish().as_bytes()).map(|()| s),
        None => Ok(s),
    });
    match flown {
        Ok(summary) => {
            print_summary(&summary, &dir, wall.elapsed().as_secs_f64());
            ExitCode::SUCCESS
        }
        Err(e) => exit_for(&e),
    }
}

fn main() -> ExitCode {
    let matches = match cli().try_get_matches() {
        Ok(m) => m,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(EXIT_USAGE)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let path = |m: &clap::ArgMatches| {
        m.get_one::<PathBuf>("scenario")
            .cloned()
            .unwrap_or_default()
    };
    match matches.subcommand() {
        Some(("validate", m)) => {
            let scenario = path(m);
            if let Some(code) = airspace::validate(&scenario) {
                return code;
            }
            match load(&scenario, m.get_flag("allow-outside")) {
                Ok((s, _)) => {
                    println!(
                        "{}: ok ({}, {} obstacle(s))",
                        scenario.display(),
                        s.name(),
                        s.obstacles().len()
                    );
                    ExitCode::SUCCESS
                }
                Err(e) => exit_for(&e),
            }
        }
        Some(("run", m)) => run(
            &path(m),
            m.get_one::<String>("out").cloned(),
            m.get_flag("no-plots"),
            m.get_one::<PathBuf>("daa").cloned(),
            m.get_flag("allow-outside"),
        ),
        Some(("campaign", m)) => campaign_cmd(m),
        Some(("airspace", m)) => airspace::dispatch(m),
        Some(("import-daa", m)) => {
            let p = |k: &str| m.get_one::<PathBuf>(k).cloned().unwrap_or_default();
            import_daa(&p("daa"), &p("template"), &p("out"))
        }
        _ => ExitCode::from(EXIT_USAGE),
    }
}
