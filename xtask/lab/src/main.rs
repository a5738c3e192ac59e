//! `xtask-lab`: the tasks of `cargo xtask` that fly the simulator, in
//! release. `cargo xtask` (the `xtask` package, which has no dependencies)
//! runs this binary for them, so that `cargo xtask test` never builds the
//! simulator in release.
//!
//! - `reproduce [--check]`: the project's main job (docs/reproduction.md).
//! - `ablation`: the measured effect of each deviation from the printed
//!   laws (docs/deviations.md).
//! - `calibrate [--sweep]`: the C_D0 for which Simulation 1 takes the
//!   paper's 41.35 s (docs/reproduction.md).
//! - `fuzz [--cases N] [--seed S]`: 10⁶ seeded cases over the geometry and
//!   the scenario, campaign and `.daa` loaders; panics, non-finite outputs
//!   and contract violations must all be 0.
//! - `safety`: the closing-speed table of docs/safety.md.

mod ablation;
mod aircraft;
mod calibrate;
mod claims;
mod fuzz;
mod reproduce;
mod safety;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The workspace's root (this package is `xtask/lab/`).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap_or_else(|_| Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("reproduce") => reproduce::reproduce(&root(), args.iter().any(|a| a == "--check")),
        Some("ablation") => ablation::ablation(&root()),
        Some("calibrate") if args.iter().any(|a| a == "--sweep") => calibrate::sweep(&root()),
        Some("calibrate") => calibrate::calibrate(&root()),
        Some("fuzz") => fuzz::fuzz(&root(), &args[1..]),
        Some("safety") => safety::safety(&root()),
        _ => {
            eprintln!(
                "usage: xtask-lab reproduce [--check] | ablation | calibrate [--sweep] | fuzz [--cases N] [--seed S] | safety"
            );
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
