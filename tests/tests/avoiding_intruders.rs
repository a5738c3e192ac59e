//! Set (e), intruders that avoid too (`geometry.intruders_avoid`): each
//! intruder flies as a further UAV of the base's airframe. The generator
//! still places it where it was drawn (the unequipped arm against the
//! draw, the primer's test), the intruder flies the arm's avoidance with
//! the key's responsibility (its path against its own straight line), the
//! branched arms are the arms flown alone, and what the airframe cannot
//! fly is refused with its key.

use crate::common::scenario_path;
use glam::DVec3;
use quatvo_campaign::encounter::{fly, place};
use quatvo_campaign::{Arm, Campaign, base_of, fly_range};
use quatvo_sim::{Observer, SimError, Simulation, StepView};

fn campaign(name: &str) -> Campaign {
    Campaign::from_path(&scenario_path(&format!("campaigns/{name}.toml"))).unwrap()
}

/// Flown with no one avoiding, each intruder UAV's horizontal closest
/// approach to the ownship is the drawn horizontal miss and the vertical
/// separation there the drawn vertical miss, within 1 m: its start is
/// moved so that its own unequipped plant passes the drawn CPA point.
/// The intruders are UAVs, not obstacles.
#[test]
fn intruders_that_avoid_too_meet_the_drawn_miss_distances_unequipped_within_1_m() {
    for name in ["well-clear-avoiding-full", "well-clear-avoiding-reciprocal"] {
        let c = campaign(name);
        let base = base_of(&c).unwrap();
        for i in 0..6 {
            let d = c.draw(i).unwrap();
            let intruders = place(&base, &d).unwrap();
            let (_, cfg) = quatvo_campaign::encounter_config(&c, i, Arm::Quatvo).unwrap();
            assert_eq!((cfg.uavs().len(), cfg.obstacles().len()), (2, 0));
            let o = fly(&base, Arm::None, &d, &intruders, false).unwrap();
            crate::common::assert_meets_draw(&format!("{name} {i}"), &d, &o);
        }
    }
}

/// The largest distance of UAV 1 from the straight line it starts on, m.
#[derive(Default)]
struct OffLine {
    start: Option<(DVec3, DVec3)>,
    max_m: f64,
}

impl Observer for OffLine {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav != 1 {
            return Ok(());
        }
        let (p0, u) = *self
            .start
            .get_or_insert((v.state.p_n, v.state.v_n().normalize()));
        let r = v.state.p_n - p0;
        self.max_m = self.max_m.max((r - u * r.dot(u)).length());
        Ok(())
    }
}

/// How far the intruder UAV of encounter `i` of `c` strays from its line
/// under `arm`, m.
fn intruder_off_line(c: &Campaign, i: u64, arm: Arm) -> f64 {
    let (_, cfg) = quatvo_campaign::encounter_config(c, i, arm).unwrap();
    let mut sim = Simulation::new(&cfg).unwrap();
    let mut off = OffLine::default();
    while !sim.step(&mut [&mut off]).unwrap() && sim.time_s() < 120.0 {}
    off.max_m
}

/// In encounters whose unequipped arm loses well clear, the intruder UAV
/// flies the arm: with `none` it holds its line (within 2 m: its trim
/// settling), with `quatvo-well-clear` it turns away (by more than 50 m
/// in most of them), under both responsibilities.
#[test]
fn an_intruder_that_avoids_too_holds_its_line_unequipped_and_turns_away_equipped() {
    for name in ["well-clear-avoiding-full", "well-clear-avoiding-reciprocal"] {
        let c = campaign(name);
        let (mut turned, mut n) = (0, 0);
        for i in 0..4 {
            let none = intruder_off_line(&c, i, Arm::None);
            assert!(none < 2.0, "{name} {i}: {none} m off its line unequipped");
            let equipped = intruder_off_line(&c, i, Arm::QuatvoWellClear);
            n += 1;
            turned += usize::from(equipped > 50.0);
        }
        assert!(turned >= 3, "{name}: {turned} of {n} turned away");
    }
}

/// The arms that branch at the first alert of any UAV (an intruder that
/// avoids too may alert first) are the arms flown alone, bit for bit; the
/// rows are the same on one thread and two.
#[test]
fn with_avoiding_intruders_branched_arms_are_the_arms_flown_alone_bit_for_bit() {
    let c = campaign("well-clear-avoiding-reciprocal");
    let base = base_of(&c).unwrap();
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let rows = pool(2).install(|| fly_range(&c, 0..4, &|| {}).unwrap());
    assert_eq!(
        rows,
        pool(1).install(|| fly_range(&c, 0..4, &|| {}).unwrap())
    );
    for r in rows.iter().filter(|r| r.arm != "none") {
        let arm = Arm::parse(&r.arm).unwrap();
        let intruders = place(&base, &r.draw).unwrap();
        let alone = fly(&base, arm, &r.draw, &intruders, true).unwrap();
        let at = format!("encounter {} arm {}", r.draw.index, r.arm);
        assert_eq!(format!("{:?}", r.outcome), format!("{alone:?}"), "{at}");
    }
}

/// An intruder that avoids too is the base's airframe: a speed it cannot
/// fly (5 m/s, below what its stall lets it turn at) is refused before any encounter, naming the key, and so is a drawn
/// manoeuvre (the intruder flies its own guidance).
#[test]
fn what_an_avoiding_intruder_cannot_fly_is_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let src = scenario_path("campaigns");
    std::fs::copy(
        src.join("base-long.toml"),
        dir.path().join("base-long.toml"),
    )
    .unwrap();
    let text = std::fs::read_to_string(src.join("well-clear-avoiding-full.toml")).unwrap();
    let load = |t: String| {
        let path = dir.path().join("c.toml");
        std::fs::write(&path, t).unwrap();
        quatvo_campaign::shard::load(&path, Some(2)).map(|_| ())
    };
    assert!(load(text.clone()).is_ok());
    let slow = text.replacen("[30.0, 50.0]", "[5.0, 50.0]", 1);
    let e = load(slow).unwrap_err().to_string();
    assert!(e.contains("too slow to turn"), "{e}");
    assert!(e.contains("geometry.intruder_speed_m_s"), "{e}");
    let turning = text.clone() + "intruder_turn_rate_deg_s = 2.0\nmanoeuvre_before_cpa_s = 10.0\n";
    let e = load(turning).unwrap_err().to_string();
    assert!(e.contains("geometry.intruders_avoid"), "{e}");
}

/// The ownship's flight ends at its own arrival, though the intruder UAVs
/// fly on: unequipped, it is the flight of the ownship alone (it does not
/// see them), so its end time is that flight's arrival, bit for bit, and
/// not the run's duration.
#[test]
fn the_ownships_flight_ends_at_its_own_arrival_while_intruders_fly_on() {
    use quatvo_sim::{Metrics, Simulation};
    let c = campaign("well-clear-avoiding-full");
    let base = base_of(&c).unwrap();
    for i in 0..3 {
        let d = c.draw(i).unwrap();
        let intruders = place(&base, &d).unwrap();
        let none = fly(&base, Arm::None, &d, &intruders, false).unwrap();
        let alone = base.scenario(Arm::None, &d, &[]);
        use quatvo_io::LoadScenario as _;
        let cfg = quatvo_sim::SimConfig::from_file_in(
            &alone,
            "alone",
            quatvo_io::scenario::InputDir::confined(Some(&scenario_path("campaigns"))),
        )
        .unwrap();
        let mut sim = Simulation::new(&cfg).unwrap();
        let mut m = Metrics::new(&cfg);
        while !sim.step(&mut [&mut m]).unwrap() {}
        let arrival = m.summary().arrival_time_s.unwrap();
        assert_eq!(none.end_time_s, arrival, "encounter {i}");
        assert!(arrival < base.raw.time.duration_s - 1.0);
    }
}
