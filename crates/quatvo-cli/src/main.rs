//! `quatvo`: the command-line front end.
//!
//! - `quatvo run SCENARIO [--out DIR] [--no-plots]` flies a scenario and
//!   writes its output folder (default `out/<name>/`) as one set.
//! - `quatvo validate SCENARIO` checks a scenario file: it accepts only
//!   what `run` can fly.
//!
//! Exit codes: 0 success, 1 bad input, 2 simulation failure, 64 usage error.

use clap::{Arg, ArgAction, Command};
use quatvo_sim::{SimConfig, SimError, Summary, output};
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

Exit codes:
  0   success
  1   bad input (the message names the file, the key and the problem)
  2   the simulation failed (the message names the time and the variable)
  64  usage error";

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
                ),
        )
        .subcommand(
            Command::new("validate")
                .about("Check a scenario file and print what is wrong with it")
                .arg(scenario()),
        )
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

fn run(scenario: &std::path::Path, out: Option<String>, no_plots: bool) -> ExitCode {
    let config = match SimConfig::from_path(scenario) {
        Ok(s) => s,
        Err(e) => return exit_for(&e),
    };
    let dir = out.map_or_else(|| PathBuf::from("out").join(config.name()), PathBuf::from);
    if let Err(e) = output::check_target(&dir) {
        return exit_for(&e);
    }
    let wall = std::time::Instant::now();
    match output::fly_to_dir(&config, &dir, !no_plots) {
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
            match SimConfig::from_path(&scenario) {
                Ok(s) => {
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
        ),
        _ => ExitCode::from(EXIT_USAGE),
    }
}
