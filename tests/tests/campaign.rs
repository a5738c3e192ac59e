//! Campaigns: the generator places each intruder where it was drawn (the
//! unequipped arm's measured miss distances against the drawn ones), the
//! early end leaves the minimum separation unchanged, and the rows do not
//! depend on the thread count or the split of the encounters.

use crate::common::scenario_path;
use quatvo_campaign::encounter::{Base, fly, place};
use quatvo_campaign::{Arm, Campaign, fly_range};

fn example() -> Campaign {
    Campaign::from_path(&scenario_path("campaigns/example.toml")).unwrap()
}

/// The primer's test of a generator: flown without avoidance, each
/// encounter's horizontal closest approach is the drawn horizontal miss,
/// and the vertical separation there (signed: the intruder above or
/// below) the drawn vertical miss, within 1 m (the unequipped ownship
/// flies almost straight near the CPA), in still air and in an 8 m/s
/// crosswind, where the unequipped track is not the still-air one: the
/// intruder is placed against the track as flown.
#[test]
fn the_unequipped_arm_meets_the_drawn_miss_distances_within_1_m() {
    let c = example();
    let still = Base::from_path(&c.base_path).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(&c.base_path).unwrap();
    let windy = dir.path().join("windy.toml");
    std::fs::write(
        &windy,
        format!("{text}\n[wind]\nsteady_n_m_s = [0.0, 8.0, 0.0]\n"),
    )
    .unwrap();
    let windy = Base::from_path(&windy).unwrap();
    for (air, base) in [("still", &still), ("crosswind", &windy)] {
        for i in 0..20 {
            let d = c.draw(i).unwrap();
            let intruder = place(base, &d).unwrap();
            let o = fly(base, Arm::None, &d, &intruder, false).unwrap();
            let at = crate::common::assert_meets_draw(&format!("{air} {i}"), &d, &o);
            // Exact placement leaves only the sampling of the minimum: the
            // plant steps fall at most w·dt/2 along the relative track from
            // the CPA (w ≤ 40 m/s + the intruder's speed), so the measured
            // miss is at least the drawn one and at most √(h² + (w·dt/2)²).
            // Before, the placement held the sample before t_c and was up
            // to V·dt = 0.4 m off either way.
            let (h, dt) = (d.horizontal_miss_m, base.raw.time.plant_step_s);
            let half = 0.5 * (40.0 + d.intruder_speed_m_s) * dt;
            let over = o.min_horizontal_m - h;
            assert!(
                over >= -1e-6 && over <= h.hypot(half) - h + 1e-6,
                "{at}: {over}"
            );
            let drawn_3d = d.horizontal_miss_m.hypot(d.vertical_miss_m);
            assert!(o.min_separation_m <= drawn_3d + 1.0, "{at}");
        }
    }
}

/// Ending an encounter once every intruder is past, opening and beyond
/// d_safe does not change the minimum separation: the same encounters
/// flown to the destination give the same figure, bit for bit.
#[test]
fn the_early_end_leaves_the_minimum_separation_unchanged() {
    let c = example();
    let base = Base::from_path(&c.base_path).unwrap();
    let mut shortened = 0;
    for i in 0..8 {
        let d = c.draw(i).unwrap();
        let intruder = place(&base, &d).unwrap();
        for arm in [Arm::None, Arm::Quatvo, Arm::Fixed(45f64.to_radians())] {
            let early = fly(&base, arm, &d, &intruder, true).unwrap();
            let full = fly(&base, arm, &d, &intruder, false).unwrap();
            assert_eq!(
                early.min_separation_m, full.min_separation_m,
                "encounter {i} {arm:?}"
            );
            assert!(early.end_time_s <= full.end_time_s);
            if early.end_time_s < full.end_time_s {
                shortened += 1;
            }
        }
    }
    // The rule did end encounters early (the check is not vacuous).
    assert!(shortened >= 12, "{shortened} of 24 ended early");
}

/// One thread or two, one range or two: the same rows.
#[test]
fn regress_rows_are_the_same_for_any_thread_count_and_split() {
    let c = example();
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| fly_range(&c, 0..6, &|| {}).unwrap());
    let two = pool(2).install(|| fly_range(&c, 0..6, &|| {}).unwrap());
    assert_eq!(one, two);
    let mut split = pool(2).install(|| fly_range(&c, 0..2, &|| {}).unwrap());
    split.extend(pool(2).install(|| fly_range(&c, 2..6, &|| {}).unwrap()));
    assert_eq!(one, split);
    assert_eq!(one.len(), 6 * c.arms.len());
}

#[test]
fn bad_campaign_files_name_the_key() {
    let text = std::fs::read_to_string(scenario_path("campaigns/example.toml")).unwrap();
    let cases = [
        ("encounters = 200", "encounters = 0", "`encounters`"),
        (
            "arms = [\"none\", \"quatvo\", \"paper\", \"fixed:45\", \"orca\", \"orca-plain\", \"tcas-like\", \"mvp\"]",
            "arms = [\"quatvo\"]",
            "`arms`",
        ),
        (
            "arms = [\"none\", \"quatvo\", \"paper\", \"fixed:45\", \"orca\", \"orca-plain\", \"tcas-like\", \"mvp\"]",
            "arms = [\"none\", \"fixed:x\"]",
            "`arms[1]`",
        ),
        (
            "arms = [\"none\", \"quatvo\", \"paper\", \"fixed:45\", \"orca\", \"orca-plain\", \"tcas-like\", \"mvp\"]",
            "arms = [\"none\", \"none\"]",
            "`arms[1]`",
        ),
        (
            "horizontal_miss_m = [0.0, 200.0]",
            "horizontal_miss_m = [200.0, 0.0]",
            "`geometry.horizontal_miss_m`",
        ),
        (
            "intruder_speed_m_s = [20.0, 80.0]",
            "intruder_speed_m_s = nan",
            "`geometry.intruder_speed_m_s`",
        ),
        ("seed = 1", "seed = -1", "seed"),
    ];
    for (from, to, needle) in cases {
        assert!(text.contains(from), "{from}");
        let e = Campaign::from_toml_str(&text.replacen(from, to, 1), "bad.toml", None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(needle) && e.contains("bad.toml"),
            "`{needle}` not in: {e}"
        );
    }
}

/// The campaign base's 10 ms plant step against the 1 ms of the example
/// it copies: on the same encounters and arms, the minimum separation
/// agrees within 0.5 m (RK4's error at 10 ms is far below the ZOH of the
/// 10 ms control period both share).
#[test]
fn the_campaign_bases_plant_step_keeps_the_separations() {
    let c = example();
    let coarse = Base::from_path(&c.base_path).unwrap();
    assert_eq!(coarse.raw.time.plant_step_s, 0.01);
    let mut fine = coarse.clone();
    fine.raw.time.plant_step_s = 0.001;
    for i in 0..6 {
        let d = c.draw(i).unwrap();
        let intruder = place(&fine, &d).unwrap();
        for arm in [Arm::None, Arm::Quatvo] {
            let a = fly(&coarse, arm, &d, &intruder, true).unwrap();
            let b = fly(&fine, arm, &d, &intruder, true).unwrap();
            let diff = (a.min_separation_m - b.min_separation_m).abs();
            assert!(diff < 0.5, "encounter {i} {arm:?}: {diff} m");
            assert_eq!(a.los, b.los);
        }
    }
}

/// The campaign's shortcut, placing the intruder and flying the `none` arm
/// in one simulation, gives what placing and flying it apart give, bit for
/// bit: the same intruder and the same outcome.
#[test]
fn regress_placing_and_flying_none_at_once_is_the_same_as_apart() {
    let c = example();
    let base = Base::from_path(&c.base_path).unwrap();
    for i in 0..20 {
        let d = c.draw(i).unwrap();
        let intruder = place(&base, &d).unwrap();
        let apart = fly(&base, Arm::None, &d, &intruder, true).unwrap();
        let at_once = quatvo_campaign::encounter::place_and_fly_none(&base, &d).unwrap();
        if quatvo_campaign::encounter::starts_inside(&base, &intruder) {
            assert!(
                at_once.is_none(),
                "encounter {i}: refused before it is flown"
            );
            continue;
        }
        let (placed, at_once) = at_once.unwrap();
        assert_eq!(placed, intruder, "encounter {i}");
        assert_eq!(at_once, apart, "encounter {i}");
    }
}

/// The redraw rule, against the oracle of the initial geometry itself: a
/// short-warning set (1–8 s to the CPA, so many draws start inside
/// d_safe = 500 m) flies only encounters that start more than d_safe from
/// the ownship, each a later draw of the encounter's own stream (the
/// same for any range split), and summary.json counts the refused draws.
#[test]
fn encounters_that_start_within_the_alerting_range_are_drawn_again() {
    let text = std::fs::read_to_string(scenario_path("campaigns/example.toml")).unwrap();
    let text = text.replacen(
        "time_to_cpa_s = [20.0, 40.0]",
        "time_to_cpa_s = [1.0, 8.0]",
        1,
    );
    let dir = scenario_path("campaigns");
    let mut c = Campaign::from_toml_str(&text, "short.toml", Some(&dir)).unwrap();
    c.file.arms = vec!["none".into()];
    c.arms = vec![Arm::None];
    let base = Base::from_path(&c.base_path).unwrap();
    let rows = fly_range(&c, 0..12, &|| {}).unwrap();
    let redrawn: Vec<u32> = rows.iter().map(|r| r.draw.redraws).collect();
    assert!(
        redrawn.iter().any(|&k| k > 0),
        "{redrawn:?}: the rule is exercised"
    );
    for r in &rows {
        let first = c.draw(r.draw.index).unwrap();
        let intruder = place(&base, &r.draw).unwrap();
        let p0 = glam::DVec3::from_array(intruder[0].position_n_m.unwrap());
        let own = glam::DVec3::from_array(base.raw.aircraft.position_n_m);
        assert!(
            own.distance(p0) > 500.0,
            "encounter {} starts inside",
            r.draw.index
        );
        if r.draw.redraws == 0 {
            assert_eq!(r.draw, first);
        } else {
            let refused = place(&base, &first).unwrap();
            let p = glam::DVec3::from_array(refused[0].position_n_m.unwrap());
            assert!(
                own.distance(p) <= 500.0,
                "the first draw was refused for a reason"
            );
        }
    }
    let split: Vec<_> = [0..5, 5..12]
        .into_iter()
        .flat_map(|r| fly_range(&c, r, &|| {}).unwrap())
        .collect();
    assert_eq!(rows, split);
    let p = quatvo_campaign::Provenance::from_inputs(Vec::new(), 12);
    let s = quatvo_campaign::summarise(&c, &p, &rows);
    assert_eq!(
        s.redrawn,
        redrawn.iter().map(|&k| u64::from(k)).sum::<u64>()
    );
}

/// The provenance of a campaign (summary.json, shard.json, runs.parquet,
/// the resume key) is SHA-256 of its inputs: the same files in two folders
/// at different paths give the same digest, and editing the aircraft file
/// the base names (one byte more) changes it and is named. The oracle for
/// the hash itself is the published SHA-256 test vector of "abc".
#[test]
fn the_digest_covers_every_input_and_no_path() {
    let root = scenario_path("campaigns");
    let aircraft = std::fs::read_to_string(scenario_path("aircraft/aerosonde.toml")).unwrap();
    let folder = |tag: &str, aircraft: &str| {
        let dir = tempfile::Builder::new().prefix(tag).tempdir().unwrap();
        std::fs::copy(root.join("example.toml"), dir.path().join("example.toml")).unwrap();
        let base = std::fs::read_to_string(root.join("base-head-on.toml")).unwrap();
        let base = base.replacen("model = \"paper-uav\"", "model = \"plane.toml\"", 1);
        std::fs::write(dir.path().join("base-head-on.toml"), base).unwrap();
        std::fs::write(dir.path().join("plane.toml"), aircraft).unwrap();
        dir
    };
    let provenance = |dir: &tempfile::TempDir| {
        let (c, _, _) =
            quatvo_campaign::shard::load(&dir.path().join("example.toml"), None).unwrap();
        c.provenance.unwrap()
    };
    let (a, b) = (folder("one", &aircraft), folder("other-path", &aircraft));
    let (pa, pb) = (provenance(&a), provenance(&b));
    assert_eq!(pa, pb, "the same files at two paths");
    let roles: Vec<&str> = pa.inputs.iter().map(|f| f.role.as_str()).collect();
    assert_eq!(roles, ["campaign", "base", "aircraft"]);
    let edited = folder("edited", &format!("{aircraft}\n"));
    let pe = provenance(&edited);
    assert_ne!(pa.digest, pe.digest);
    let why = pa.difference(&pe).unwrap();
    assert!(why.contains("aircraft file `plane.toml` differs"), "{why}");
    // The published SHA-256 test vector (FIPS 180-2, appendix B.1).
    let vector = quatvo_campaign::provenance::sha256_hex(b"abc");
    assert_eq!(
        vector,
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    );
}

/// The early end against the oracle of flying each encounter to its end,
/// on a set chosen to stress it: slow intruders (15–30 m/s) within ±40° of
/// the ownship's course (overtaking and overtaken, closing at a few m/s),
/// 25–60 s to the CPA, so the ownship is often still turning, or past its
/// goal and turning back, when the range opens. Before: an encounter of
/// this kind ended at 79.3 s with the ownship turning back, and flown to
/// the end it alerted again (4 mode switches, not 2; 161.5 m, not
/// 182.7 m). And, until the end waited to be clear of well clear for good,
/// it cut the time in loss of well clear short (encounter 0 of this set:
/// 69.6 s of LoWC, not 74.9). These pairs stay within DTHR, so the end
/// rarely comes early on them; the example's own set, where it does, is
/// flown too. Every figure the early end keeps must be the full flight's.
#[test]
fn the_early_end_keeps_every_figure_of_the_full_flight_on_slow_overtaking_encounters() {
    let text = std::fs::read_to_string(scenario_path("campaigns/example.toml")).unwrap();
    let slow = text
        .replacen(
            "time_to_cpa_s = [20.0, 40.0]",
            "time_to_cpa_s = [25.0, 60.0]",
            1,
        )
        .replacen(
            "approach_angle_deg = [0.0, 360.0]",
            "approach_angle_deg = [-40.0, 40.0]",
            1,
        )
        .replacen(
            "intruder_speed_m_s = [20.0, 80.0]",
            "intruder_speed_m_s = [15.0, 30.0]",
            1,
        );
    let dir = scenario_path("campaigns");
    let slow = Campaign::from_toml_str(&slow, "slow.toml", Some(&dir)).unwrap();
    assert_eq!(
        slow.file.geometry.as_ref().unwrap().intruder_speed_m_s,
        quatvo_campaign::Span::Uniform([15.0, 30.0])
    );
    let base = Base::from_path(&slow.base_path).unwrap();
    let (mut shortened, mut flown) = (0, 0);
    for (c, n) in [(&slow, 60), (&example(), 20)] {
        for i in 0..n {
            let d = c.draw(i).unwrap();
            let intruder = place(&base, &d).unwrap();
            for arm in [Arm::None, Arm::Quatvo, Arm::Fixed(45f64.to_radians())] {
                let early = fly(&base, arm, &d, &intruder, true).unwrap();
                let full = fly(&base, arm, &d, &intruder, false).unwrap();
                let at = format!(
                    "{} encounter {i} {arm:?}: ended {:.1} of {:.1} s",
                    c.file.name, early.end_time_s, full.end_time_s
                );
                assert_eq!(early.min_separation_m, full.min_separation_m, "{at}");
                assert_eq!(early.los, full.los, "{at}");
                assert_eq!(early.alert, full.alert, "{at}");
                assert_eq!(early.mode_switches, full.mode_switches, "{at}");
                assert_eq!(early.min_horizontal_m, full.min_horizontal_m, "{at}");
                assert_eq!(early.nmac, full.nmac, "{at}");
                assert_eq!(early.lowc, full.lowc, "{at}");
                assert_eq!(early.lowc_time_s, full.lowc_time_s, "{at}");
                shortened += usize::from(early.end_time_s < full.end_time_s);
                flown += 1;
            }
        }
    }
    assert!(shortened >= 30, "{shortened} of {flown} ended early");
}

/// The `paper` arm flies the paper's method as its own files state it:
/// every avoidance and guidance choice of `scenarios/paper/sim1.toml` (the
/// range gate alone, the instantaneous VO, skid-to-turn with the paper's
/// e-frame, one obstacle at a time, the four planes updated), on the
/// campaign's encounters.
#[test]
fn the_paper_arm_takes_the_papers_own_choices() {
    let c = example();
    let base = Base::from_path(&c.base_path).unwrap();
    let d = c.draw(0).unwrap();
    let arm = base.scenario(Arm::parse("paper").unwrap(), &d, &[]);
    let paper = crate::common::load_raw("paper/sim1.toml");
    let (a, p) = (&arm.avoidance, &paper.avoidance);
    assert_eq!(a.lookahead_time_s, p.lookahead_time_s);
    assert_eq!(a.kinodynamic, p.kinodynamic);
    assert_eq!(a.decision, p.decision);
    assert_eq!(a.plane_mode, p.plane_mode);
    assert_eq!(a.planes_deg, p.planes_deg);
    assert_eq!(arm.guidance.bank_to_turn, paper.guidance.bank_to_turn);
    assert_eq!(
        arm.guidance.destination_frame,
        paper.guidance.destination_frame
    );
    assert!(a.enabled);
}

/// The `mvp` arm flies BlueSky's resolution (its law is held to BlueSky
/// itself by python/tests/test_mvp_bluesky.py): on the example's first 40
/// encounters it loses separation less often than the unequipped ownship,
/// and wherever it keeps the sphere the unequipped one did not, it is by
/// turning away (a larger horizontal miss).
#[test]
fn the_mvp_arm_resolves_what_the_unequipped_ownship_loses() {
    let c = example();
    let base = Base::from_path(&c.base_path).unwrap();
    let mvp = Arm::parse("mvp").unwrap();
    let (mut lost_none, mut lost_mvp) = (0, 0);
    for i in 0..40 {
        let d = c.draw(i).unwrap();
        let intruder = place(&base, &d).unwrap();
        let none = fly(&base, Arm::None, &d, &intruder, true).unwrap();
        let with = fly(&base, mvp, &d, &intruder, true).unwrap();
        lost_none += usize::from(none.los);
        lost_mvp += usize::from(with.los);
        if none.los && !with.los {
            assert!(
                with.min_horizontal_m > none.min_horizontal_m,
                "encounter {i}"
            );
        }
    }
    assert!(lost_mvp < lost_none, "mvp {lost_mvp}, none {lost_none}");
}

/// What a campaign flies is what its digest is of. Its base and the files
/// the base names are read once, when it is loaded: an aircraft file
/// edited afterwards (here made unreadable as TOML) changes no encounter
/// flown from the loaded base, and flying a loaded campaign after its base
/// or its aircraft file changed is refused, naming the file. Before, the
/// base was read again for the digest and every encounter read the
/// aircraft file again.
#[test]
fn a_campaign_flies_the_inputs_it_digested_or_refuses() {
    let root = scenario_path("campaigns");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("example.toml");
    std::fs::copy(root.join("example.toml"), &file).unwrap();
    let base_text = std::fs::read_to_string(root.join("base-head-on.toml"))
        .unwrap()
        .replacen("model = \"paper-uav\"", "model = \"plane.toml\"", 1);
    let base_file = dir.path().join("base-head-on.toml");
    std::fs::write(&base_file, &base_text).unwrap();
    let plane = std::fs::read_to_string(scenario_path("aircraft/paper-uav.toml")).unwrap();
    let plane_file = dir.path().join("plane.toml");
    std::fs::write(&plane_file, &plane).unwrap();
    let (mut c, _, _) = quatvo_campaign::shard::load(&file, Some(2)).unwrap();
    c.arms = vec![Arm::None, Arm::Quatvo];
    c.file.arms = vec!["none".into(), "quatvo".into()];
    let whole = fly_range(&c, 0..2, &|| {}).unwrap();
    // Frozen: the loaded base flies without reading the file again.
    let base = Base::from_path(&base_file).unwrap();
    std::fs::write(&plane_file, "not = [toml").unwrap();
    let intruder = place(&base, &whole[0].draw).unwrap();
    let again = fly(&base, Arm::Quatvo, &whole[1].draw, &intruder, true).unwrap();
    assert_eq!(again, whole[1].outcome);
    // A loaded campaign whose aircraft file changed is refused, broken or
    // not…
    let e = fly_range(&c, 0..2, &|| {}).unwrap_err().to_string();
    assert!(e.contains("plane.toml"), "{e}");
    std::fs::write(&plane_file, format!("{plane}\n# edited\n")).unwrap();
    let e = fly_range(&c, 0..2, &|| {}).unwrap_err().to_string();
    assert!(e.contains("aircraft file `plane.toml` changed"), "{e}");
    // …and one whose base changed.
    std::fs::write(&plane_file, &plane).unwrap();
    assert_eq!(fly_range(&c, 0..2, &|| {}).unwrap(), whole, "restored");
    let edited = base_text.replacen("protected_radius_m = 100.0", "protected_radius_m = 90.0", 1);
    assert_ne!(edited, base_text);
    std::fs::write(&base_file, edited).unwrap();
    let e = fly_range(&c, 0..2, &|| {}).unwrap_err().to_string();
    assert!(e.contains("base file `base-head-on.toml` changed"), "{e}");
}

/// The arms that differ only in how they avoid share one flight up to the
/// first alert and branch there (`quatvo_campaign::branch`). The oracle is
/// each arm flown alone from the start (`fly`): on encounters of the
/// example (still air), windy (gusts from a seeded stream) and
/// fast-intruders (noisy, late sensing from a seeded stream) campaigns,
/// every arm's outcome is the same, bit for bit, and both kinds of
/// encounter occur (ones that alert and branch, ones that never alert).
#[test]
fn arms_branched_at_the_first_alert_are_the_arms_flown_alone_bit_for_bit() {
    let (mut alerted, mut quiet) = (0, 0);
    for file in [
        "campaigns/example.toml",
        "campaigns/windy.toml",
        "campaigns/fast-intruders.toml",
    ] {
        let c = Campaign::from_path(&scenario_path(file)).unwrap();
        let base = Base::from_path(&c.base_path).unwrap();
        let rows = fly_range(&c, 0..12, &|| {}).unwrap();
        for r in rows.iter().filter(|r| r.arm != "none") {
            let arm = Arm::parse(&r.arm).unwrap();
            let intruder = place(&base, &r.draw).unwrap();
            let alone = fly(&base, arm, &r.draw, &intruder, true).unwrap();
            assert_eq!(
                format!("{:?}", r.outcome),
                format!("{alone:?}"),
                "{file} encounter {} arm {}",
                r.draw.index,
                r.arm
            );
            if r.arm == "quatvo" {
                *(if r.outcome.alert {
                    &mut alerted
                } else {
                    &mut quiet
                }) += 1;
            }
        }
    }
    assert!(
        alerted >= 10 && quiet >= 1,
        "{alerted} alerted, {quiet} quiet"
    );
}

/// An arm that changes what the base can fly is checked before any
/// encounter: `quatvo-well-clear` over a base with a `separation.tcoa_s`
/// (which its VO has no term for) is refused with that key named, while
/// the same base flies the other arms.
#[test]
fn an_arm_the_base_cannot_fly_is_refused_before_any_encounter() {
    let dir = tempfile::tempdir().unwrap();
    let src = scenario_path("campaigns");
    let base = std::fs::read_to_string(src.join("base-head-on.toml")).unwrap();
    std::fs::write(
        dir.path().join("base-head-on.toml"),
        base + "\n[separation]\ntcoa_s = 10.0\n",
    )
    .unwrap();
    let text = std::fs::read_to_string(src.join("example.toml")).unwrap();
    let with_arms = |arms: &str| {
        let t = text.replacen(
            "arms = [\"none\", \"quatvo\", \"paper\", \"fixed:45\", \"orca\", \"orca-plain\", \"tcas-like\", \"mvp\"]",
            arms,
            1,
        );
        let path = dir.path().join("c.toml");
        std::fs::write(&path, t).unwrap();
        quatvo_campaign::shard::load(&path, Some(2))
    };
    let e = with_arms("arms = [\"none\", \"quatvo-well-clear\"]")
        .unwrap_err()
        .to_string();
    assert!(e.contains("separation.tcoa_s"), "{e}");
    assert!(with_arms("arms = [\"none\", \"quatvo\"]").is_ok());
}
