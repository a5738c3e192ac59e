//! `quatvo`: the command-line front end.
//!
//! - `quatvo run SCENARIO [--out DIR]` flies a scenario and writes
//!   `trajectory.csv` and `summary.json` into DIR (default `out/<name>/`).
//! - `quatvo validate SCENARIO` checks a scenario file.
//!
//! Exit codes: 0 success, 1 bad input, 2 simulation failure.

use clap::{Parser, Subcommand};
use quatvo_sim::{Scenario, SimError, output, run};
use std::path::PathBuf;
use std::process::ExitCode;

/// quatvo: 3D velocity-obstacle guidance for fixed-wing UAVs.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fly a scenario; write trajectory.csv and summary.json.
    Run {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Output folder (default: out/<scenario name>/).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Check a scenario file and print what is wrong with it.
    Validate {
        /// The scenario file (TOML).
        scenario: PathBuf,
    },
}

fn exit_for(e: &SimError) -> ExitCode {
    eprintln!("error: {e}");
    if e.is_input_error() {
        ExitCode::from(1)
    } else {
        ExitCode::from(2)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Validate { scenario } => match Scenario::from_path(&scenario) {
            Ok(s) => {
                println!(
                    "{}: ok ({}, {} obstacle(s))",
                    scenario.display(),
                    s.raw.name,
                    s.obstacles.len()
                );
                ExitCode::SUCCESS
            }
            Err(e) => exit_for(&e),
        },
        Command::Run { scenario, out } => {
            let s = match Scenario::from_path(&scenario) {
                Ok(s) => s,
                Err(e) => return exit_for(&e),
            };
            let result = match run(&s) {
                Ok(r) => r,
                Err(e) => return exit_for(&e),
            };
            let dir = out.unwrap_or_else(|| PathBuf::from("out").join(&s.raw.name));
            if let Err(e) = output::write_run(&dir, &result, s.obstacles.len()) {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
            let m = &result.summary;
            let opt =
                |v: Option<f64>, unit: &str| v.map_or("-".to_owned(), |x| format!("{x:.2} {unit}"));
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
            println!(
                "  avoidance           {}",
                if iv.is_empty() {
                    "-".into()
                } else {
                    iv.join(", ")
                }
            );
            println!(
                "  peak thrust         {:.1} N, peak deflection {:.2} deg",
                m.max_thrust_n, m.max_abs_deflection_deg
            );
            println!(
                "  saturated           {:.2} s (thrust {:.2} s, surfaces {:.2} s)",
                m.saturated_time_s, m.thrust_saturated_time_s, m.surface_saturated_time_s
            );
            println!("  wrote               {}", dir.display());
            ExitCode::SUCCESS
        }
    }
}
