//! Manoeuvring and several intruders in a campaign (issue 22 §3 c, d).
//! The oracles are kinematic: an intruder that manoeuvres is at its CPA
//! time exactly where and as fast as the same draw without the manoeuvre
//! (a constant-velocity line, `p0 + v·t`), it turns at a constant rate
//! through the drawn angle ω·D over the drawn D, and it flies straight
//! before; a draw of several intruders places each against the unequipped
//! ownship at its own drawn miss distances.

use crate::common::scenario_path;
use glam::DVec3;
use quatvo_campaign::draw::Manoeuvre;
use quatvo_campaign::encounter::{Base, fly, place};
use quatvo_campaign::{Arm, Campaign};
use quatvo_io::scenario::ObstacleSection;
use quatvo_sim::{Motion, ObstacleTrack};

fn track(o: &ObstacleSection) -> ObstacleTrack {
    let motion = match (&o.waypoints_s_m, o.position_n_m, o.velocity_n_m_s) {
        (Some(w), _, _) => Motion::Waypoints {
            samples: w.clone(),
            turn_rate_rad_s: o.turn_rate_deg_s.map(f64::to_radians),
        },
        (None, Some(p), Some(v)) => Motion::Constant {
            p0_n: DVec3::from_array(p),
            v_n: DVec3::from_array(v),
        },
        _ => panic!("not a placed intruder: {o:?}"),
    };
    ObstacleTrack::on_path(motion, None).unwrap()
}

/// The speed before the manoeuvre.
fn early_speed(path: &ObstacleTrack, t_c: f64, before: f64) -> f64 {
    path.at(t_c - before - 0.5).v_n.length()
}

fn course(v: DVec3) -> f64 {
    v.y.atan2(v.x)
}

/// The angle from `a` to `b`, wrapped to (−π, π].
fn turned(a: f64, b: f64) -> f64 {
    let d = (b - a).rem_euclid(std::f64::consts::TAU);
    if d > std::f64::consts::PI {
        d - std::f64::consts::TAU
    } else {
        d
    }
}

#[test]
fn a_manoeuvring_intruder_meets_the_drawn_cpa_after_a_constant_rate_turn() {
    let c = Campaign::from_path(&scenario_path("campaigns/example.toml")).unwrap();
    let base = Base::from_path(&c.base_path).unwrap();
    let mut checked = 0;
    for i in 0..30 {
        let straight = c.draw(i).unwrap();
        // 1.5–4.5 °/s either way for 8–20 s, with and without a climb
        // change; every third draw turns no more than a degree in all.
        let rate = (1.5 + 0.1 * i as f64).to_radians() * if i % 2 == 0 { 1.0 } else { -1.0 };
        let before = (8.0 + 0.4 * i as f64).min(straight.time_to_cpa_s);
        let climb_change = [0.0, 3.0, -2.0][i as usize % 3];
        let m = Manoeuvre {
            turn_rate_rad_s: if i % 3 == 2 { 0.001 } else { rate },
            climb_change_m_s: climb_change,
            before_cpa_s: before,
        };
        let turning = quatvo_campaign::Draw {
            manoeuvre: m,
            ..straight
        };
        let (a, b) = (
            place(&base, &straight).unwrap(),
            place(&base, &turning).unwrap(),
        );
        assert!(a[0].waypoints_s_m.is_none());
        let (line, path) = (track(&a[0]), track(&b[0]));
        let t_c = straight.time_to_cpa_s;
        let (at, want) = (path.at(t_c), line.at(t_c));
        assert!(
            at.p_n.distance(want.p_n) < 1e-6,
            "{i}: {} m off at the CPA",
            at.p_n.distance(want.p_n)
        );
        // The arc is flown at the speed before (a fly-by's), so with a
        // climb change the speed steps to the drawn one as the arc ends.
        let after = path.at(t_c + 1e-6).v_n;
        assert!(after.distance(want.v_n) < 1e-9, "{i}: velocity at the CPA");
        let end_of_arc = path.at(t_c - 1e-3).v_n.length();
        assert!(
            (end_of_arc - early_speed(&path, t_c, before)).abs() < 1e-9,
            "{i}: arc speed"
        );
        // After the CPA it flies on as the straight intruder does.
        assert!(path.at(t_c + 30.0).p_n.distance(line.at(t_c + 30.0).p_n) < 1e-6);
        // Before the manoeuvre: straight, at the course ω·D back and the
        // climb Δc lower.
        let early = path.at(t_c - before - 0.5).v_n;
        assert!(
            early.distance(path.at(0.0).v_n) < 1e-9,
            "{i}: straight before"
        );
        let back = turned(course(early), course(want.v_n));
        assert!(
            (back - m.turn_rate_rad_s * before).abs() < 1e-9,
            "{i}: turned {back}"
        );
        assert!(
            (-early.z - (-want.v_n.z - climb_change)).abs() < 1e-9,
            "{i}: climb before"
        );
        // Through the turn (level: no climb change), the course changes
        // at the drawn rate.
        if climb_change == 0.0 {
            let mid = path.at(t_c - 0.5 * before).v_n;
            let half = turned(course(mid), course(want.v_n));
            assert!(
                (half - 0.5 * m.turn_rate_rad_s * before).abs() < 1e-6,
                "{i}: {half}"
            );
            assert!(
                (mid.length() - want.v_n.length()).abs() < 1e-9,
                "{i}: speed"
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 30);
}

/// Several intruders: each is placed against the unequipped ownship at its
/// own drawn horizontal miss; flown without avoidance, the closest of them
/// sets the encounter's minimum (within the 1 m of the one-intruder test).
#[test]
fn each_of_several_intruders_is_placed_at_its_own_drawn_miss() {
    let c = Campaign::from_path(&scenario_path("campaigns/several.toml")).unwrap();
    let base = Base::from_path(&c.base_path).unwrap();
    let mut counts = [0; 5];
    for i in 0..12 {
        let d = c.draw(i).unwrap();
        let all = d.all_intruders();
        assert_eq!(all.len(), d.intruders as usize);
        counts[all.len()] += 1;
        let placed = place(&base, &d).unwrap();
        assert_eq!(placed.len(), all.len());
        let o = fly(&base, Arm::None, &d, &placed, false).unwrap();
        let closest = all
            .iter()
            .map(|x| x.horizontal_miss_m)
            .fold(f64::INFINITY, f64::min);
        assert!(
            o.min_horizontal_m <= closest + 1.0,
            "{i}: {} > {closest}",
            o.min_horizontal_m
        );
    }
    assert!(counts[2] > 0 && counts[3] > 0, "{counts:?}");
}

/// Each bad manoeuvre or intruder count is refused, naming its key.
#[test]
fn bad_manoeuvres_and_counts_name_their_keys() {
    let path = scenario_path("campaigns/manoeuvring.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let cases = [
        (
            "manoeuvre_before_cpa_s = [5.0, 20.0]",
            "",
            "geometry.manoeuvre_before_cpa_s",
        ),
        (
            "intruder_turn_rate_deg_s = [1.5, 6.0]",
            "intruder_turn_rate_deg_s = [1.5, 11.0]",
            "geometry.intruder_turn_rate_deg_s",
        ),
        (
            "manoeuvre_before_cpa_s = [5.0, 20.0]",
            "manoeuvre_before_cpa_s = [5.0, 30.0]",
            "geometry.intruder_turn_rate_deg_s",
        ),
        (
            "intruder_climb_change_m_s = [-4.0, 4.0]",
            "intruder_climb_change_m_s = [4.0, -4.0]",
            "geometry.intruder_climb_change_m_s",
        ),
        (
            "intruder_climb_m_s = [-5.0, 5.0]",
            "intruder_climb_m_s = [-5.0, 5.0]\nintruders = [2, 5]",
            "geometry.intruders",
        ),
        (
            "intruder_climb_m_s = [-5.0, 5.0]",
            "intruder_climb_m_s = [-5.0, 5.0]\nintruders = 1.5",
            "geometry.intruders",
        ),
    ];
    for (from, to, key) in cases {
        assert!(text.contains(from), "{from}");
        let bad = text.replacen(from, to, 1);
        let e = Campaign::from_toml_str(&bad, "bad.toml", path.parent())
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("`{key}`")), "`{key}` not in: {e}");
    }
}

/// A table's manoeuvre columns give the row's intruder the manoeuvre a
/// drawn one has (the turn rate signed, in °/s), placed the same way; a
/// bad cell names its column.
#[test]
fn a_tables_manoeuvre_columns_are_the_drawn_manoeuvre() {
    let dir = tempfile::tempdir().unwrap();
    for f in std::fs::read_dir(scenario_path("campaigns")).unwrap() {
        let p = f.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
        }
    }
    let campaign = "name = \"t\"\nbase = \"base-head-on.toml\"\nencounters = \"t.csv\"\nseed = 1\narms = [\"none\", \"quatvo\"]\n";
    std::fs::write(dir.path().join("t.toml"), campaign).unwrap();
    let head = "time_to_cpa_s,horizontal_miss_m,vertical_miss_m,approach_angle_deg,intruder_speed_m_s,intruder_climb_m_s,intruder_turn_rate_deg_s,intruder_climb_change_m_s,manoeuvre_before_cpa_s";
    std::fs::write(
        dir.path().join("t.csv"),
        format!("{head}\n30,20,0,90,40,0,-3,1.5,12\n"),
    )
    .unwrap();
    let c = Campaign::from_path(&dir.path().join("t.toml")).unwrap();
    let d = c.draw(0).unwrap();
    let want = Manoeuvre {
        turn_rate_rad_s: (-3.0f64).to_radians(),
        climb_change_m_s: 1.5,
        before_cpa_s: 12.0,
    };
    assert_eq!(d.manoeuvre, want);
    let base = Base::from_path(&c.base_path).unwrap();
    let placed = place(&base, &d).unwrap();
    let path = track(&placed[0]);
    let v = path.at(d.time_to_cpa_s - 12.5).v_n;
    let back = turned(course(v), course(path.at(d.time_to_cpa_s + 1.0).v_n));
    assert!((back - want.turn_rate_rad_s * 12.0).abs() < 1e-9, "{back}");
    std::fs::write(
        dir.path().join("t.csv"),
        format!("{head}\n30,20,0,90,40,0,-30,1.5,12\n"),
    )
    .unwrap();
    let e = Campaign::from_path(&dir.path().join("t.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`intruder_turn_rate_deg_s`") && e.contains("row 1"),
        "{e}"
    );
}
