//! The metrics' and recorder's shortcuts against brute force, on the
//! example scenarios: the largest bank and sideslip (inverse functions
//! skipped where a bound shows they cannot raise the maximum), pairs taken
//! once per step, and a bounded recorder's thinning.

use quatvo_io::LoadScenario as _;
use quatvo_sim::observe::Recorder;
use quatvo_sim::{Metrics, Observer, SimConfig, Simulation, StepView, UavMetrics};

/// The brute force: |φ| and |β| of every UAV at every control period
/// (and the last step), by `euler_zyx` and `aero_angles` each time.
struct EveryAngle {
    every: u64,
    max: Vec<(f64, f64)>,
}

impl Observer for EveryAngle {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), quatvo_sim::SimError> {
        if v.step.is_multiple_of(self.every) || v.last {
            let bank = quatvo_math::euler_zyx(v.state.q_nb).roll_rad.abs();
            let air = quatvo_dynamics::air_velocity_b(v.state, v.wind_n);
            let beta = quatvo_math::aero_angles(air).beta_rad.abs();
            let m = &mut self.max[v.uav];
            *m = (m.0.max(bank), m.1.max(beta));
        }
        Ok(())
    }
}

/// An example scenario cut to its first 20 s, after `edit`.
fn first_20_s(name: &str, edit: impl FnOnce(&mut quatvo_sim::SimConfigBuilder)) -> SimConfig {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/examples/");
    let path = std::path::Path::new(dir).join(name);
    let mut b = SimConfig::from_path(&path).unwrap().to_builder();
    b.time.duration_s = b.time.duration_s.min(20.0);
    edit(&mut b);
    b.build().unwrap()
}

/// The largest bank and sideslip of the summary, whose inverse
/// functions are skipped where a bound shows they cannot raise the
/// maximum, equal the brute force's bit for bit: eight UAVs turning
/// (20 s) and a head-on encounter in a crosswind (sideslip).
#[test]
fn max_bank_and_beta_equal_the_brute_force_bit_for_bit() {
    for name in ["eight-uavs-antipodal.toml", "head-on-crosswind.toml"] {
        let config = first_20_s(name, |_| {});
        let mut metrics = Metrics::new(&config);
        let mut brute = EveryAngle {
            every: config.time().steps_per_control,
            max: vec![(0.0, 0.0); config.uavs().len()],
        };
        Simulation::new(&config)
            .unwrap()
            .run_until(f64::INFINITY, &mut [&mut metrics, &mut brute])
            .unwrap();
        let lines = metrics.summary().uavs;
        for (line, (bank, beta)) in lines.iter().zip(&brute.max) {
            assert_eq!(line.max_bank_deg.to_bits(), bank.to_degrees().to_bits());
            assert_eq!(line.max_beta_deg.to_bits(), beta.to_degrees().to_bits());
            assert!(*bank > 0.05 && *beta > 1e-4, "{name}: {bank} {beta}");
        }
    }
}

/// The run's metrics take each UAV pair once per step; each UAV's own
/// metrics (the brute force) take every pair from its side. Their
/// summaries agree, every field bit for bit: eight UAVs (20 s), and two
/// UAVs started 60 m apart with r_ps of 100 and 40 m (one is in
/// conflict at once, the other not).
#[test]
fn pairs_taken_once_equal_each_uavs_own_separations() {
    for name in ["eight-uavs-antipodal.toml", "two-uavs-head-on.toml"] {
        let config = first_20_s(name, |b| {
            if b.uavs.len() == 2 {
                b.uavs[1].initial.p_n = b.uavs[0].initial.p_n + glam::DVec3::new(0.0, 60.0, 0.0);
                b.uavs[1].guidance.protected_radius_m = 40.0;
            }
        });
        let mut metrics = Metrics::new(&config);
        let mut own: Vec<UavMetrics> = (0..config.uavs().len())
            .map(|i| UavMetrics::new(&config, i))
            .collect();
        let mut observers: Vec<&mut dyn Observer> = vec![&mut metrics];
        observers.extend(own.iter_mut().map(|m| m as &mut dyn Observer));
        Simulation::new(&config)
            .unwrap()
            .run_until(f64::INFINITY, &mut observers)
            .unwrap();
        let run = metrics.uavs();
        for (a, b) in run.iter().zip(&own) {
            assert_eq!(format!("{:?}", a.summary()), format!("{:?}", b.summary()));
        }
        let conflicts: Vec<bool> = own
            .iter()
            .map(|m| m.separation().first_conflict_s().is_some())
            .collect();
        if name.starts_with("two") {
            assert_eq!(conflicts, [true, false], "{name}");
        }
    }
}

/// A bounded recorder keeps evenly spaced samples: the oracle is the
/// record interval times a power of two, and the last sample.
#[test]
fn a_bounded_recorder_thins_evenly_and_keeps_the_last_sample() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/examples/no-obstacle.toml"
    );
    let config = SimConfig::from_path(std::path::Path::new(path)).unwrap();
    let mut full = Recorder::new(&config, 0);
    let mut few = Recorder::bounded(&config, 0, 64);
    Simulation::new(&config)
        .unwrap()
        .run_until(f64::INFINITY, &mut [&mut full, &mut few])
        .unwrap();
    assert!(few.records.len() <= 64 && few.records.len() >= 16);
    let dt = few.records[1].t_s - few.records[0].t_s;
    let base = config.time().spec.record_interval_s;
    let ratio = dt / base;
    assert!(
        (ratio.log2() - ratio.log2().round()).abs() < 1e-9,
        "{ratio}"
    );
    let n = few.records.len();
    for w in few.records[..n - 1].windows(2) {
        assert!((w[1].t_s - w[0].t_s - dt).abs() < 1e-9);
    }
    assert_eq!(few.records.last(), full.records.last());
}
