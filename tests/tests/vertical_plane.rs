//! The vertical-plane arm (`quatvo-vertical`: `avoidance.planes_deg =
//! [90]`, D55) on encounters of `scenarios/campaigns/manoeuvring.toml`
//! where quatvo's four planes end in the NMAC cylinder (the 10⁴ run of
//! docs/safety.md, "A vertical resolution on (c)"): each grazes its side,
//! the horizontal escape undone by the intruder's turn. Flown with the
//! vertical plane, the same draws stay out of the cylinder, by parry3d's
//! point query on its `Cylinder` at every plant step of the true states,
//! and the resolution is a climb or a descent: the course stays within a
//! degree of the unequipped flight's at every step while the height moves
//! by more than 15 m (the four planes' flights turn instead). And where
//! the vertical plane with the latch chatters into the cylinder, the
//! vertical plane with the resume logic
//! (`quatvo-vertical-resume`) switches at most twice and stays out. Where
//! the latch holds a descent to the CPA, the level-off
//! (`quatvo-vertical-level`, D56) ends it, and still stays out; the
//! vertical bound (`quatvo-bounded`, `quatvo-vertical-bounded`, D57) holds
//! it to 200 m past where the avoidance began, and stays out too. The
//! four planes are the arm `quatvo-planes-when-turning` since D59, whose
//! default (`quatvo`) takes the vertical plane while the intruder turns:
//! on the grazing draws it stays out of the cylinder as well.

use crate::common::{scenario_path, to_parry};
use parry3d_f64::math::Pose;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Cylinder;
use quatvo_campaign::{Arm, Campaign};
use quatvo_sim::{Observer, SimError, Simulation, StepView};

/// The NMAC cylinder: 500 ft horizontally, 100 ft vertically, m.
const NMAC_RADIUS_M: f64 = 152.4;
const NMAC_HALF_HEIGHT_M: f64 = 30.48;

/// What one flight shows, on the true states at every plant step.
#[derive(Default)]
struct Flown {
    /// Whether the UAV was ever inside the NMAC cylinder about the
    /// intruder (parry3d).
    nmac: bool,
    /// The course at each plant step, rad.
    course_rad: Vec<f64>,
    /// The largest change of height from the start, m.
    max_climb_m: f64,
    /// The greatest depth below the start, m.
    max_descent_m: f64,
    /// The smallest 3-D distance from the intruder, m.
    min_separation_m: Option<f64>,
    start_z_m: Option<f64>,
    /// Mode switches (the guidance's `avoiding` flag changing).
    switches: u32,
    avoiding: bool,
}

impl Observer for Flown {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        let o = &v.obstacle_states[0];
        let shape = Cylinder::new(NMAC_HALF_HEIGHT_M, NMAC_RADIUS_M);
        let s = to_parry(v.state.p_n - o.p_n);
        self.nmac |= shape.contains_point(&Pose::IDENTITY, s);
        let vel = v.state.v_n();
        self.course_rad.push(vel.y.atan2(vel.x));
        let z0 = *self.start_z_m.get_or_insert(v.state.p_n.z);
        self.max_climb_m = self.max_climb_m.max((v.state.p_n.z - z0).abs());
        self.max_descent_m = self.max_descent_m.max(v.state.p_n.z - z0);
        let d = (v.state.p_n - o.p_n).length();
        self.min_separation_m = Some(self.min_separation_m.map_or(d, |m| m.min(d)));
        if let Some(c) = v.command.filter(|c| c.avoiding != self.avoiding) {
            self.switches += 1;
            self.avoiding = c.avoiding;
        }
        Ok(())
    }
}

fn fly(c: &Campaign, id: u64, arm: Arm) -> Flown {
    let (_, cfg) = quatvo_campaign::encounter_config(c, id, arm).unwrap();
    let mut flown = Flown::default();
    let mut sim = Simulation::new(&cfg).unwrap();
    while !sim.step(&mut [&mut flown]).unwrap() {}
    flown
}

/// The largest course difference between two flights over their common
/// steps, rad.
fn course_gap_rad(a: &Flown, b: &Flown) -> f64 {
    let gap = |x: f64, y: f64| (x - y + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU);
    (a.course_rad.iter().zip(&b.course_rad))
        .map(|(x, y)| (gap(*x, *y) - std::f64::consts::PI).abs())
        .fold(0.0, f64::max)
}

#[test]
fn manoeuvring_encounters_that_graze_the_nmac_cylinder_clear_it_by_climbing_or_descending_by_parry3d()
 {
    let c = Campaign::from_path(&scenario_path("campaigns/manoeuvring.toml")).unwrap();
    for id in [161, 187, 865, 1119, 1661, 1818] {
        // The four planes searched even while the intruder turns, as before
        // D59 (which takes the vertical plane then, and stays out too).
        let four = fly(&c, id, Arm::QuatvoPlanesWhenTurning);
        assert!(four.nmac, "{id}: the four planes stay out of the cylinder");
        let default = fly(&c, id, Arm::Quatvo);
        assert!(!default.nmac, "{id}: D59's default enters the cylinder");
        let vertical = fly(&c, id, Arm::QuatvoVertical);
        assert!(
            !vertical.nmac,
            "{id}: the vertical plane enters the cylinder"
        );
        let straight = fly(&c, id, Arm::None);
        let gap = course_gap_rad(&vertical, &straight).to_degrees();
        assert!(gap < 1.0, "{id}: the course moved {gap:.2} deg");
        assert!(
            vertical.max_climb_m > 15.0,
            "{id}: the height moved {:.1} m",
            vertical.max_climb_m
        );
    }
}

/// Encounters 4148, 6091, 9495 and 9728 of (c), where the vertical plane
/// with the latch chatters (22–32 switches in the 10⁴ run) and enters the
/// NMAC cylinder: with the resume logic as well (`quatvo-vertical-resume`,
/// D54 and D55) each switches at most twice and never enters it, by
/// parry3d's point query at every plant step.
#[test]
fn the_vertical_plane_with_the_resume_logic_clears_manoeuvring_encounters_where_the_latch_chatters_into_the_nmac_cylinder_by_parry3d()
 {
    let c = Campaign::from_path(&scenario_path("campaigns/manoeuvring.toml")).unwrap();
    for id in [4148, 6091, 9495, 9728] {
        let latched = fly(&c, id, Arm::QuatvoVertical);
        assert!(
            latched.nmac && latched.switches > 2,
            "{id}: {}",
            latched.switches
        );
        let resumed = fly(&c, id, Arm::QuatvoVerticalResume);
        assert!(!resumed.nmac, "{id}: the resume logic enters the cylinder");
        assert!(
            (1..=2).contains(&resumed.switches),
            "{id}: {} switches",
            resumed.switches
        );
    }
}

/// Encounters 3162, 9598, 2314 and 2124 of (c), where the vertical plane
/// with the latch holds its descent to the CPA and ends more than 370 m
/// below its start (the 10⁴ run of docs/safety.md): with the level-off as
/// well (`quatvo-vertical-level`, D56) each ends less than 130 m below
/// it. Neither enters parry3d's NMAC `Cylinder`, and the 3-D distance
/// from the intruder on the true states stays above the 155.42 m sphere
/// the guidance protects (the cylinder's bounding sphere) in both.
#[test]
fn the_level_off_ends_descents_the_latch_holds_to_the_cpa_and_stays_out_of_parry3ds_nmac_cylinder()
{
    let c = Campaign::from_path(&scenario_path("campaigns/manoeuvring.toml")).unwrap();
    let sphere_m = NMAC_RADIUS_M.hypot(NMAC_HALF_HEIGHT_M);
    for id in [3162, 9598, 2314, 2124] {
        let held = fly(&c, id, Arm::QuatvoVertical);
        let level = fly(&c, id, Arm::QuatvoVerticalLevel);
        let at = format!(
            "{id}: held {:.1} m, level {:.1} m",
            held.max_descent_m, level.max_descent_m
        );
        assert!(
            held.max_descent_m > 370.0 && level.max_descent_m < 130.0,
            "{at}"
        );
        for f in [&held, &level] {
            let d = f.min_separation_m.unwrap();
            assert!(!f.nmac && d > sphere_m, "{at}: {d:.1} m");
        }
    }
}

/// Encounters of (c) whose unbounded descents are among the deepest of the
/// 10⁴ run (docs/safety.md, "A vertical bound"): 7252, 9598 and 3162 with
/// the four planes (`quatvo`, more than 380 m below the start), and 7252,
/// 9598 and 2314 with the vertical plane and the resume logic
/// (`quatvo-vertical-resume`, more than 420 m). With the vertical bound of
/// 200 m (`quatvo-bounded` and `quatvo-vertical-bounded`, D57) each goes
/// past the bound, which it is held to, and ends less than 240 m below
/// the start, measured on the true states. None enters parry3d's NMAC
/// `Cylinder` or the 155.42 m sphere in either arm.
#[test]
fn the_vertical_bound_holds_descents_to_200_m_past_the_avoidance_and_stays_out_of_parry3ds_nmac_cylinder()
 {
    let c = Campaign::from_path(&scenario_path("campaigns/manoeuvring.toml")).unwrap();
    let sphere_m = NMAC_RADIUS_M.hypot(NMAC_HALF_HEIGHT_M);
    let cases = [
        (7252, Arm::Quatvo, Arm::QuatvoBounded, 380.0),
        (9598, Arm::Quatvo, Arm::QuatvoBounded, 380.0),
        (3162, Arm::Quatvo, Arm::QuatvoBounded, 380.0),
        (
            7252,
            Arm::QuatvoVerticalResume,
            Arm::QuatvoVerticalBounded,
            420.0,
        ),
        (
            9598,
            Arm::QuatvoVerticalResume,
            Arm::QuatvoVerticalBounded,
            420.0,
        ),
        (
            2314,
            Arm::QuatvoVerticalResume,
            Arm::QuatvoVerticalBounded,
            420.0,
        ),
    ];
    let bound_m = quatvo_campaign::ARM_VERTICAL_BOUND_M;
    for (id, free, bounded, deep_m) in cases {
        let held = fly(&c, id, free);
        let kept = fly(&c, id, bounded);
        let at = format!(
            "{id} {bounded:?}: unbounded {:.1} m, bounded {:.1} m",
            held.max_descent_m, kept.max_descent_m
        );
        assert!(held.max_descent_m > deep_m, "{at}");
        assert!(
            kept.max_descent_m > bound_m - 5.0 && kept.max_descent_m < bound_m + 40.0,
            "{at}"
        );
        for f in [&held, &kept] {
            let d = f.min_separation_m.unwrap();
            assert!(!f.nmac && d > sphere_m, "{at}: {d:.1} m");
        }
    }
}
