//! runs.parquet's excursion columns (`max_climb_above_start_m`,
//! `max_descent_below_start_m`, `max_airspeed_m_s`), taken by the
//! campaign's watch at every plant step, against the simulator's own
//! recorder (`Recorder`, one sample per record interval) on
//! the same encounters flown alone: the recorder's extremes up to the
//! row's end time never exceed the columns, and fall short of them by at
//! most what the recorded vertical speed (or acceleration) covers in one
//! record interval. The vertical arm's flights descend far enough that a
//! zero column would fail.

use crate::common::scenario_path;
use quatvo_campaign::{Arm, Campaign, encounter_config, fly_range};
use quatvo_sim::Simulation;
use quatvo_sim::observe::Recorder;
use quatvo_sim::record::Record;

/// The recorder's samples of encounter `id` flown with `arm`, up to `end_s`.
fn recorded(c: &Campaign, id: u64, arm: Arm, end_s: f64) -> (Vec<Record>, f64) {
    let (_, cfg) = encounter_config(c, id, arm).unwrap();
    let mut rec = Recorder::new(&cfg, 0);
    let mut sim = Simulation::new(&cfg).unwrap();
    while !sim.step(&mut [&mut rec]).unwrap() {}
    let dt = cfg.time().spec.record_interval_s;
    rec.records.retain(|s| s.t_s <= end_s + 1e-9);
    (rec.records, dt)
}

/// Whether `column` is at least `sampled` and within `slack` of it.
fn bounds(column: f64, sampled: f64, slack: f64) -> bool {
    sampled <= column + 1e-9 && column <= sampled + slack + 1e-9
}

#[test]
fn the_excursion_columns_bound_the_recorders_samples_within_one_record_interval() {
    let mut c = Campaign::from_path(&scenario_path("campaigns/example.toml")).unwrap();
    c.arms = vec![Arm::None, Arm::Quatvo, Arm::QuatvoVertical];
    c.file.arms = vec!["none".into(), "quatvo".into(), "quatvo-vertical".into()];
    let rows = fly_range(&c, 0..6, &|| {}).unwrap();
    let mut deepest = 0.0f64;
    for r in &rows {
        let arm = Arm::parse(&r.arm).unwrap();
        let (s, dt) = recorded(&c, r.draw.index, arm, r.outcome.end_time_s);
        let z0 = s[0].p_n.z;
        let fold = |f: &dyn Fn(&Record) -> f64| s.iter().map(f).fold(0.0, f64::max);
        let (down, up) = (fold(&|x| x.p_n.z - z0), fold(&|x| z0 - x.p_n.z));
        let vz = fold(&|x| x.v_n.z.abs());
        let speed = fold(&|x| x.speed_m_s);
        let accel = s
            .windows(2)
            .map(|w| (w[1].speed_m_s - w[0].speed_m_s).abs() / (w[1].t_s - w[0].t_s))
            .fold(0.0, f64::max);
        let e = r.outcome.excursion;
        let at = format!(
            "{} {}: {e:?} against {down} {up} {speed}",
            r.arm, r.draw.index
        );
        assert!(bounds(e.max_descent_m, down, vz * dt), "{at}");
        assert!(bounds(e.max_climb_m, up, vz * dt), "{at}");
        assert!(bounds(e.max_airspeed_m_s, speed, 2.0 * accel * dt), "{at}");
        deepest = deepest.max(e.max_descent_m);
    }
    assert!(deepest > 50.0, "no flight descended: {deepest} m");
}
