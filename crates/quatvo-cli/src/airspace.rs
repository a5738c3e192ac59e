//! `quatvo airspace FILE --out DIR [--threads N]`: flies an airspace file
//! (every density × arm), prints one progress line per simulated ten
//! minutes on stderr and the summary's table on stdout.

use quatvo_campaign::AirspaceRun;
use quatvo_campaign::airspace_out::ArmProgress;
use std::path::Path;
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
                          duration, minimum separation, intrusion depth
  summary.json            per arm: flight hours, conflicts, losses per flight
                          hour with an exact Poisson 95 % interval, time in
                          loss, the domino effect against `none`, mean and
                          p95 extra path and time, delayed spawns; the SHA-256
                          of every input
  summary.md              the same as tables
With [sweep], each density's arms are under rate-<flights per hour>/.
Results are the same bit for bit for any --threads.";

fn fail(e: impl std::fmt::Display, code: u8) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(code)
}

/// Runs the command.
pub fn run(file: &Path, out: &Path, threads: Option<usize>) -> ExitCode {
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
    let summary = match pool
        .install(|| quatvo_campaign::airspace_out::fly_to_dir(&run, out, &mut progress))
    {
        Ok(s) => s,
        Err(e) => return fail(e, 2),
    };
    println!(
        "{}: {} density(ies) × {} arms in {:.1} s, wrote {}\n",
        run.file.name,
        run.densities.len(),
        run.arms.len(),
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
