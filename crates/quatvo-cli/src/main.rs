//! `quatvo`: the command-line front end.
//!
//! - `quatvo run SCENARIO [--out DIR] [--no-plots]` flies a scenario and
//!   writes `trajectory.csv`, `summary.json` and the SVG plots
//!   (`trajectory.svg`, `distance.svg`, `states.svg`) into DIR (default
//!   `out/<name>/`). With obstacles and avoidance on, the same encounter is
//!   also flown without avoidance and drawn dashed.
//! - `quatvo validate SCENARIO` checks a scenario file.
//!
//! Exit codes: 0 success, 1 bad input, 2 simulation failure.

use clap::{Parser, Subcommand};
use quatvo_sim::{Scenario, SimError, output, plot, run};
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
        /// Skip the SVG plots.
        #[arg(long)]
        no_plots: bool,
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

/// The run's plots, with the no-avoidance twin when there is something to
/// avoid.
fn plots(
    s: &Scenario,
    result: &quatvo_sim::RunResult,
    dir: &std::path::Path,
) -> Result<(), SimError> {
    let twin = if s.guidance.avoidance_enabled && !s.obstacles.is_empty() {
        let mut off = s.clone();
        off.guidance.avoidance_enabled = false;
        Some(run(&off)?)
    } else {
        None
    };
    let ctx = plot::PlotContext {
        title: &s.raw.name,
        obstacles: &s.obstacles,
        protected_radius_m: s.guidance.protected_radius_m,
        goal_n: s.guidance.goal_n,
    };
    plot::write_run_plots(
        dir,
        &ctx,
        &result.records,
        twin.as_ref().map(|r| &r.records[..]),
    )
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
        Command::Run {
            scenario,
            out,
            no_plots,
        } => {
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
            if !no_plots && let Err(e) = plots(&s, &result, &dir) {
                return exit_for(&e);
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
