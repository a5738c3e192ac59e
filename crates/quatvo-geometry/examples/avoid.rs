//! "Give me the avoidance velocity": the raw geometry API, with no aircraft
//! and no simulation. A UAV flies north at 40 m/s; one intruder comes at it
//! head-on, a second crosses from the east. Run with
//! `cargo run -p quatvo-geometry --example avoid`.

use glam::DVec3;
use quatvo_geometry::{AvoidConfig, Intruder, Ownship, avoid};

fn main() -> Result<(), quatvo_geometry::GeometryError> {
    let own = Ownship::new(DVec3::new(0.0, 0.0, -100.0), DVec3::new(40.0, 0.0, 0.0))?;
    let intruders = [
        Intruder {
            p_n: DVec3::new(1200.0, 0.0, -100.0),
            v_n: DVec3::new(-40.0, 0.0, 0.0),
            protected_radius_m: 100.0,
            volume: None,
        },
        Intruder {
            p_n: DVec3::new(600.0, 600.0, -100.0),
            v_n: DVec3::new(0.0, -40.0, 0.0),
            protected_radius_m: 100.0,
            volume: None,
        },
    ];
    let a = avoid(&own, &intruders, &AvoidConfig::default())?;
    println!(
        "v_avo = [{:.2}, {:.2}, {:.2}] m/s: turn {:.2} deg in the {:.0} deg plane ({:?})",
        a.velocity_n.x,
        a.velocity_n.y,
        a.velocity_n.z,
        a.alpha_rad.to_degrees(),
        a.delta_rad.to_degrees(),
        a.outcome
    );
    Ok(())
}
