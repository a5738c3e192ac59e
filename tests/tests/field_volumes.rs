//! The field's volumes in summary.json (`nmac`, `lowc`, `lowc_time_s`)
//! against hand-computed geometry: an unequipped UAV flying north at
//! 40 m/s and an intruder flying south at 40 m/s, passing at a chosen
//! offset at t = 60 s (4.8 km apart at the start, so the loss of well
//! clear begins in flight). The verdicts follow from the offset alone (NMAC:
//! 152.4 m by 30.48 m; well clear: DTHR 1,219.2 m, ZTHR 137.16 m), and
//! the time in loss of well clear from DAIDALUS's definition in closed
//! form: it begins when τ_mod = TTHR (or the range reaches DTHR) while
//! closing, and ends when the range leaves DTHR after the CPA.

use quatvo_io::LoadScenario as _;
use quatvo_io::ScenarioFile;
use quatvo_io::scenario::{AircraftSection, GoalSection, ObstacleSection, UavSection};
use quatvo_sim::{SimConfig, Summary, run};

const CPA_S: f64 = 60.0;
const SPEED_M_S: f64 = 40.0;

/// The pass: the intruder `east_m` to the east and `up_m` above the
/// ownship's track at the CPA, head-on; avoidance off.
fn pass(east_m: f64, up_m: f64) -> Summary {
    fly_pass(east_m, up_m, |s, start| {
        s.obstacles
            .push(ObstacleSection::constant(start, [-SPEED_M_S, 0.0, 0.0]));
    })
}

/// The unequipped ownship flying north at 40 m/s against the intruder that
/// `add` puts at `start`, where flying south at 40 m/s it meets the pass.
fn fly_pass(east_m: f64, up_m: f64, add: impl FnOnce(&mut ScenarioFile, [f64; 3])) -> Summary {
    let mut s = ScenarioFile {
        name: "pass".into(),
        ..ScenarioFile::default()
    };
    s.avoidance.enabled = false;
    s.time.duration_s = 100.0;
    s.goal.position_n_m = [6000.0, 0.0, -100.0];
    s.time.plant_step_s = 0.01;
    add(&mut s, [2.0 * SPEED_M_S * CPA_S, east_m, -100.0 - up_m]);
    run(&SimConfig::from_file(&s, "<test>", None).unwrap())
        .unwrap()
        .summary
}

/// The time in loss of well clear of a straight pass at miss `h` (m) and
/// closing speed `v` (m/s), by DAIDALUS's definition: with the range r(t)
/// along the pass, the horizontal test holds from the first time τ_mod =
/// (D² − r²)/(r·ṙ) ≤ T while closing, or r ≤ D, until r = D on the way out.
fn lowc_time_closed_form(h: f64, v: f64, d: f64, t: f64) -> f64 {
    // Along-track distance x before the CPA: r² = x² + h², r·ṙ = −x·v.
    // τ_mod = T ⟺ x² + h² − d² = T·x·v ⟺ x = (Tv + √(T²v² − 4(h² − d²)))/2.
    let x_in = 0.5 * (t * v + (t * t * v * v - 4.0 * (h * h - d * d)).sqrt());
    let x_out = (d * d - h * h).sqrt();
    (x_in + x_out) / v
}

#[test]
fn nmac_and_well_clear_verdicts_by_hand_computed_geometry() {
    // (east, up): NMAC? LoWC?
    let cases = [
        (100.0, 0.0, true, true),
        (0.0, 20.0, true, true),
        (200.0, 0.0, false, true),
        (0.0, 40.0, false, true),
        (1000.0, 0.0, false, true),
        (1300.0, 0.0, false, false),
        (0.0, 150.0, false, false),
    ];
    for (east, up, nmac, lowc) in cases {
        let s = pass(east, up);
        assert_eq!(
            (s.nmac, s.lowc),
            (nmac, lowc),
            "{east} m east, {up} m up: {s:?}"
        );
        assert_eq!(s.lowc, s.first_lowc_time_s.is_some());
    }
}

#[test]
fn the_time_in_loss_of_well_clear_matches_daidaluss_definition_in_closed_form() {
    for east in [0.0, 600.0, 1000.0] {
        let s = pass(east, 0.0);
        let expected = lowc_time_closed_form(east, 2.0 * SPEED_M_S, 1219.2, 35.0);
        // The run counts whole 10 ms plant steps: one step at each end.
        assert!(
            (s.lowc_time_s - expected).abs() < 0.02,
            "{east} m: {} s against {expected} s",
            s.lowc_time_s
        );
    }
}

/// The pass of [`pass`] with the intruder a second UAV instead of an
/// obstacle: flying south at the same speed from the same start, to a goal
/// past the ownship's start; avoidance off for both.
fn uav_pass(east_m: f64, up_m: f64) -> Summary {
    fly_pass(east_m, up_m, |s, start| {
        let uav = UavSection {
            name: "intruder".into(),
            aircraft: AircraftSection {
                position_n_m: start,
                // Scalar first: 180° about down, so its nose points south.
                attitude: [0.0, 0.0, 0.0, 1.0],
                ..s.aircraft.clone()
            },
            goal: GoalSection {
                position_n_m: [start[0] - 6000.0, start[1], start[2]],
                ..s.goal.clone()
            },
        };
        s.uavs.push(uav);
    })
}

/// Each UAV of a pair is scored against the other, once per pair
/// (`Metrics`): both UAVs' lines carry the by-hand verdicts of the
/// obstacle test above and the closed-form time in loss of well clear,
/// the same for both to the bit (the pair's tests are symmetric).
#[test]
fn both_uavs_of_a_pass_get_the_by_hand_verdicts_and_the_closed_form_time() {
    let cases = [
        (100.0, 0.0, true, true),
        (0.0, 40.0, false, true),
        (1000.0, 0.0, false, true),
        (1300.0, 0.0, false, false),
    ];
    for (east, up, nmac, lowc) in cases {
        let s = uav_pass(east, up);
        assert_eq!(s.uavs.len(), 2);
        for u in &s.uavs {
            assert_eq!((u.nmac, u.lowc), (nmac, lowc), "{east} m, {up} m: {u:?}");
        }
        let (a, b) = (&s.uavs[0], &s.uavs[1]);
        assert_eq!(a.lowc_time_s.to_bits(), b.lowc_time_s.to_bits());
        if up == 0.0 && lowc {
            let expected = lowc_time_closed_form(east, 2.0 * SPEED_M_S, 1219.2, 35.0);
            assert!(
                (a.lowc_time_s - expected).abs() < 0.02,
                "{east} m: {} s against {expected} s",
                a.lowc_time_s
            );
        }
    }
}

/// A bad threshold is refused with its key named, not flown.
#[test]
fn a_bad_separation_threshold_is_named() {
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/examples/head-on.toml"),
    )
    .unwrap();
    for (line, key) in [
        ("dthr_m = -5.0", "separation.dthr_m"),
        ("nmac_vertical_m = nan", "separation.nmac_vertical_m"),
        ("tau_mod_s = -1.0", "separation.tau_mod_s"),
        ("dthr_m = 1e308", "separation.dthr_m"),
        ("tcoa_s = 1e9", "separation.tcoa_s"),
    ] {
        let text = format!("{base}\n[separation]\n{line}\n");
        let e = SimConfig::from_toml_str(&text, "bad.toml", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("`{key}`")), "{line}: {e}");
    }
}
