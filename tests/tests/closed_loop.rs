//! Closed-loop integration tests: the whole stack flying the shipped
//! example scenarios and variations of them. Expected outcomes are the
//! definitions of success (arrival within Λ, separation ≥ r_ps, limits
//! respected), not recorded numbers.

use crate::common::{load_raw, scenario_path};
use quatvo_io::LoadScenario as _;
use quatvo_io::ScenarioFile;

use glam::{DQuat, DVec3};
use quatvo_io::scenario::{FrameKey, ModeLogicKey};
use quatvo_sim::{Outcome, SimConfig, run};

fn build(raw: ScenarioFile) -> SimConfig {
    SimConfig::from_file(&raw, "<test>", None).unwrap()
}

#[test]
fn arrives_without_obstacles_from_several_headings_including_goal_behind() {
    // Goal 1.5 km north-east and 50 m lower; start headings from north
    // through east, south (the goal behind the aircraft) and west.
    for heading_deg in [0.0_f64, 90.0, 180.0, 225.0, 270.0] {
        let mut raw = load_raw("examples/no-obstacle.toml");
        raw.goal.position_n_m = [1200.0, 900.0, -50.0];
        let q = DQuat::from_rotation_z(heading_deg.to_radians());
        raw.aircraft.attitude = [q.w, q.x, q.y, q.z];
        let r = run(&build(raw)).unwrap();
        assert_eq!(
            r.summary.outcome,
            Outcome::Arrived,
            "heading {heading_deg}: {:?}",
            r.summary
        );
        let last = r.records.last().unwrap();
        let goal = DVec3::new(1200.0, 900.0, -50.0);
        assert!((last.p_n - goal).length() <= 5.0);
        // Physical lower bound: no faster than the straight line at the
        // highest speed flown.
        let v_max = r.records.iter().map(|x| x.v_n.length()).fold(0.0, f64::max);
        let t = r.summary.arrival_time_s.unwrap();
        assert!(t >= goal.length() / v_max, "heading {heading_deg}: {t} s");
    }
}

/// The goal 1.5 km behind the start heading (the ablation's heading
/// reversal), flown with the paper's shortest-arc roll: as measured on
/// 2026-12-14, it misses on the first pass by 5.63 m (Λ = 5 m), flies a
/// 5.2 g loop (50 ms central differences) with 110° of roll and the rudder
/// clipped in 91 % of the records, then arrives at 56.68 s. Regression
/// figures, not a specification: the coordinated-turn issue changes them.
#[test]
fn regress_goal_behind_turn_back_as_measured() {
    let mut raw = load_raw("examples/no-obstacle.toml");
    raw.goal.position_n_m = [-1500.0, 100.0, -100.0];
    raw.guidance.destination_frame = FrameKey::ShortestArc;
    raw.guidance.bank_to_turn = false;
    let r = run(&build(raw)).unwrap();
    let f =
        quatvo_sim::analysis::turn_figures(&r.records, DVec3::new(-1500.0, 100.0, -100.0), 9.81);
    let t = r.summary.arrival_time_s.unwrap();
    assert!((t - 56.68).abs() < 0.05, "arrival {t}");
    assert!((f.first_pass_miss_m - 5.63).abs() < 0.05, "{f:?}");
    assert!(f.first_pass_miss_m > 5.0, "the first pass misses Λ");
    assert!((f.peak_load_factor - 5.2).abs() < 0.15, "{f:?}");
    assert!((f.max_roll_deg - 110.0).abs() < 1.0, "{f:?}");
    assert!((f.rudder_clipped_share - 0.91).abs() < 0.01, "{f:?}");
}

/// The same turn back with the level e-frame (the default for new files):
/// a flat turn instead of the paper frame's loop. The oracle is the
/// definition of a level turn: the roll stays below 90° (never inverted)
/// and the load factor below the shortest-arc loop's 5.2 g; it arrives on
/// the first pass, sooner.
#[test]
fn level_frame_turns_back_without_inverting() {
    let mut raw = load_raw("examples/no-obstacle.toml");
    raw.goal.position_n_m = [-1500.0, 100.0, -100.0];
    raw.guidance.bank_to_turn = false;
    let r = run(&build(raw)).unwrap();
    let f =
        quatvo_sim::analysis::turn_figures(&r.records, DVec3::new(-1500.0, 100.0, -100.0), 9.81);
    eprintln!("level frame: {f:?}, arrival {:?}", r.summary.arrival_time_s);
    assert_eq!(r.summary.outcome, Outcome::Arrived);
    assert!(f.max_roll_deg < 90.0, "{f:?}");
    assert!(f.peak_load_factor < 5.2, "{f:?}");
    assert!(f.first_pass_miss_m <= 5.0, "{f:?}");
    assert!(r.summary.arrival_time_s.unwrap() < 56.68);
}

/// The same turn back with banked, coordinated turns (the default for new
/// files), against the figures and the definitions of a level,
/// coordinated turn: it arrives on the first pass (the closest approach
/// before arrival is within Λ), |β| ≤ 3°, the rudder is clipped in fewer
/// than 5 % of the records, and there is no loop: the heading turns by
/// less than 270° in all, the roll stays within the bank limit (45°, with
/// the attitude loop's overshoot of at most 0.5°) and the altitude within
/// 10 m of the start.
#[test]
fn bank_to_turn_turns_back_coordinated_on_the_first_pass() {
    let mut raw = load_raw("examples/no-obstacle.toml");
    raw.goal.position_n_m = [-1500.0, 100.0, -100.0];
    assert!(raw.guidance.bank_to_turn, "on by default");
    let r = run(&build(raw)).unwrap();
    let goal = DVec3::new(-1500.0, 100.0, -100.0);
    let f = quatvo_sim::analysis::turn_figures(&r.records, goal, 9.81);
    let beta = r
        .records
        .iter()
        .map(|x| x.beta_rad.abs())
        .fold(0.0, f64::max);
    let mut heading_change = 0.0;
    for w in r.records.windows(2) {
        let h = |x: &quatvo_sim::record::Record| x.v_n.y.atan2(x.v_n.x);
        heading_change += quatvo_math::wrap_pi(h(&w[1]) - h(&w[0]));
    }
    let alt_dev = r
        .records
        .iter()
        .map(|x| (x.p_n.z + 100.0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "bank-to-turn: {f:?}, max |beta| {:.2} deg, heading change {:.0} deg, altitude within {alt_dev:.1} m, arrival {:?}",
        beta.to_degrees(),
        f64::to_degrees(heading_change),
        r.summary.arrival_time_s
    );
    assert_eq!(r.summary.outcome, Outcome::Arrived);
    assert!(f.first_pass_miss_m <= 5.0, "{f:?}");
    assert!(beta.to_degrees() <= 3.0, "beta {}", beta.to_degrees());
    assert!(f.rudder_clipped_share < 0.05, "{f:?}");
    assert!(f64::to_degrees(heading_change).abs() < 270.0);
    assert!(f.max_roll_deg <= 45.5, "{f:?}");
    assert!(alt_dev < 10.0, "{alt_dev}");
    assert!((r.summary.max_bank_deg - f.max_roll_deg).abs() < 0.5);
}

#[test]
fn head_on_and_crossing_keep_separation_above_the_protected_radius() {
    for name in [
        "examples/head-on.toml",
        "examples/crossing.toml",
        "examples/two-obstacles.toml",
    ] {
        let s = SimConfig::from_path(&scenario_path(name)).unwrap();
        let r = run(&s).unwrap();
        let m = &r.summary;
        assert_eq!(m.outcome, Outcome::Arrived, "{name}");
        assert!(
            !m.conflict,
            "{name}: min separation {:?}",
            m.min_separation_m
        );
        assert!(m.min_separation_m.unwrap() >= m.protected_radius_m);
        assert!(!m.avoidance_intervals_s.is_empty(), "{name} never avoided");
    }
}

#[test]
fn the_same_encounters_without_avoidance_conflict() {
    for name in ["examples/head-on.toml", "examples/crossing.toml"] {
        let mut raw = load_raw(name);
        raw.avoidance.enabled = false;
        let r = run(&build(raw)).unwrap();
        assert!(
            r.summary.conflict,
            "{name}: min separation {:?}",
            r.summary.min_separation_m
        );
        assert!(r.summary.avoidance_intervals_s.is_empty());
    }
}

#[test]
fn a_scenario_run_twice_gives_identical_results() {
    let s = SimConfig::from_path(&scenario_path("examples/crossing.toml")).unwrap();
    let (a, b) = (run(&s).unwrap(), run(&s).unwrap());
    assert_eq!(a.summary, b.summary);
    assert_eq!(a.records, b.records);
}

#[test]
fn avoidance_mode_ends_after_the_obstacle_is_passed_and_does_not_chatter() {
    for name in [
        "paper/sim1.toml",
        "examples/head-on.toml",
        "examples/crossing.toml",
    ] {
        let s = SimConfig::from_path(&scenario_path(name)).unwrap();
        let r = run(&s).unwrap();
        let m = &r.summary;
        // One interval: on once, off once, while the obstacle is close.
        assert_eq!(
            m.avoidance_intervals_s.len(),
            1,
            "{name}: {:?}",
            m.avoidance_intervals_s
        );
        // On once and off once: two switches, counted from the decisions.
        let flips = r
            .guidance
            .windows(2)
            .filter(|w| w[0].avoiding != w[1].avoiding)
            .count()
            + usize::from(r.guidance.first().is_some_and(|g| g.avoiding));
        assert_eq!(m.mode_switches as usize, flips, "{name}");
        assert!(m.mode_switches <= 2, "{name}: {} switches", m.mode_switches);
        let [start, end] = m.avoidance_intervals_s[0];
        assert!(end < m.sim_time_s, "{name}: avoidance never ended");
        // It ends once the UAV has passed the obstacle: the separation grows
        // from then on, i.e. the closest approach came before the end of the
        // interval plus one guidance period.
        let t_min = m.min_separation_time_s.unwrap();
        assert!(
            t_min > start && t_min <= end + s.ownship().guidance().period_s,
            "{name}: cpa {t_min}, mode {start}-{end}"
        );
    }
}

#[test]
fn re_evaluating_eq15_literally_switches_the_mode_on_and_off() {
    // The printed logic (eq. 15 every tau) against the latch, on Simulation 1.
    let mut raw = load_raw("paper/sim1.toml");
    raw.avoidance.mode_logic = ModeLogicKey::AsPrinted;
    let printed = run(&build(raw)).unwrap();
    let latched = run(&SimConfig::from_path(&scenario_path("paper/sim1.toml")).unwrap()).unwrap();
    assert_eq!(latched.summary.avoidance_intervals_s.len(), 1);
    assert!(
        printed.summary.avoidance_intervals_s.len() > 1,
        "as printed: {:?}",
        printed.summary.avoidance_intervals_s
    );
    assert!(printed.summary.min_separation_m.unwrap() < latched.summary.min_separation_m.unwrap());
}

/// Two obstacles head-on, the second 120 m above the path: the paper's
/// single decision climbs away from the first into the second; with both
/// in one decision (the default) the separation stays above r_ps. The
/// oracle is the definition of a conflict (separation below r_ps). Both
/// fly the paper's detection (range gate alone, instantaneous VO), so only
/// the decision differs: with the look-ahead, both decisions start early
/// enough to clear.
#[test]
fn every_threat_in_one_decision_keeps_clear_of_what_the_single_decision_climbs_into() {
    let paper_detection = || {
        let mut raw = load_raw("examples/stacked-pair.toml");
        raw.avoidance.lookahead_time_s = 0.0;
        raw.avoidance.kinodynamic = false;
        raw
    };
    let all = run(&build(paper_detection())).unwrap();
    let m = &all.summary;
    assert_eq!(m.outcome, Outcome::Arrived);
    assert!(
        !m.conflict,
        "all threats: {:?}",
        m.min_separation_per_obstacle_m
    );
    assert!(m.mode_switches <= 2, "{}", m.mode_switches);
    let mut raw = paper_detection();
    raw.avoidance.decision = quatvo_io::scenario::DecisionKey::MostUrgent;
    let single = run(&build(raw)).unwrap();
    assert!(
        single.summary.conflict,
        "most urgent: {:?}",
        single.summary.min_separation_per_obstacle_m
    );
}

/// An obstacle with its own protected radius (`[[obstacles]]
/// protected_radius`): the UAV keeps that radius (the definition of a
/// conflict, per obstacle), wider than with the scenario's r_ps; a bad
/// radius is an error naming the obstacle's key.
#[test]
fn an_obstacles_own_protected_radius_is_kept() {
    let base = run(&build(load_raw("examples/head-on.toml")))
        .unwrap()
        .summary;
    let mut raw = load_raw("examples/head-on.toml");
    raw.obstacles[0].protected_radius_m = Some(200.0);
    let wide = run(&build(raw)).unwrap().summary;
    assert!(!wide.conflict, "{:?}", wide.min_separation_m);
    assert!(wide.min_separation_m.unwrap() >= 200.0);
    assert!(wide.min_separation_m.unwrap() > base.min_separation_m.unwrap());
    let mut bad = load_raw("examples/head-on.toml");
    bad.obstacles[0].protected_radius_m = Some(-1.0);
    let e = SimConfig::from_file(&bad, "<test>", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`obstacles[0].protected_radius_m`"), "{e}");
}
