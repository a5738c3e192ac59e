//! A third guidance behaviour, written outside the guidance crate, added to
//! the hierarchy without touching it: an altitude floor. It keeps the desired
//! direction climbing at least `k · (floor − altitude)` (capped at 20°) while
//! the UAV is below the floor, and is the identity above it.

use glam::DVec3;
use quatvo_guidance::{
    AvoidanceTask, DestinationTask, LineOfSightFrame, Subtask, TaskContext, TaskFrame, TaskOutput,
    climb_at_least, compose,
};
use quatvo_io::LoadScenario as _;
use quatvo_io::ScenarioFile;
use quatvo_sim::{Outcome, SimConfig, run, run_with};
use std::path::Path;

struct AltitudeFloor {
    floor_m: f64,
    deg_per_m: f64,
}

impl Subtask for AltitudeFloor {
    fn name(&self) -> &'static str {
        "altitude-floor"
    }

    fn evaluate(&mut self, ctx: &TaskContext, above: &TaskFrame) -> TaskOutput {
        let deficit = self.floor_m + ctx.p_n.z; // altitude is −z
        if deficit <= 0.0 {
            return TaskOutput::IDENTITY;
        }
        let gamma_min = (self.deg_per_m * deficit).min(20.0).to_radians();
        // Lift x to the climb angle gamma_min, keeping its heading (the
        // crate's own floor uses the same public helper).
        climb_at_least(above, gamma_min)
    }
}

#[test]
fn the_floor_composes_on_top_of_the_papers_two_tasks() {
    let goal = DVec3::new(1500.0, 0.0, 500.0);
    let c = TaskContext {
        t_s: 0.0,
        p_n: DVec3::new(0.0, 0.0, -30.0),
        v_n: DVec3::new(40.0, 0.0, 0.0),
        q_nb: glam::DQuat::IDENTITY,
    };
    let mut d = DestinationTask {
        goal_n: goal,
        frame: LineOfSightFrame::ShortestArc,
    };
    let mut a = AvoidanceTask::default();
    let mut floor = AltitudeFloor {
        floor_m: 50.0,
        deg_per_m: 0.5,
    };
    let without = compose(&c, &mut [&mut d, &mut a], None);
    let with = compose(&c, &mut [&mut d, &mut a, &mut floor], None);
    assert!((without.q_n * DVec3::X).z > 0.2, "dives towards the goal");
    let x = with.q_n * DVec3::X;
    assert!(
        ((-x.z).asin().to_degrees() - 10.0).abs() < 1e-9,
        "climbs at 0.5 deg/m x 20 m = 10 deg"
    );
    let high = TaskContext {
        p_n: DVec3::new(0.0, 0.0, -300.0),
        ..c
    };
    let plain = compose(&high, &mut [&mut d], None);
    let floored = compose(&high, &mut [&mut d, &mut floor], None);
    assert!(
        (plain.q_n.dot(floored.q_n).abs() - 1.0).abs() < 1e-15,
        "identity above the floor"
    );
}

#[test]
fn in_closed_loop_the_floor_holds_the_uav_up() {
    // A destination 300 m below the ground, 4 km away: the paper's guidance
    // descends towards it; the floor stops the descent near 60 m. (The run
    // ends before the UAV is above the destination.)
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/examples/no-obstacle.toml");
    let mut raw: ScenarioFile = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    raw.goal.position_n_m = [4000.0, 0.0, 300.0];
    raw.time.duration_s = 60.0;
    let s = SimConfig::from_file(&raw, "<test>", None).unwrap();
    let min_alt = |r: &quatvo_sim::RunResult| {
        r.records
            .iter()
            .map(|x| -x.p_n.z)
            .fold(f64::INFINITY, f64::min)
    };
    let plain = run(&s).unwrap();
    assert!(
        min_alt(&plain) < 0.0,
        "without the floor the UAV goes below the ground"
    );
    let floored = run_with(
        &s,
        vec![Box::new(AltitudeFloor {
            floor_m: 60.0,
            deg_per_m: 0.5,
        })],
    )
    .unwrap();
    assert_eq!(floored.summary.outcome, Outcome::Timeout);
    assert!(
        min_alt(&floored) > 30.0,
        "min altitude {}",
        min_alt(&floored)
    );
}
