//! `cargo xtask`: project automation.
//!
//! `cargo xtask reproduce` is the project's main job. Until the closed loop
//! lands (issues 4 and 5) it runs what exists: it loads the paper's
//! aircraft, trims it across the speed range of §6 and flies each trim open
//! loop for 20 s, printing how well each holds.

use quatvo_dynamics::{AircraftModel, AircraftParams, Plant, trim};
use quatvo_math::DVec3;
use std::process::ExitCode;

fn usage() -> ExitCode {
    eprintln!("usage: cargo xtask reproduce");
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("reproduce") => reproduce(),
        _ => usage(),
    }
}

fn reproduce() -> ExitCode {
    let params = match AircraftParams::builtin("paper-uav") {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let model = AircraftModel::new(params);
    println!(
        "paper-uav: m = {} kg (Table 1); Aerosonde coefficients scaled (docs/ARCHITECTURE.md)",
        model.mass_kg()
    );
    println!(
        "| V (m/s) | gamma (deg) | alpha (deg) | elevator (deg) | thrust (N) | 20 s speed drift (m/s) | 20 s height drift (m) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (v, gamma_deg) in [
        (25.0, 0.0),
        (30.0, 0.0),
        (40.0, 0.0),
        (50.0, 0.0),
        (40.0, 5.0),
        (40.0, -5.0),
    ] {
        let gamma = f64::to_radians(gamma_deg);
        match trim(&model, v, gamma) {
            Ok(t) => {
                let mut plant = Plant::new(model.clone(), t.state(DVec3::ZERO, 0.0));
                let (mut dv, mut dh) = (0.0_f64, 0.0_f64);
                let mut ok = true;
                for k in 1..=20_000 {
                    if plant.step(t.controls, 1e-3).is_err() {
                        ok = false;
                        break;
                    }
                    let expected_h = v * gamma.sin() * (k as f64) * 1e-3;
                    dv = dv.max((plant.state.v_b.length() - v).abs());
                    dh = dh.max((-plant.state.p_n.z - expected_h).abs());
                }
                if ok {
                    println!(
                        "| {v:.0} | {gamma_deg:.0} | {:.3} | {:.3} | {:.2} | {dv:.2e} | {dh:.2e} |",
                        t.alpha_rad.to_degrees(),
                        t.controls.surfaces_rad.y.to_degrees(),
                        t.controls.thrust_n
                    );
                } else {
                    println!("| {v:.0} | {gamma_deg:.0} | flight became non-finite | | | | |");
                }
            }
            Err(e) => println!("| {v:.0} | {gamma_deg:.0} | {e} | | | | |"),
        }
    }
    println!("\nThe closed loop and the paper's claims arrive with issues 4 and 5.");
    ExitCode::SUCCESS
}
