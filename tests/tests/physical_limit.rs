//! The physical limit in summary.json (`avoidable`, `avoidable_margin_m`):
//! an encounter beyond the aircraft's limit is reported as such, one within
//! it as avoidable, and a run without a warning has neither. The limit's
//! own figures are checked against the turning-circle law and ½at² in
//! `quatvo_sim::limit`'s unit tests.

use quatvo_io::LoadScenario as _;
use quatvo_io::ScenarioFile;
use quatvo_io::scenario::ObstacleSection;
use quatvo_sim::{SimConfig, run};
use std::path::Path;

fn head_on(closing_m_s: f64, lookahead_s: f64) -> ScenarioFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/examples/head-on.toml");
    let mut raw: ScenarioFile = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    // Both at (2400, 0, -100) at t = 60 s if nothing is done.
    let v = 40.0 - closing_m_s;
    raw.obstacles = vec![ObstacleSection::constant(
        [2400.0 - v * 60.0, 0.0, -100.0],
        [v, 0.0, 0.0],
    )];
    raw.goal.position_n_m = [5000.0, 0.0, -100.0];
    raw.time.duration_s = 250.0;
    raw.avoidance.lookahead_time_s = lookahead_s;
    raw.avoidance.kinodynamic = lookahead_s > 0.0;
    raw
}

fn summary(raw: &ScenarioFile) -> quatvo_sim::Summary {
    run(&SimConfig::from_file(raw, "<test>", None).unwrap())
        .unwrap()
        .summary
}

/// Head-on at 200 m/s, warned at d_safe = 500 m (2.5 s): no manoeuvre
/// within n_max keeps r_ps, so the conflict is reported as physically
/// unavoidable, with a negative margin. With the 25 s look-ahead the same
/// encounter is avoidable and flown without conflict.
#[test]
fn a_head_on_at_200_m_s_is_unavoidable_from_500_m_and_avoidable_with_the_look_ahead() {
    let late = summary(&head_on(200.0, 0.0));
    assert_eq!(late.avoidable, Some(false), "{:?}", late.avoidable_margin_m);
    assert!(late.avoidable_margin_m.unwrap() < 0.0);
    assert!(late.conflict);
    let early = summary(&head_on(200.0, 25.0));
    assert_eq!(early.avoidable, Some(true));
    assert!(early.avoidable_margin_m.unwrap() > 0.0);
    assert!(!early.conflict, "{:?}", early.min_separation_m);
}

#[test]
fn a_run_without_a_warning_has_no_limit() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/examples/no-obstacle.toml");
    let s = summary(&toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap());
    assert_eq!((s.avoidable, s.avoidable_margin_m), (None, None));
}
