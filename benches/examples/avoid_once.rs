//! `avoid` for the `avoidance` bench's encounter, `N` times, for an
//! instruction counter: against its intruder's sphere (`sphere`), the NMAC
//! cylinder 10 s out (`nmac`), the same with a floor 60 m below the UAV
//! within 25 s (`nmac_floor`, D58) or DO-365 well clear 40 s out
//! (`well_clear`). `valgrind --tool=callgrind` counts the instructions of
//! each exactly, whatever else the machine is doing, so a change to the
//! search can be weighed before criterion's noisier medians
//! (docs/performance.md). It prints the decision, so that a change that
//! moves the answer shows.
//!
//! ```sh
//! cargo build --release -p quatvo-benches --example avoid_once
//! valgrind --tool=callgrind target/release/examples/avoid_once well_clear 1000
//! ```

use glam::DVec3;
use quatvo_geometry::{AvoidConfig, Floor, Intruder, Ownship, ProtectedCylinder, avoid};
use std::hint::black_box;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let (mode, n) = (args.next(), args.next().map(|s| s.parse::<u32>()));
    // The bench's encounter: the UAV towards [2000, 1000, 1000] at 40 m/s,
    // the intruder crossing westward at 40 m/s, 20 m below the CPA.
    let p_uav = DVec3::new(600.0, 300.0, 200.0);
    let v_uav = DVec3::new(2.0, 1.0, 1.0).normalize() * 40.0;
    let v_obs = DVec3::new(0.0, -40.0, 0.0);
    let (volume, t_s) = match mode.as_deref() {
        Some("sphere") => (None, 10.0),
        Some("nmac" | "nmac_floor") => (Some(ProtectedCylinder::new(152.4, 30.48)), 10.0),
        Some("well_clear") => (
            Some(ProtectedCylinder {
                radius_m: 1219.2,
                half_height_m: 137.16,
                tau_mod_s: 35.0,
            }),
            40.0,
        ),
        _ => {
            eprintln!("usage: avoid_once sphere|nmac|nmac_floor|well_clear N");
            return ExitCode::FAILURE;
        }
    };
    let Some(Ok(n)) = n else {
        eprintln!("avoid_once: N must be a count");
        return ExitCode::FAILURE;
    };
    let p_obs = p_uav + (v_uav - v_obs) * t_s + DVec3::new(0.0, 0.0, 20.0);
    let intruder = Intruder {
        volume,
        ..Intruder::sphere(p_obs, v_obs, 100.0)
    };
    let Ok(own) = Ownship::new(p_uav, v_uav) else {
        return ExitCode::FAILURE;
    };
    let list = [intruder];
    let cfg = AvoidConfig {
        floor: (mode.as_deref() == Some("nmac_floor")).then_some(Floor {
            z_n_m: p_uav.z + 60.0,
            horizon_s: 25.0,
        }),
        ..AvoidConfig::default()
    };
    let mut last = None;
    for _ in 0..n {
        last = Some(avoid(black_box(&own), black_box(&list), &cfg));
    }
    match last {
        Some(Ok(a)) => {
            println!(
                "delta {:.6} deg, alpha {:.6} deg, {:?}",
                a.delta_rad.to_degrees(),
                a.alpha_rad.to_degrees(),
                a.outcome
            );
            ExitCode::SUCCESS
        }
        Some(Err(e)) => {
            eprintln!("avoid_once: {e}");
            ExitCode::FAILURE
        }
        None => ExitCode::SUCCESS,
    }
}
