//! One flight of the `closed_loop` bench's first pair, for an instruction
//! counter: `run` of the paper's Simulation 1 (`run`), the stepper alone
//! with no observers (`stepper`), or the bare plant over the same number
//! of 1 ms steps with its inputs held (`bare`). On a shared machine, whose
//! clock the other tenants move, `valgrind --tool=callgrind` counts the
//! instructions of each exactly, so their ratio does not drift between
//! runs (docs/performance.md). It is not a timing: the plant's
//! transcendental functions and the loop's memory traffic take different
//! times per instruction.
//!
//! `run` and `stepper` take a variant after them, as the bench has
//! them: `defaults` (Simulation 1 as a new file flies it, without the
//! lines that state the paper's choices) or `defaults-well-clear` (those
//! defaults with `protect = "well-clear"`).
//!
//! ```sh
//! cargo build --release -p quatvo-benches --example closed_loop_once
//! valgrind --tool=callgrind target/release/examples/closed_loop_once run    # prints its steps, N
//! valgrind --tool=callgrind target/release/examples/closed_loop_once stepper
//! valgrind --tool=callgrind target/release/examples/closed_loop_once bare N
//! valgrind --tool=callgrind target/release/examples/closed_loop_once run defaults
//! ```

use quatvo_dynamics::{Controls, Plant};
use quatvo_io::LoadScenario as _;
use quatvo_sim::{SimConfig, run};
use std::hint::black_box;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper");
    let config = std::fs::read_to_string(dir.join("sim1.toml"))
        .map_err(|e| e.to_string())
        .and_then(|text| variant(&text))
        .and_then(|text| {
            SimConfig::from_toml_str(&text, "sim1.toml", Some(&dir)).map_err(|e| e.to_string())
        });
    let (mode, config) = match (std::env::args().nth(1), config) {
        (Some(mode), Ok(config)) => (mode, config),
        (_, Err(e)) => {
            eprintln!("closed_loop_once: {e}");
            return ExitCode::FAILURE;
        }
        (None, _) => {
            eprintln!("usage: closed_loop_once run|stepper|bare STEPS");
            return ExitCode::FAILURE;
        }
    };
    match fly(&mode, &config) {
        Ok(steps) => {
            println!("{mode}: {steps} plant steps");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("closed_loop_once: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Simulation 1's text for the variant named after `run` or `stepper`
/// (none: the paper's file as it is).
fn variant(text: &str) -> Result<String, String> {
    let mode = std::env::args().nth(1);
    let name = std::env::args()
        .nth(2)
        .filter(|_| mode.as_deref() != Some("bare"));
    match name.as_deref() {
        None => Ok(text.to_owned()),
        Some("defaults") => Ok(quatvo_benches::without_paper_choices(text)),
        Some("defaults-well-clear") => Ok(quatvo_benches::defaults_well_clear(text)),
        Some(other) => Err(format!(
            "`{other}` is not a variant: defaults or defaults-well-clear"
        )),
    }
}

/// Flies `mode` once; returns its plant steps.
fn fly(mode: &str, config: &SimConfig) -> Result<usize, String> {
    let dt_s = config.time().spec.plant_step_s;
    match mode {
        "run" => {
            let t_s = run(black_box(config))
                .map_err(|e| e.to_string())?
                .summary
                .sim_time_s;
            Ok((t_s / dt_s).round() as usize)
        }
        "stepper" => {
            let mut sim =
                quatvo_sim::Simulation::new(black_box(config)).map_err(|e| e.to_string())?;
            black_box(
                sim.run_until(f64::INFINITY, &mut [])
                    .map_err(|e| e.to_string())?,
            );
            Ok((sim.time_s() / dt_s).round() as usize)
        }
        "bare" => {
            // As many steps as `run` prints (its own count is not taken
            // here, which would add a flight to the bare plant's).
            let steps = std::env::args()
                .nth(2)
                .and_then(|s| s.parse::<usize>().ok())
                .filter(|&n| n <= 10_000_000)
                .ok_or("bare needs its step count (at most 10^7), as `run` prints it")?;
            bare_plant(config, steps).map_err(|e| e.to_string())?;
            Ok(steps)
        }
        other => Err(format!("`{other}` is not a mode: run, stepper or bare")),
    }
}

/// The bench's bare plant: `config`'s ownship over `steps` steps of 1 ms
/// with its inputs held.
fn bare_plant(
    config: &SimConfig,
    steps: usize,
) -> Result<glam::DVec3, quatvo_dynamics::DynamicsError> {
    let held = Controls {
        thrust_n: 40.0,
        surfaces_rad: glam::DVec3::new(0.0, -0.02, 0.0),
    };
    let ownship = config.ownship();
    let mut p = Plant::new(ownship.model().clone(), ownship.spec().initial);
    for _ in 0..steps {
        p.step(black_box(held), 1e-3)?;
    }
    Ok(black_box(p.state.p_n))
}
