//! `cargo xtask test`: every test, the Rust ones and the Python package's.
//!
//! 1. `cargo test --workspace` (but the benches, which have no tests),
//!    which also builds the `quatvo` binary
//!    (`target/debug/quatvo`) that the Python tests compare with
//!    (`QUATVO_BIN`);
//! 2. a virtual environment in `target/python/venv` with
//!    `python/requirements.lock` (installed again only when the lock file
//!    changes), and the package itself by `pip install ./python`, the
//!    README's way, built with the same `dev` profile as the tests
//!    (`MATURIN_PEP517_ARGS=--profile dev`), so that it reuses the
//!    workspace crates step 1 compiled instead of compiling them again in
//!    release;
//! 3. pytest over `python/tests`, then `python/examples/campaign.py` on a
//!    few encounters.
//!
//! One profile for all three is what keeps a cold `cargo xtask test` short
//! (docs/performance.md). The profile changes no result: Rust does not
//! reorder floating-point arithmetic at any optimisation level, so the
//! debug binary and the debug wheel give the same bytes as release ones.
//!
//! `cargo xtask py-bench` measures `quatvo.run`'s overhead over the same
//! flight kept in Rust (`python/bench/overhead.py`), into
//! `target/python/overhead.json`, with the package built in release.
//!
//! The interpreter is `$QUATVO_PYTHON`, else `python3`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn status(cmd: &mut Command) -> Result<(), String> {
    let shown = format!("{cmd:?}");
    eprintln!("xtask: {shown}");
    let start = std::time::Instant::now();
    let s = cmd.status().map_err(|e| format!("{shown}: {e}"))?;
    if s.success() {
        eprintln!("xtask: done in {:.1} s", start.elapsed().as_secs_f64());
        Ok(())
    } else {
        Err(format!("{shown} failed ({s})"))
    }
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

/// A command of the virtual environment `venv` (its `bin/` first on the
/// PATH, as `activate` does, so that pip finds maturin).
fn in_venv(venv: &Path, program: &Path) -> Command {
    let mut path = std::ffi::OsString::from(venv.join("bin"));
    if let Some(old) = std::env::var_os("PATH") {
        path.push(":");
        path.push(old);
    }
    let mut cmd = Command::new(program);
    cmd.env("PATH", path).env("VIRTUAL_ENV", venv);
    cmd
}

/// The venv's interpreter, with the lock installed and the package built
/// with the cargo profile `profile`.
fn python_env(root: &Path, profile: &str) -> Result<PathBuf, String> {
    let dir = root.join("target/python");
    let venv = dir.join("venv");
    let py = venv.join("bin/python");
    if !py.exists() {
        let base = std::env::var("QUATVO_PYTHON").unwrap_or_else(|_| "python3".into());
        status(Command::new(base).args(["-m", "venv"]).arg(&venv))?;
    }
    let lock = root.join("python/requirements.lock");
    let text = std::fs::read_to_string(&lock).map_err(|e| format!("{}: {e}", lock.display()))?;
    let stamp = venv.join("quatvo-lock.txt");
    if std::fs::read_to_string(&stamp).ok().as_deref() != Some(text.as_str()) {
        status(
            Command::new(&py)
                .args([
                    "-m",
                    "pip",
                    "install",
                    "-q",
                    "--disable-pip-version-check",
                    "-r",
                ])
                .arg(&lock),
        )?;
        std::fs::write(&stamp, &text).map_err(|e| e.to_string())?;
    }
    status(
        in_venv(&venv, &py)
            .args(["-m", "pip", "install", "-q", "--disable-pip-version-check"])
            .args(["--no-build-isolation", "--force-reinstall", "--no-deps"])
            .arg(root.join("python"))
            .env("CARGO_TARGET_DIR", root.join("target"))
            .env("MATURIN_PEP517_ARGS", format!("--profile {profile}")),
    )?;
    Ok(py)
}

/// `cargo xtask test`.
pub fn test(root: &Path) -> Result<(), String> {
    // The benches have no tests; leaving them out keeps criterion's
    // features out of the resolution the wheel must match.
    status(
        cargo()
            .args(["test", "--workspace", "--exclude", "quatvo-benches"])
            .current_dir(root),
    )?;
    let py = python_env(root, "dev")?;
    let bin = root.join("target/debug/quatvo");
    // The `pytest` script, not `python -m pytest`, which would put the
    // working folder (python/, the package's sources without their native
    // module) before the installed package on sys.path.
    let venv = root.join("target/python/venv");
    status(
        in_venv(&venv, &venv.join("bin/pytest"))
            .args(["-q", "-p", "no:cacheprovider", "tests"])
            .current_dir(root.join("python"))
            .env("QUATVO_BIN", &bin),
    )?;
    let out = root.join("target/python/example-campaign");
    status(
        Command::new(&py)
            .arg(root.join("python/examples/campaign.py"))
            .args(["--encounters", "16", "--out"])
            .arg(&out)
            .env("MPLBACKEND", "Agg")
            .current_dir(root),
    )
}

/// `cargo xtask py-bench`.
pub fn bench(root: &Path) -> Result<(), String> {
    let py = python_env(root, "release")?;
    status(
        Command::new(&py)
            .arg(root.join("python/bench/overhead.py"))
            .arg("--out")
            .arg(root.join("target/python/overhead.json"))
            .current_dir(root),
    )
}
