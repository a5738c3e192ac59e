//! `cargo xtask`: project automation.
//!
//! - `cargo xtask test`: every test: `cargo test --workspace`, then the
//!   Python package built into a virtual environment and its pytest suite
//!   (`python.rs`).
//! - `cargo xtask py-bench`: `quatvo.run`'s overhead over Rust.
//! - `cargo xtask reproduce [--check]`, `ablation`, `calibrate [--sweep]`,
//!   `fuzz [--cases N] [--seed S]`, `safety`: the tasks that fly the
//!   simulator, which this runs as `xtask-lab` (`xtask/lab/`) in release.
//!
//! This package has no dependencies, so that `cargo xtask test` on a
//! fresh clone builds it in seconds and then compiles only what the tests
//! need, once (docs/performance.md).

mod python;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The subcommands `xtask-lab` runs.
const LAB: [&str; 5] = ["reproduce", "ablation", "calibrate", "fuzz", "safety"];

/// Runs `xtask-lab ARGS` in release, with its exit code.
fn lab(args: &[String]) -> ExitCode {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = std::process::Command::new(cargo)
        .args(["run", "--release", "-q", "-p", "xtask-lab", "--"])
        .args(args)
        .current_dir(root())
        .status();
    match status {
        Ok(s) if s.success() => ExitCode::SUCCESS,
        Ok(s) => ExitCode::from(u8::try_from(s.code().unwrap_or(1)).unwrap_or(1)),
        Err(e) => {
            eprintln!("error: cargo run -p xtask-lab: {e}");
            ExitCode::FAILURE
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some(task) if LAB.contains(&task) => return lab(&args),
        Some("test") => python::test(&root()),
        Some("py-bench") => python::bench(&root()),
        _ => {
            eprintln!(
                "usage: cargo xtask test | py-bench | reproduce [--check] | ablation | calibrate [--sweep] | fuzz [--cases N] [--seed S] | safety"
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
