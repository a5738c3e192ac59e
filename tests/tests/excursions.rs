//! runs.parquet's excursion columns (`max_climb_above_start_m`,
//! `max_descent_below_start_m`, `max_airspeed_m_s`), taken by the
//! campaign's watch at every plant step, against the simulator's own
//! recorder (`Recorder`, one sample per record interval) on
//! the same encounters flown alone: the recorder's extremes up to the
//! row's end time never exceed the columns, and fall short of them by at
//! most what the recorded vertical speed (or acceleration) covers in one
//! record interval. The vertical arm's flights descend far enough that a
//! zero column would fail. With `[terrain]` in the base, `min_height_m`
//! and `ground_collision` are checked the same way against the ground
//! (the recorder's heights above it), on flights that reach it.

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
        // The base models no ground: nothing scores one.
        assert_eq!((e.min_height_m, e.ground_collision()), (None, None), "{at}");
    }
    assert!(deepest > 50.0, "no flight descended: {deepest} m");
}

/// Set (c)'s campaign file on its base with a flat ground at the NED
/// origin's altitude (the ownship starts 100 m above it) and the
/// decision's floor horizon `horizon_s` (0: the floor's climb alone), in
/// `dir`.
fn manoeuvring_over_ground(dir: &std::path::Path, horizon_s: f64) -> Campaign {
    let base = std::fs::read_to_string(scenario_path("campaigns/base-head-on.toml")).unwrap();
    let file = std::fs::read_to_string(scenario_path("campaigns/manoeuvring.toml")).unwrap();
    let grounded =
        format!("{base}\n[terrain]\nground_altitude_m = 0.0\nfloor_horizon_s = {horizon_s:?}\n");
    std::fs::write(dir.join("base-head-on.toml"), grounded).unwrap();
    std::fs::write(dir.join("manoeuvring.toml"), file).unwrap();
    let mut c = Campaign::from_path(&dir.join("manoeuvring.toml")).unwrap();
    c.arms = vec![Arm::None, Arm::Quatvo, Arm::QuatvoVerticalBounded];
    c.file.arms = vec![
        "none".into(),
        "quatvo".into(),
        "quatvo-vertical-bounded".into(),
    ];
    c
}

/// Encounters 64 and 74 of set (c), flown over a ground 100 m below the
/// start with the floor's climb alone: the four planes and the bounded
/// vertical plane dive 102–125 m there, so both a collision and a clear
/// flight are checked.
#[test]
fn the_ground_columns_bound_the_recorders_heights_above_the_ground_within_one_record_interval() {
    let dir = tempfile::tempdir().unwrap();
    let c = manoeuvring_over_ground(dir.path(), 0.0);
    let mut rows = fly_range(&c, 64..65, &|| {}).unwrap();
    rows.extend(fly_range(&c, 74..75, &|| {}).unwrap());
    let (mut hit, mut missed) = (0, 0);
    for r in &rows {
        let arm = Arm::parse(&r.arm).unwrap();
        let (s, dt) = recorded(&c, r.draw.index, arm, r.outcome.end_time_s);
        // The ground is the plane z = 0: the height above it is −z.
        let lowest = s.iter().map(|x| -x.p_n.z).fold(f64::INFINITY, f64::min);
        let vz = s.iter().map(|x| x.v_n.z.abs()).fold(0.0, f64::max);
        let e = r.outcome.excursion;
        let h = e.min_height_m.expect("a base with terrain has a height");
        let at = format!("{} {}: {h} against {lowest}", r.arm, r.draw.index);
        assert!(h <= lowest + 1e-9 && lowest <= h + vz * dt + 1e-9, "{at}");
        assert_eq!(e.ground_collision(), Some(h <= 0.0), "{at}");
        if lowest < 0.0 {
            hit += 1;
        } else if h > 0.0 {
            missed += 1;
        }
    }
    assert!(hit >= 2 && missed >= 2, "{hit} collisions, {missed} clear");
}

/// The same encounters and 46 with the floor in the decision (D58, its
/// default horizon of 25 s): no flight goes below the floor by the
/// recorder's heights, where with the floor's climb alone the four
/// planes and the bounded vertical plane reach the ground. In 46 the four
/// planes find no free velocity and take the least bad, which dived to
/// 5.7 m while the sweep ranked the floor as one more conflict, not as
/// hard (D58).
#[test]
fn the_floor_in_the_decision_keeps_the_dives_of_set_c_off_the_ground_by_the_recorders_heights() {
    let dir = tempfile::tempdir().unwrap();
    let lowest = |horizon_s: f64| {
        let c = manoeuvring_over_ground(dir.path(), horizon_s);
        let mut lows = Vec::new();
        for id in [46, 64, 74] {
            for arm in [Arm::Quatvo, Arm::QuatvoVerticalBounded] {
                let (s, _) = recorded(&c, id, arm, f64::INFINITY);
                lows.push(s.iter().map(|x| -x.p_n.z).fold(f64::INFINITY, f64::min));
            }
        }
        lows
    };
    let (alone, kept) = (lowest(0.0), lowest(25.0));
    eprintln!("lowest heights (m): climb alone {alone:?}, in the decision {kept:?}");
    assert!(alone.iter().filter(|h| **h < 0.0).count() >= 2, "{alone:?}");
    // Above the floor itself (30 m, `floor_height_m`'s default), not only
    // the ground: 46 went to 5.7 m before the least bad and the hold kept it.
    assert!(kept.iter().all(|h| *h > 30.0), "{kept:?}");
}
