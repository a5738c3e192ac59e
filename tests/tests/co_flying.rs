//! The co-flying decision (`[avoidance] mode_logic = "resume-when-clear"`,
//! D54), on encounters of `scenarios/campaigns/co-flying.toml` where the
//! latch chatters. Flown with the latch, each switches its mode more than
//! twice, and some avoidance ends with the straight path at the goal
//! velocity meeting the NMAC cylinder about the intruder (by parry3d's ray
//! cast against its `Cylinder`): the UAV turns back and is in the VO
//! again. Flown with the resume logic, at most twice, and at every end of
//! an avoidance that path misses the cylinder. Neither flight enters the
//! cylinder (checked by hand on the flown states). The failures left on
//! that set come after the UAV would have reached its 3 km goal, and the
//! same draws on `co-flying-long.toml` (its goal past the encounter) fly
//! clear.

use crate::common::scenario_path;
use glam::DVec3;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::Cylinder;
use quatvo_campaign::{Arm, Campaign};
use quatvo_sim::{Observer, SimError, Simulation, StepView};

/// The NMAC cylinder: 500 ft horizontally, 100 ft vertically, m.
const NMAC_RADIUS_M: f64 = 152.4;
const NMAC_HALF_HEIGHT_M: f64 = 30.48;

/// NED to parry's frame, whose cylinder axis is y: (n, e, d) → (n, d, e).
fn to_parry(v: DVec3) -> DVec3 {
    DVec3::new(v.x, v.z, v.y)
}

/// What one flight shows: its mode switches, the ends of its avoidance
/// whose goal-velocity path meets the NMAC cylinder, and whether it ever
/// was inside the cylinder.
struct Watch {
    goal_n: DVec3,
    /// d_safe, m: the smallest threat range.
    safe_m: f64,
    avoiding: bool,
    switches: u32,
    blocked_exits: Vec<f64>,
    /// Ends of an avoidance within d_safe where the pair still closed
    /// (s·w < 0), at the goal velocity or at the flown one.
    closing_exits: Vec<f64>,
    entered_nmac: bool,
    /// When the mode switched, s.
    switch_times_s: Vec<f64>,
    /// When the UAV was first inside the NMAC cylinder, s.
    first_nmac_s: Option<f64>,
}

impl Observer for Watch {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        let o = &v.obstacle_states[0];
        let s = v.state.p_n - o.p_n;
        if s.x.hypot(s.y) <= NMAC_RADIUS_M && s.z.abs() <= NMAC_HALF_HEIGHT_M {
            self.entered_nmac = true;
            self.first_nmac_s.get_or_insert(v.t_s);
        }
        let Some(c) = v.command else { return Ok(()) };
        if c.avoiding != self.avoiding {
            self.switches += 1;
            self.switch_times_s.push(v.t_s);
            self.avoiding = c.avoiding;
            if !c.avoiding {
                let speed = v.state.v_n().length();
                let v_goal = (self.goal_n - v.state.p_n).normalize() * speed;
                let shape = Cylinder::new(NMAC_HALF_HEIGHT_M, NMAC_RADIUS_M);
                let ray = Ray::new(to_parry(s), to_parry(v_goal - o.v_n));
                if shape
                    .cast_ray(&Pose::IDENTITY, &ray, f64::MAX, true)
                    .is_some()
                {
                    self.blocked_exits.push(v.t_s);
                }
                let v_now = v.state.v_n();
                let closing = s.dot(v_goal - o.v_n) < 0.0 || s.dot(v_now - o.v_n) < 0.0;
                if s.length() <= self.safe_m && closing {
                    self.closing_exits.push(v.t_s);
                }
            }
        }
        Ok(())
    }
}

fn fly(c: &Campaign, id: u64, arm: Arm) -> Watch {
    fly_for(c, id, arm, 150.0).1
}

/// Encounter `id` of `c` flown for `arm` up to `limit_s`: its draw, what
/// the flight shows, and when the UAV arrived, s.
fn fly_for(
    c: &Campaign,
    id: u64,
    arm: Arm,
    limit_s: f64,
) -> (quatvo_campaign::Draw, Watch, Option<f64>) {
    let (draw, cfg) = quatvo_campaign::encounter_config(c, id, arm).unwrap();
    let mut w = Watch {
        goal_n: cfg.uavs()[0].spec().guidance.goal_n,
        safe_m: cfg.uavs()[0].spec().guidance.safe_distance_m,
        avoiding: false,
        switches: 0,
        blocked_exits: Vec::new(),
        closing_exits: Vec::new(),
        entered_nmac: false,
        switch_times_s: Vec::new(),
        first_nmac_s: None,
    };
    let mut sim = Simulation::new(&cfg).unwrap();
    while !sim.step(&mut [&mut w]).unwrap() && sim.time_s() < limit_s {}
    let arrived_s = sim.all_arrived().then(|| sim.time_s());
    (draw, w, arrived_s)
}

#[test]
fn co_flying_encounters_where_the_latch_chatters_switch_at_most_twice_and_exit_clear_of_the_nmac_cylinder_by_parry3d()
 {
    let c = Campaign::from_path(&scenario_path("campaigns/co-flying.toml")).unwrap();
    for id in [17, 42, 71, 92] {
        let latched = fly(&c, id, Arm::Quatvo);
        assert!(
            latched.switches > 2,
            "{id}: the latch switched {} times",
            latched.switches
        );
        // The latch ends some avoidance with the way to the goal blocked.
        assert!(!latched.blocked_exits.is_empty(), "{id}");
        let resumed = fly(&c, id, Arm::QuatvoResume);
        assert!(resumed.switches <= 2, "{id}: {} switches", resumed.switches);
        assert!(resumed.switches >= 1, "{id}: never avoided");
        assert!(
            resumed.blocked_exits.is_empty(),
            "{id}: {:?}",
            resumed.blocked_exits
        );
        assert!(!resumed.entered_nmac && !latched.entered_nmac, "{id}");
    }
}

/// Co-flying encounters closing below 10 m/s (225, 412 and 1487 of
/// `co-flying.toml`) where an end of the avoidance once the goal velocity
/// was clear, while the pair still closed, was followed by a second
/// avoidance 5 s later (4 switches each, 2026-12-24 at 56dc7e6, D54).
/// With the resume logic ending only where the pair opens, by the dot
/// product of the relative position and velocity (or out of range: the
/// only end within d_safe is an opening one), each switches at most
/// twice, ends with the goal-velocity path clear of parry3d's NMAC
/// cylinder, and never enters it.
#[test]
fn slow_co_flying_encounters_end_their_avoidance_only_opening_and_switch_at_most_twice_by_parry3d()
{
    let c = Campaign::from_path(&scenario_path("campaigns/co-flying.toml")).unwrap();
    for id in [225, 412, 1487] {
        let latched = fly(&c, id, Arm::Quatvo);
        assert!(latched.switches > 2, "{id}: {}", latched.switches);
        assert_resumed_clean(id, &fly(&c, id, Arm::QuatvoResume));
    }
}

/// A resuming flight of encounter `id` that switches once or twice, ends
/// its avoidance only opening and with the goal-velocity path clear of
/// the NMAC cylinder, and never enters it.
fn assert_resumed_clean(id: u64, resumed: &Watch) {
    assert!(
        (1..=2).contains(&resumed.switches),
        "{id}: {} switches",
        resumed.switches
    );
    assert!(
        resumed.closing_exits.is_empty(),
        "{id}: {:?}",
        resumed.closing_exits
    );
    assert!(
        resumed.blocked_exits.is_empty(),
        "{id}: {:?}",
        resumed.blocked_exits
    );
    assert!(
        !resumed.entered_nmac,
        "{id}: NMAC at {:?} s",
        resumed.first_nmac_s
    );
}

/// The failures left on `co-flying.toml` (2026-12-24 at a1b2dc1, 10⁴
/// encounters) all come after the UAV would have reached its goal 3 km
/// out: encounter 3441 enters the NMAC cylinder with either mode logic,
/// and 7776 switches 4 times with the resume logic, each after the time
/// the unequipped UAV arrives. (4613 switched 4 times too, until the step
/// back turned heading and flight-path angle together, D56: it now
/// resumes cleanly at the 3 km goal as well.) The same draws (equal, field by
/// field) on `co-flying-long.toml`, whose goal lies 8 km out, past the
/// encounter: with the resume logic each switches once or twice, ends
/// its avoidance only where the pair opens (the dot product) and with the
/// goal-velocity path clear of parry3d's NMAC cylinder, and never enters
/// the cylinder (by hand on the flown states).
#[test]
fn co_flying_failures_at_the_3_km_goal_fly_clear_with_the_goal_past_the_encounter_by_parry3d() {
    let near = Campaign::from_path(&scenario_path("campaigns/co-flying.toml")).unwrap();
    let far = Campaign::from_path(&scenario_path("campaigns/co-flying-long.toml")).unwrap();
    let (_, now_clean, _) = fly_for(&near, 4613, Arm::QuatvoResume, 150.0);
    assert_resumed_clean(4613, &now_clean);
    for id in [3441, 7776] {
        let (_, _, arrival_s) = fly_for(&near, id, Arm::None, 150.0);
        let arrival_s = arrival_s.expect("the unequipped UAV reaches the 3 km goal");
        let (d_near, near_resumed, _) = fly_for(&near, id, Arm::QuatvoResume, 150.0);
        let failed_at = match near_resumed.first_nmac_s {
            Some(t) => t,
            None => {
                assert!(near_resumed.switches > 2, "{id}: {}", near_resumed.switches);
                near_resumed.switch_times_s[2]
            }
        };
        assert!(
            failed_at > arrival_s,
            "{id}: failed at {failed_at} s, arrival {arrival_s} s"
        );
        let (d_far, resumed, _) = fly_for(&far, id, Arm::QuatvoResume, 250.0);
        assert_eq!(d_near, d_far, "{id}: the two sets draw the same encounter");
        assert_resumed_clean(id, &resumed);
    }
}
