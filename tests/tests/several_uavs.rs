//! Several UAVs in one scenario (`[[uavs]]`): the shipped examples, the
//! symmetry of two identical UAVs head-on, and the errors of the schema.
//! Expected outcomes are definitions (arrival, separation ≥ r_ps) and laws
//! (a mirror-symmetric encounter stays mirror-symmetric).

use crate::common::{load_raw, scenario_path};
use quatvo_io::LoadScenario as _;
use quatvo_io::ScenarioFile;

use glam::DVec3;
use quatvo_io::scenario::ResponsibilityKey;
use quatvo_sim::observe::Recorder;
use quatvo_sim::{SimConfig, SimError, Simulation, run};

fn build(raw: &ScenarioFile) -> Result<SimConfig, SimError> {
    SimConfig::from_file(raw, "<test>", None)
}

/// Every UAV arrives and no pair comes within r_ps (the definition of
/// success), and none has an NMAC; the avoidance mode switches on and off
/// once per UAV, except in the eight-UAV swap (regression: measured
/// 2026-12-19 with the NMAC cylinder protected, the default: 2 for every UAV
/// of every example but the eight, whose UAVs switch 3 to 6 times; with the
/// sphere alone they switched twice).
#[test]
fn regress_several_uav_examples_arrive_without_conflict_or_nmac() {
    for (name, max_switches) in [
        ("examples/two-uavs-head-on.toml", 2),
        ("examples/four-uavs-crossing.toml", 2),
        ("examples/eight-uavs-antipodal.toml", 6),
        ("examples/overtaking.toml", 2),
        ("examples/obstacle-field.toml", 2),
    ] {
        let config = SimConfig::from_path(&scenario_path(name)).unwrap();
        let s = run(&config).unwrap().summary;
        assert!(s.all_arrived, "{name}: {:?}", s.uavs);
        assert!(!s.conflict, "{name}: {:?}", s.min_separation_m);
        assert!(!s.nmac, "{name}");
        let r_ps = s.protected_radius_m;
        assert!(s.min_separation_m.unwrap() >= r_ps, "{name}");
        assert_eq!(s.uavs.len(), config.uavs().len());
        for u in &s.uavs {
            assert!(u.arrival_time_s.is_some() && !u.conflict, "{name}: {u:?}");
            assert!(u.mode_switches <= max_switches, "{name}: {u:?}");
            // The pair minimum is the smallest of the UAVs' own minima.
            assert!(u.min_separation_m.unwrap() >= s.min_separation_m.unwrap());
        }
    }
}

/// Two identical UAVs head-on: the problem is symmetric under a half turn
/// about the vertical through the midpoint, (x, y, z) → (3000 − x, −y, z),
/// so the two tracks must map onto each other (the law), and the UAVs turn
/// to opposite sides of the world (each to its own right).
#[test]
fn half_turn_symmetry_two_identical_uavs_head_on_turn_to_opposite_sides() {
    for resp in [ResponsibilityKey::Reciprocal, ResponsibilityKey::Full] {
        let mut raw = load_raw("examples/two-uavs-head-on.toml");
        raw.avoidance.responsibility = resp;
        let config = build(&raw).unwrap();
        let (mut a, mut b) = (Recorder::new(&config, 0), Recorder::new(&config, 1));
        Simulation::new(&config)
            .unwrap()
            .run_until(f64::INFINITY, &mut [&mut a, &mut b])
            .unwrap();
        let mirror = |p: DVec3| DVec3::new(3000.0 - p.x, -p.y, p.z);
        let mut worst: f64 = 0.0;
        for (x, y) in a.records.iter().zip(&b.records) {
            assert_eq!(x.t_s, y.t_s);
            worst = worst.max((mirror(x.p_n) - y.p_n).length());
        }
        assert!(worst < 1e-3, "{resp:?}: asymmetry {worst} m");
        let y_max = a.records.iter().map(|r| r.p_n.y).fold(f64::MIN, f64::max);
        let y_min = b.records.iter().map(|r| r.p_n.y).fold(f64::MAX, f64::min);
        assert!(y_max > 50.0 && y_min < -50.0, "{resp:?}: {y_max} {y_min}");
    }
}

/// Full responsibility: each UAV avoids all of the way, so the pair passes
/// wider than when each takes half (both above r_ps).
#[test]
fn full_responsibility_passes_wider_than_reciprocal() {
    let sep = |resp| {
        let mut raw = load_raw("examples/two-uavs-head-on.toml");
        raw.avoidance.responsibility = resp;
        run(&build(&raw).unwrap())
            .unwrap()
            .summary
            .min_separation_m
            .unwrap()
    };
    let (full, half) = (
        sep(ResponsibilityKey::Full),
        sep(ResponsibilityKey::Reciprocal),
    );
    eprintln!("full {full:.1} m, reciprocal {half:.1} m");
    assert!(
        full > half && half >= 100.0,
        "full {full}, reciprocal {half}"
    );
}

fn second_uav_error(edit: impl Fn(&mut ScenarioFile)) -> String {
    let mut raw = load_raw("examples/two-uavs-head-on.toml");
    edit(&mut raw);
    build(&raw).unwrap_err().to_string()
}

#[test]
fn a_further_uavs_bad_key_is_named_under_uavs() {
    let e = second_uav_error(|r| r.uavs[0].goal.speed_m_s = -1.0);
    assert!(e.contains("`uavs[0].goal.speed_m_s`"), "{e}");
    let e = second_uav_error(|r| r.uavs[0].aircraft.position_n_m[1] = f64::NAN);
    assert!(e.contains("`uavs[0].aircraft.position_n_m`"), "{e}");
    let e = second_uav_error(|r| r.uavs[0].goal.arrival_radius_m = 0.0);
    assert!(e.contains("`uavs[0].goal.arrival_radius_m`"), "{e}");
    let e = second_uav_error(|r| r.uavs[0].aircraft.model = "no-such-plane".into());
    assert!(e.contains("`uavs[0].aircraft.model`"), "{e}");
    let e = second_uav_error(|r| r.uavs[0].name = "uav1".into());
    assert!(e.contains("`uavs[0].name`") && e.contains("already"), "{e}");
    let e = second_uav_error(|r| r.uavs[0].name = "../x".into());
    assert!(e.contains("`uavs[0].name`"), "{e}");
}

/// One UAV: `uavs` holds it alone, under the first UAV's name, with the
/// top-level figures; `all_arrived` is its arrival.
#[test]
fn a_single_uav_summary_lists_itself() {
    let config = SimConfig::from_path(&scenario_path("examples/head-on.toml")).unwrap();
    let s = run(&config).unwrap().summary;
    assert_eq!(s.uavs.len(), 1);
    let u = &s.uavs[0];
    assert_eq!(u.name, quatvo_sim::FIRST_UAV_NAME);
    assert_eq!(u.arrival_time_s, s.arrival_time_s);
    assert_eq!(u.min_separation_m, s.min_separation_m);
    assert_eq!(s.all_arrived, s.arrival_time_s.is_some());
}

/// More intruders than one decision takes (64: obstacles plus the other
/// UAVs) is rejected at load, naming the key, rather than flown with a
/// decision that fails at every step.
#[test]
fn more_than_64_intruders_per_uav_is_rejected_at_load() {
    let mut raw = load_raw("examples/two-uavs-head-on.toml");
    let o = quatvo_io::scenario::ObstacleSection::constant([1500.0, 800.0, -100.0], [0.0; 3]);
    raw.obstacles = vec![o.clone(); 64];
    let e = build(&raw).unwrap_err().to_string();
    assert!(e.contains("`obstacles`") && e.contains("64"), "{e}");
    raw.obstacles.truncate(63);
    assert!(build(&raw).is_ok(), "63 obstacles and one other UAV fit");
}

/// `decision = "mvp"` flies the Modified Voltage Potential (its law held
/// to BlueSky by python/tests/test_mvp_bluesky.py) through the whole stack
/// for every UAV: on the several-UAV examples no pair comes within r_ps or
/// has an NMAC, and every UAV arrives (regression, measured 2026-12-19:
/// the eight-UAV swap at 56.6 s for all, where the VO's two go round and
/// arrive at 155.5 s).
#[test]
fn regress_mvp_flies_the_several_uav_examples_without_conflict() {
    for name in [
        "examples/two-uavs-head-on.toml",
        "examples/four-uavs-crossing.toml",
        "examples/eight-uavs-antipodal.toml",
        "examples/overtaking.toml",
    ] {
        let mut raw = crate::common::load_raw(name);
        raw.avoidance.decision = quatvo_io::scenario::DecisionKey::Mvp;
        let s = run(&build(&raw).unwrap()).unwrap().summary;
        assert!(s.all_arrived, "{name}: {:?}", s.uavs);
        assert!(!s.conflict && !s.nmac, "{name}: {:?}", s.min_separation_m);
        assert!(
            s.uavs.iter().all(|u| u.mode_switches >= 2),
            "{name}: it avoided"
        );
    }
}
