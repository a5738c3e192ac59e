//! `cargo xtask ablation`: the measured effect of each place where quatvo
//! departs from the printed laws (docs/deviations.md), on Simulation 1 and
//! on a heading reversal. Each variant switches one choice back to the
//! printed form.

use quatvo_control::LawOptions;
use quatvo_guidance::ModeLogic;
use quatvo_io::LoadScenario as _;
use quatvo_sim::{CommandHold, SimConfig, SimConfigBuilder, run};
use std::path::Path;

struct Variant {
    name: &'static str,
    apply: fn(&mut SimConfigBuilder),
}

const VARIANTS: &[Variant] = &[
    Variant {
        name: "quatvo (all fixes)",
        apply: |_| {},
    },
    Variant {
        name: "as printed (all off)",
        apply: |s| {
            let u = &mut s.uavs[0];
            u.law_options = LawOptions::AS_PRINTED;
            u.command_hold = CommandHold::ZeroOrder;
            u.guidance.mode_logic = ModeLogic::AsPrinted;
        },
    },
    Variant {
        name: "omega_bs differenced",
        apply: |s| s.uavs[0].law_options.omega_bs_feedforward_only = false,
    },
    Variant {
        name: "no hemisphere choice",
        apply: |s| s.uavs[0].law_options.hemisphere = false,
    },
    Variant {
        name: "no w_ref_dot filter",
        apply: |s| s.uavs[0].law_options.w_ref_dot_filter_s = 0.0,
    },
    Variant {
        name: "no anti-windup",
        apply: |s| s.uavs[0].law_options.anti_windup = false,
    },
    Variant {
        name: "zero-order command hold",
        apply: |s| s.uavs[0].command_hold = CommandHold::ZeroOrder,
    },
    Variant {
        name: "eq. 15 re-evaluated",
        apply: |s| s.uavs[0].guidance.mode_logic = ModeLogic::AsPrinted,
    },
];

fn load(root: &Path, rel: &str, record_interval: f64) -> Result<SimConfigBuilder, String> {
    let mut b = SimConfig::from_path(&root.join(rel))
        .map_err(|e| e.to_string())?
        .to_builder();
    b.time.record_interval_s = record_interval;
    Ok(b)
}

fn build(b: SimConfigBuilder) -> Result<SimConfig, String> {
    b.build().map_err(|e| e.to_string())
}

/// Prints the ablation table.
pub fn ablation(root: &Path) -> Result<(), String> {
    println!("## Ablation on Simulation 1 (scenarios/paper/sim1.toml), records every 10 ms");
    println!();
    println!(
        "| variant | arrival (s) | min sep. (m) | avoid. intervals | pitch-rate RMS 15–28 s (deg/s) | mean abs elevator step 15–28 s (deg) | max error after 3 s (deg) | thrust sat. (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for v in VARIANTS {
        let mut s = load(root, "scenarios/paper/sim1.toml", 0.01)?;
        (v.apply)(&mut s);
        match run(&build(s)?) {
            Ok(r) => {
                let seg: Vec<_> = r
                    .records
                    .iter()
                    .filter(|x| (15.0..28.0).contains(&x.t_s))
                    .collect();
                let pitch_rms = rms(seg.iter().map(|x| x.w_b.y.to_degrees()));
                let de = seg
                    .windows(2)
                    .map(|w| {
                        (w[1].surfaces_rad.y - w[0].surfaces_rad.y)
                            .abs()
                            .to_degrees()
                    })
                    .sum::<f64>()
                    / (seg.len().max(2) - 1) as f64;
                let max_err = max_error_after_deg(&r.records, 3.0);
                let m = &r.summary;
                println!(
                    "| {} | {} | {} | {} | {:.2} | {:.3} | {:.1} | {:.2} |",
                    v.name,
                    m.arrival_time_s.map_or("—".into(), |t| format!("{t:.2}")),
                    m.min_separation_m.map_or("—".into(), |d| format!("{d:.1}")),
                    m.avoidance_intervals_s.len(),
                    pitch_rms,
                    de,
                    max_err,
                    m.thrust_saturated_time_s
                );
            }
            Err(e) => println!("| {} | failed: {e} | | | | | | |", v.name),
        }
    }
    println!();
    println!(
        "## Heading reversal (goal 1.5 km behind, scenarios/examples/no-obstacle.toml turned)"
    );
    println!();
    println!(
        "| variant | outcome | arrival (s) | attitude error below 5° from (s) | first-pass miss (m) | \
         peak load factor (g) | max roll (deg) | rudder clipped (% of records) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    use quatvo_guidance::LineOfSightFrame::{Level, ShortestArc};
    let rows = VARIANTS
        .iter()
        .filter(|v| {
            matches!(
                v.name,
                "quatvo (all fixes)" | "as printed (all off)" | "no hemisphere choice"
            )
        })
        .map(|v| (v, ShortestArc))
        .chain(VARIANTS.iter().take(1).map(|v| (v, Level)));
    for (v, frame) in rows {
        let mut s = load(root, "scenarios/examples/no-obstacle.toml", 0.05)?;
        s.uavs[0].guidance.goal_n = quatvo_math::DVec3::new(-1500.0, 100.0, -100.0);
        // The paper's e-frame (D26) unless the row says the level one.
        s.uavs[0].guidance.destination_frame = frame;
        (v.apply)(&mut s);
        match run(&build(s)?) {
            Ok(r) => {
                let settled = r
                    .records
                    .iter()
                    .find(|x| x.t_s > 0.5 && x.error_angle_rad < 5f64.to_radians())
                    .map(|x| x.t_s);
                let goal = quatvo_math::DVec3::new(-1500.0, 100.0, -100.0);
                let tb = quatvo_sim::analysis::turn_figures(&r.records, goal, 9.81);
                let name = match frame {
                    Level => format!("{}, level e-frame", v.name),
                    ShortestArc => v.name.to_owned(),
                };
                println!(
                    "| {} | {:?} | {} | {} | {:.2} | {:.1} | {:.0} | {:.0} |",
                    name,
                    r.summary.outcome,
                    r.summary
                        .arrival_time_s
                        .map_or("—".into(), |t| format!("{t:.2}")),
                    settled.map_or("never".into(), |t| format!("{t:.2}")),
                    tb.first_pass_miss_m,
                    tb.peak_load_factor,
                    tb.max_roll_deg,
                    100.0 * tb.rudder_clipped_share
                );
            }
            Err(e) => println!("| {} | failed: {e} | | | | | | |", v.name),
        }
    }
    Ok(())
}

/// The largest attitude error after `t0_s`, degrees.
fn max_error_after_deg(records: &[quatvo_sim::record::Record], t0_s: f64) -> f64 {
    records
        .iter()
        .filter(|x| x.t_s > t0_s)
        .map(|x| x.error_angle_rad.to_degrees())
        .fold(0.0, f64::max)
}

fn rms(it: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = it.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    if n == 0 { 0.0 } else { (s / n as f64).sqrt() }
}
