//! `cargo xtask safety`: head-on and crossing encounters over closing speed
//! (40–200 m/s), each flown with the paper's detection (the range gate
//! d_safe = 500 m alone, the instantaneous VO), with the kinodynamic VO
//! behind the same gate, and with quatvo's defaults (a 25 s look-ahead and
//! the kinodynamic VO), giving the minimum separation and the physical
//! limit (`avoidable`, with its margin). It rewrites the table of
//! docs/safety.md between its `closing:begin` and `closing:end` marks, and
//! fails if a run with quatvo's defaults that the limit calls avoidable
//! ends in a conflict (the other two settings are reported, not required).

use quatvo_io::LoadScenario as _;
use quatvo_io::ScenarioFile;
use quatvo_io::scenario::ObstacleSection;
use quatvo_sim::{SimConfig, Summary, run};
use std::path::Path;

/// The ownship's speed, m/s (north, level).
const OWN_SPEED_M_S: f64 = 40.0;
/// Time of the collision if nothing is done, s.
const COLLISION_S: f64 = 60.0;

/// The encounter: an intruder placed to hit the ownship (zero miss) at
/// [`COLLISION_S`], head-on or crossing from the east at 90°, with the
/// closing speed `closing_m_s`.
/// One detection setting: its name, the look-ahead time (s) and whether the
/// VO is kinodynamic.
/// A setting: its label, the look-ahead (s), the kinodynamic VO, banked
/// turns.
type Detection = (&'static str, f64, bool, bool);

/// The settings compared: the paper's, the kinodynamic VO behind the same
/// range gate, and quatvo's defaults.
const DETECTIONS: [Detection; 4] = [
    (
        "paper (d_safe only, instantaneous VO, skid-to-turn)",
        0.0,
        false,
        false,
    ),
    (
        "kinodynamic VO, d_safe only, skid-to-turn",
        0.0,
        true,
        false,
    ),
    (
        "kinodynamic VO, d_safe only, bank-to-turn (45°)",
        0.0,
        true,
        true,
    ),
    (
        "quatvo defaults (25 s look-ahead, kinodynamic, bank-to-turn)",
        25.0,
        true,
        true,
    ),
];

fn encounter(base: &ScenarioFile, crossing: bool, closing_m_s: f64, d: Detection) -> ScenarioFile {
    let mut raw = base.clone();
    let own_at_hit = [OWN_SPEED_M_S * COLLISION_S, 0.0, -100.0];
    let v = if crossing {
        let s = (closing_m_s * closing_m_s - OWN_SPEED_M_S * OWN_SPEED_M_S)
            .max(0.0)
            .sqrt();
        [0.0, -s, 0.0]
    } else {
        [OWN_SPEED_M_S - closing_m_s, 0.0, 0.0]
    };
    let p0 = [
        own_at_hit[0] - v[0] * COLLISION_S,
        own_at_hit[1] - v[1] * COLLISION_S,
        own_at_hit[2],
    ];
    raw.obstacles = vec![ObstacleSection::constant(p0, v)];
    raw.goal.position_n_m = [5000.0, 0.0, -100.0];
    raw.time.duration_s = 250.0;
    raw.avoidance.lookahead_time_s = d.1;
    raw.avoidance.kinodynamic = d.2;
    raw.guidance.bank_to_turn = d.3;
    raw
}

fn fly(raw: &ScenarioFile) -> Result<Summary, String> {
    let config = SimConfig::from_file(raw, &raw.name, None).map_err(|e| e.to_string())?;
    Ok(run(&config).map_err(|e| e.to_string())?.summary)
}

fn cells(s: &Summary) -> [String; 2] {
    let sep = s.min_separation_m.map_or("-".into(), |d| format!("{d:.1}"));
    let sep = if s.conflict {
        format!("**{sep}**")
    } else {
        sep
    };
    let lim = match (s.avoidable, s.avoidable_margin_m) {
        (Some(a), Some(m)) => format!("{} ({m:+.0})", if a { "yes" } else { "no" }),
        _ => "- (no warning)".into(),
    };
    [sep, lim]
}

/// A run the limit calls avoidable that ends in a conflict.
fn missed(s: &Summary) -> bool {
    s.avoidable == Some(true) && s.conflict
}

pub fn safety(root: &Path) -> Result<(), String> {
    let path = root.join("scenarios/examples/head-on.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| e.to_string())?;
    let base = ScenarioFile::from_toml_str(&text, "head-on").map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    let mut misses = Vec::new();
    for crossing in [false, true] {
        for k in 0..9 {
            let closing = 40.0 + 20.0 * f64::from(k);
            let kind = if crossing { "crossing 90°" } else { "head-on" };
            let mut row = vec![kind.to_owned(), format!("{closing:.0}")];
            for (i, d) in DETECTIONS.iter().enumerate() {
                let s = fly(&encounter(&base, crossing, closing, *d))?;
                // quatvo's defaults are required; the others are reported.
                if i == DETECTIONS.len() - 1 && missed(&s) {
                    misses.push(format!("{kind} at {closing} m/s ({})", d.0));
                }
                row.extend(cells(&s));
            }
            println!("{}", row.join("  "));
            rows.push(row);
        }
    }
    let header = [
        "encounter",
        "closing speed (m/s)",
        "(a) min separation (m)",
        "(a) avoidable (margin, m)",
        "(b) min separation (m)",
        "(b) avoidable (margin, m)",
        "(c) min separation (m)",
        "(c) avoidable (margin, m)",
        "(d) min separation (m)",
        "(d) avoidable (margin, m)",
    ];
    let mut table = String::new();
    for (d, letter) in DETECTIONS.iter().zip(["a", "b", "c", "d"]) {
        table.push_str(&format!("- ({letter}) {}\n", d.0));
    }
    table.push('\n');
    table.push_str(&crate::reproduce::md_table(&header, rows.into_iter()));
    crate::reproduce::write_between_marks(&root.join("docs/safety.md"), "closing", &table)?;
    println!("wrote the closing-speed table into docs/safety.md");
    if misses.is_empty() {
        Ok(())
    } else {
        Err(format!("avoidable but in conflict: {}", misses.join("; ")))
    }
}
