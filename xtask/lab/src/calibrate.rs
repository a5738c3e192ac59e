//! `cargo xtask calibrate`: finds the parasitic drag coefficient C_D0 of
//! `paper-uav-uncalibrated` for which Simulation 1 arrives at the paper's
//! 41.35 s, by bisection (the flight time falls as C_D0 falls). This is the
//! one figure the aircraft is calibrated on (docs/reproduction.md); it
//! prints the value, and `scenarios/aircraft/paper-uav.toml` records it.
//!
//! `cargo xtask calibrate --sweep` flies every paper scenario with C_D0 from
//! 0.02 to 0.08 and lists the claims each value reproduces, so the choice
//! is shown rather than asserted; it rewrites the sweep table of
//! docs/reproduction.md (between its `sweep:begin` and `sweep:end` marks).

use crate::aircraft::{UNCALIBRATED_CD0, with_uncalibrated};
use quatvo_io::LoadScenario as _;
use quatvo_sim::{SimConfig, run};
use std::path::Path;

/// The paper's Simulation 1 flight time, s (§6).
pub const PAPER_SIM1_FLIGHT_TIME_S: f64 = 41.35;

/// Simulation 1's arrival time with C_D0 = `cd0`.
pub fn sim1_arrival(root: &Path, cd0: f64) -> Result<Option<f64>, String> {
    let s =
        SimConfig::from_path(&root.join("scenarios/paper/sim1.toml")).map_err(|e| e.to_string())?;
    Ok(run(&with_uncalibrated(&s, cd0)?)
        .map_err(|e| e.to_string())?
        .summary
        .arrival_time_s)
}

pub fn calibrate(root: &Path) -> Result<(), String> {
    let (mut lo, mut hi) = (0.0_f64, UNCALIBRATED_CD0);
    let at = |c| {
        sim1_arrival(root, c).and_then(|t| t.ok_or_else(|| format!("no arrival at C_D0 = {c}")))
    };
    println!(
        "C_D0 = {lo:.5}: {:.3} s; C_D0 = {hi:.5}: {:.3} s",
        at(lo)?,
        at(hi)?
    );
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if at(mid)? > PAPER_SIM1_FLIGHT_TIME_S {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let c = 0.5 * (lo + hi);
    println!(
        "calibrated C_D0 = {c:.5} (Simulation 1 arrives at {:.3} s; paper {PAPER_SIM1_FLIGHT_TIME_S} s)",
        at(c)?
    );
    Ok(())
}

/// The sweep's C_D0 values: 0.02 to 0.08 in steps of 0.005, plus the
/// calibrated value and the set's own.
fn sweep_values() -> Vec<f64> {
    let mut v: Vec<f64> = (0..=12).map(|i| 0.02 + 0.005 * f64::from(i)).collect();
    v.extend([CALIBRATED_CD0, UNCALIBRATED_CD0]);
    v.sort_by(f64::total_cmp);
    v
}

/// The C_D0 of `scenarios/aircraft/paper-uav.toml`.
pub const CALIBRATED_CD0: f64 = 0.03608;

/// `cargo xtask calibrate --sweep`.
pub fn sweep(root: &Path) -> Result<(), String> {
    use crate::claims::{Verdict, evaluate};
    use std::fmt::Write as _;
    let mut table = String::from(
        "| C_D0 | Sim. 1 flight time | claims reproduced | not reproduced |\n|---|---|---|---|\n",
    );
    for cd0 in sweep_values() {
        let runs = crate::reproduce::fly_all(root, &["paper"], &|c| with_uncalibrated(&c, cd0))?;
        let claims = evaluate(&runs)?;
        let (ok, n) = crate::reproduce::tally(&claims);
        let failed: Vec<String> = claims
            .iter()
            .filter(|c| c.verdict != Verdict::Reproduced)
            .map(|c| format!("`{}`", c.id))
            .collect();
        let t = runs.get("paper-sim1")?.result.summary.arrival_time_s;
        let mark = if cd0 == CALIBRATED_CD0 {
            " (calibrated)"
        } else if cd0 == UNCALIBRATED_CD0 {
            " (the set's)"
        } else {
            ""
        };
        let _ = writeln!(
            table,
            "| {cd0:.5}{mark} | {} | {ok} of {n} | {} |",
            crate::claims::fmt_opt(t, "s"),
            failed.join(", ")
        );
        println!("C_D0 = {cd0:.5}: {ok} of {n} claims reproduced");
    }
    let path = root.join("docs/reproduction.md");
    crate::reproduce::write_between_marks(&path, "sweep", &table)?;
    println!("wrote the sweep table into {}", path.display());
    Ok(())
}
