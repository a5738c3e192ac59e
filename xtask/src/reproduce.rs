//! `cargo xtask reproduce`: flies every scenario of `scenarios/paper/` and
//! `scenarios/examples/` and prints what each measured, then the trim table
//! of the paper's aircraft. (The claim-by-claim comparison with the paper
//! arrives with the reproduction issue.)

use quatvo_dynamics::{AircraftModel, AircraftParams, Plant, trim};
use quatvo_math::DVec3;
use quatvo_sim::{Scenario, output, run};
use std::path::Path;

pub fn reproduce(root: &Path, _check: bool) -> Result<(), String> {
    let out = root.join("target/reproduce");
    println!(
        "| scenario | outcome | arrival (s) | min sep. (m) at (s) | avoidance (s) | peak thrust (N) | peak defl. (deg) | saturated (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for sub in ["paper", "examples"] {
        let mut files: Vec<_> = std::fs::read_dir(root.join("scenarios").join(sub))
            .map_err(|e| e.to_string())?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        for f in files {
            let s = Scenario::from_path(&f).map_err(|e| e.to_string())?;
            let r = run(&s).map_err(|e| format!("{}: {e}", f.display()))?;
            output::write_run(&out.join(&s.raw.name), &r, s.obstacles.len())
                .map_err(|e| e.to_string())?;
            let m = &r.summary;
            let iv: Vec<String> = m
                .avoidance_intervals_s
                .iter()
                .map(|[a, b]| format!("{a:.1}–{b:.1}"))
                .collect();
            println!(
                "| {} | {:?} | {} | {} | {} | {:.1} | {:.2} | {:.2} |",
                m.scenario,
                m.outcome,
                m.arrival_time_s.map_or("—".into(), |t| format!("{t:.2}")),
                match (m.min_separation_m, m.min_separation_time_s) {
                    (Some(d), Some(t)) => format!("{d:.1} at {t:.2}"),
                    _ => "—".into(),
                },
                if iv.is_empty() {
                    "—".into()
                } else {
                    iv.join(", ")
                },
                m.max_thrust_n,
                m.max_abs_deflection_deg,
                m.saturated_time_s
            );
        }
    }
    println!();
    trim_table()?;
    println!("\nOutputs: {}", out.display());
    Ok(())
}

fn trim_table() -> Result<(), String> {
    let model =
        AircraftModel::new(AircraftParams::builtin("paper-uav").map_err(|e| e.to_string())?);
    println!("paper-uav trim (m = {} kg):", model.mass_kg());
    println!(
        "| V (m/s) | gamma (deg) | alpha (deg) | elevator (deg) | thrust (N) | 20 s speed drift (m/s) |"
    );
    println!("|---|---|---|---|---|---|");
    for (v, gamma_deg) in [
        (25.0, 0.0),
        (30.0, 0.0),
        (40.0, 0.0),
        (50.0, 0.0),
        (40.0, 5.0),
        (40.0, -5.0),
    ] {
        match trim(&model, v, f64::to_radians(gamma_deg)) {
            Ok(t) => {
                let mut plant = Plant::new(model.clone(), t.state(DVec3::ZERO, 0.0));
                let mut dv = 0.0_f64;
                for _ in 0..20_000 {
                    plant.step(t.controls, 1e-3).map_err(|e| e.to_string())?;
                    dv = dv.max((plant.state.v_b.length() - v).abs());
                }
                println!(
                    "| {v:.0} | {gamma_deg:.0} | {:.3} | {:.3} | {:.2} | {dv:.1e} |",
                    t.alpha_rad.to_degrees(),
                    t.controls.surfaces_rad.y.to_degrees(),
                    t.controls.thrust_n
                );
            }
            Err(e) => println!("| {v:.0} | {gamma_deg:.0} | {e} | | | |"),
        }
    }
    Ok(())
}
