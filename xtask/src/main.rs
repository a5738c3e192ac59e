//! `cargo xtask`: project automation.
//!
//! - `cargo xtask reproduce`: the project's main job (see docs/reproduction.md).
//! - `cargo xtask ablation`: the measured effect of each deviation from the
//!   printed laws (docs/deviations.md).
//! - `cargo xtask calibrate`: the C_D0 for which Simulation 1 takes the
//!   paper's 41.35 s (docs/reproduction.md).
//! - `cargo xtask fuzz`: 10⁶ seeded cases over the geometry and the
//!   scenario loader; panics, non-finite outputs and contract violations
//!   must all be 0.
//! - `cargo xtask safety`: the closing-speed table of docs/safety.md.
//! - `cargo xtask test`: every test: `cargo test --workspace`, then the
//!   Python package built into a virtual environment and its pytest suite.
//! - `cargo xtask py-bench`: `quatvo.run`'s overhead over Rust.

mod ablation;
mod calibrate;
mod claims;
mod fuzz;
mod python;
mod reproduce;
mod safety;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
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
        Some("test") => python::test(&root()),
        Some("py-bench") => python::bench(&root()),
        _ => {
            eprintln!(
                "usage: cargo xtask reproduce [--check] | ablation | calibrate [--sweep] | fuzz [--cases N] [--seed S] | safety | test | py-bench"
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
