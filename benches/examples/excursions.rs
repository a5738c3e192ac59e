//! The height and airspeed excursions of a campaign's flights, which its
//! runs.parquet does not score: encounters 0..N of a campaign file flown
//! for each arm named (default `quatvo` and `quatvo-vertical`) from the
//! start to arrival or the base's duration (not the campaign's early end),
//! on the true states at every plant step. For each arm it prints the
//! median, 95th percentile and largest climb and descent from the starting
//! height, m, how many flights went more than 100 m below it, and the 95th
//! percentile and largest airspeed, m/s (docs/safety.md, "A vertical
//! resolution").
//!
//! ```sh
//! cargo run --release -p quatvo-benches --example excursions -- scenarios/campaigns/example.toml 1000 quatvo quatvo-vertical
//! ```
//!
//! Only arms whose flight the encounter's scenario states in full are
//! accepted: not `orca`, `orca-plain`, `tcas-like` or a Python arm, whose
//! velocities come from a source the campaign runner supplies.

use quatvo_campaign::{Arm, Campaign};
use quatvo_sim::{Observer, SimError, Simulation, StepView};
use std::path::Path;
use std::process::ExitCode;

/// One flight's extremes.
#[derive(Default)]
struct Extremes {
    start_z_m: Option<f64>,
    climb_m: f64,
    descent_m: f64,
    airspeed_m_s: f64,
}

impl Observer for Extremes {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav != 0 {
            return Ok(());
        }
        let z0 = *self.start_z_m.get_or_insert(v.state.p_n.z);
        let up = z0 - v.state.p_n.z;
        self.climb_m = self.climb_m.max(up);
        self.descent_m = self.descent_m.max(-up);
        let air = quatvo_dynamics::air_velocity_b(v.state, v.wind_n).length();
        self.airspeed_m_s = self.airspeed_m_s.max(air);
        Ok(())
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("excursions: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &[String]) -> Result<(), String> {
    let [file, n, arms @ ..] = args else {
        return Err("usage: excursions CAMPAIGN N [ARM ...]".into());
    };
    let c = Campaign::from_path(Path::new(file)).map_err(|e| e.to_string())?;
    let n: u64 = n
        .parse()
        .ok()
        .filter(|n| (1..=100_000).contains(n))
        .ok_or(format!("N: `{n}` is not a count from 1 to 100000"))?;
    let default = ["quatvo".to_owned(), "quatvo-vertical".to_owned()];
    for name in if arms.is_empty() { &default[..] } else { arms } {
        let arm = Arm::parse(name)?;
        if matches!(
            arm,
            Arm::Orca | Arm::OrcaPlain | Arm::TcasLike | Arm::External
        ) {
            return Err(format!(
                "`{name}`: its velocities come from the campaign runner"
            ));
        }
        let flights = (0..n)
            .map(|id| fly(&c, id, arm))
            .collect::<Result<Vec<_>, _>>()?;
        report(name, flights);
    }
    Ok(())
}

fn fly(c: &Campaign, id: u64, arm: Arm) -> Result<Extremes, String> {
    let (_, cfg) = quatvo_campaign::encounter_config(c, id, arm).map_err(|e| e.to_string())?;
    let mut x = Extremes::default();
    let mut sim = Simulation::new(&cfg).map_err(|e| e.to_string())?;
    while !sim.step(&mut [&mut x]).map_err(|e| e.to_string())? {}
    Ok(x)
}

fn report(name: &str, flights: Vec<Extremes>) {
    let sorted = |f: fn(&Extremes) -> f64| {
        let mut v: Vec<f64> = flights.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let q = |v: &[f64], p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    let (up, down, air) = (
        sorted(|x| x.climb_m),
        sorted(|x| x.descent_m),
        sorted(|x| x.airspeed_m_s),
    );
    let deep = down.iter().filter(|d| **d > 100.0).count();
    println!(
        "{name}: {} flights; climb p50 {:.1} p95 {:.1} max {:.1} m; descent p50 {:.1} p95 {:.1} max {:.1} m; \
         {deep} more than 100 m below the start; airspeed p95 {:.1} max {:.1} m/s",
        flights.len(),
        q(&up, 0.5),
        q(&up, 0.95),
        q(&up, 1.0),
        q(&down, 0.5),
        q(&down, 0.95),
        q(&down, 1.0),
        q(&air, 0.95),
        q(&air, 1.0),
    );
}
