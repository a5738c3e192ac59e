//! `cargo xtask reproduce [--check]`: flies every scenario of
//! `scenarios/paper/` (and `scenarios/examples/`), compares the paper's §6
//! claims with what we measure, prints the table, and writes
//! `target/reproduce/report.md`, `report.json` and the plots.
//!
//! `--check` exits non-zero when a claim that docs/reproduction.md lists as
//! reproduced is no longer reproduced.

use crate::calibrate::{
    PAPER_SIM1_FLIGHT_TIME_S, UNCALIBRATED_CD0, sim1_arrival, with_uncalibrated,
};
use quatvo_geometry::safe_distance_bound;
use quatvo_sim::plot::{PlotContext, PlotRun, write_comparison_plots, write_run_plots_with_twin};
use quatvo_sim::{RunResult, SimConfig, output, run};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
enum Verdict {
    #[serde(rename = "reproduced")]
    Reproduced,
    #[serde(rename = "not reproduced")]
    NotReproduced,
    #[serde(rename = "not comparable")]
    NotComparable,
}

impl Verdict {
    fn text(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::NotReproduced => "not reproduced",
            Verdict::NotComparable => "not comparable",
        }
    }
}

#[derive(Clone, Debug, Serialize)]
struct Claim {
    id: &'static str,
    description: &'static str,
    paper: String,
    ours: String,
    tolerance: String,
    verdict: Verdict,
    reason: String,
}

#[derive(Serialize)]
struct RunLine {
    scenario: String,
    arrival_time_s: Option<f64>,
    min_separation_m: Option<f64>,
    min_separation_time_s: Option<f64>,
    avoidance_intervals_s: Vec<[f64; 2]>,
    saturated_share: f64,
    thrust_saturated_share: f64,
    surface_saturated_share: f64,
    max_thrust_n: f64,
    max_abs_deflection_deg: f64,
}

#[derive(Serialize)]
struct Report {
    claims: Vec<Claim>,
    runs: Vec<RunLine>,
    eq24_d_min_m: f64,
    eq24_t_s: f64,
    uncalibrated_sim1_flight_time_s: Option<f64>,
    uncalibrated_no_avoidance_cpa_time_s: Option<f64>,
}

fn verdict(ok: bool) -> Verdict {
    if ok {
        Verdict::Reproduced
    } else {
        Verdict::NotReproduced
    }
}

fn within(ours: f64, paper: f64, tol: f64) -> bool {
    (ours - paper).abs() <= tol
}

fn fmt_opt(v: Option<f64>, unit: &str) -> String {
    v.map_or("—".into(), |x| format!("{x:.2} {unit}"))
}

struct Flown {
    scenario: SimConfig,
    result: RunResult,
}

pub fn reproduce(root: &Path, check: bool) -> Result<(), String> {
    let out = root.join("target/reproduce");
    let mut runs: BTreeMap<String, Flown> = BTreeMap::new();
    for sub in ["paper", "examples"] {
        let mut files: Vec<_> = std::fs::read_dir(root.join("scenarios").join(sub))
            .map_err(|e| e.to_string())?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        for f in files {
            let scenario = SimConfig::from_path(&f).map_err(|e| e.to_string())?;
            let result = run(&scenario).map_err(|e| format!("{}: {e}", f.display()))?;
            let dir = out.join(scenario.name());
            output::write_run(&dir, &result, scenario.obstacles().len())
                .map_err(|e| e.to_string())?;
            runs.insert(scenario.name().to_owned(), Flown { scenario, result });
        }
    }
    let get = |name: &str| {
        runs.get(name)
            .ok_or_else(|| format!("scenario `{name}` is missing from scenarios/paper/"))
    };
    let sim1 = get("paper-sim1")?;
    let noavo = get("paper-no-avoidance")?;
    let fixed = [
        ("0", get("paper-sim2-delta0")?, 42.4),
        ("-45", get("paper-sim2-delta-45")?, 42.4),
        ("45", get("paper-sim2-delta45")?, 44.9),
        ("90", get("paper-sim2-delta90")?, 46.2),
    ];
    let printed_pd = get("paper-sim1-pd-as-printed")?;
    let r_ps = sim1.scenario.ownship().guidance().protected_radius_m;

    // Plots: every run with its no-avoidance twin where one exists, and
    // Fig. 11 (the fixed planes and the updated one together).
    for f in runs.values() {
        write_run_plots_with_twin(&out.join(f.scenario.name()), &f.scenario, &f.result.records)
            .map_err(|e| e.to_string())?;
    }
    let labels = [
        "updated planes (Sim. 1)",
        "delta = 0 deg",
        "delta = -45 deg",
        "delta = 45 deg",
        "delta = 90 deg",
    ];
    let mut fig11 = vec![PlotRun {
        label: labels[0],
        records: &sim1.result.records,
    }];
    for (i, (_, f, _)) in fixed.iter().enumerate() {
        fig11.push(PlotRun {
            label: labels[i + 1],
            records: &f.result.records,
        });
    }
    let ctx = PlotContext {
        title: "Simulation 2",
        ..PlotContext::of(&sim1.scenario)
    };
    write_comparison_plots(&out.join("fig11"), &ctx, &fig11).map_err(|e| e.to_string())?;

    // The claims.
    let mut claims = Vec::new();
    let na = &noavo.result.summary;
    let cpa_t = na.min_separation_time_s.unwrap_or(f64::NAN);
    claims.push(Claim {
        id: "no-avoidance-collision-time",
        description: "Without avoidance the UAV meets the obstacle at t = 23.8 s (Fig. 9a)",
        paper: "23.8 s".into(),
        ours: format!("{cpa_t:.2} s (closest approach {:.1} m)", na.min_separation_m.unwrap_or(f64::NAN)),
        tolerance: "±1.5 s, and inside r_ps".into(),
        verdict: verdict(within(cpa_t, 23.8, 1.5) && na.conflict),
        reason: "closest approach of the no-avoidance run; a prediction (C_D0 was calibrated on the Sim. 1 flight time)".into(),
    });
    let s1 = &sim1.result.summary;
    let s1_min = s1.min_separation_m.unwrap_or(0.0);
    claims.push(Claim {
        id: "sim1-min-separation",
        description: "Simulation 1 keeps the separation above r_ps (Fig. 9b)",
        paper: format!("> {r_ps} m"),
        ours: format!(
            "{s1_min:.2} m at {:.2} s",
            s1.min_separation_time_s.unwrap_or(f64::NAN)
        ),
        tolerance: "> r_ps".into(),
        verdict: verdict(s1_min > r_ps),
        reason: "minimum over the run, checked every plant step".into(),
    });
    let unc_sim1 = sim1_arrival(root, UNCALIBRATED_CD0)?;
    let t1 = s1.arrival_time_s;
    claims.push(Claim {
        id: "sim1-flight-time",
        description: "Simulation 1 takes 41.35 s",
        paper: format!("{PAPER_SIM1_FLIGHT_TIME_S} s"),
        ours: fmt_opt(t1, "s"),
        tolerance: "±10 %".into(),
        // C_D0 was fitted to this figure, so matching it is no evidence.
        verdict: if t1.is_some_and(|t| within(t, 41.35, 4.135)) { Verdict::NotComparable } else { Verdict::NotReproduced },
        reason: format!(
            "C_D0 was calibrated on this figure, so it cannot test the model; the uncalibrated set gives {}",
            fmt_opt(unc_sim1, "s")
        ),
    });
    let (start, end) = s1
        .avoidance_intervals_s
        .first()
        .map_or((f64::NAN, f64::NAN), |iv| (iv[0], iv[1]));
    claims.push(Claim {
        id: "sim1-avoidance-start",
        description: "Avoidance mode starts at t = 17.2 s (Fig. 10a)",
        paper: "17.2 s".into(),
        ours: format!(
            "{start:.2} s ({} interval(s))",
            s1.avoidance_intervals_s.len()
        ),
        tolerance: "±1.5 s".into(),
        verdict: verdict(within(start, 17.2, 1.5) && s1.avoidance_intervals_s.len() == 1),
        reason: "first guidance step with eq. 15 true (τ = 0.5 s steps)".into(),
    });
    claims.push(Claim {
        id: "sim1-avoidance-end",
        description: "Avoidance mode ends at t = 18.8 s (Fig. 10a)",
        paper: "18.8 s".into(),
        ours: format!("{end:.2} s"),
        tolerance: "±1.5 s".into(),
        verdict: verdict(within(end, 18.8, 1.5)),
        reason: "our mode ends when λ < 90°, i.e. at the closest approach; the paper's λ is not defined and its mode ends earlier".into(),
    });
    let recs = &sim1.result.records;
    let t_max_thrust = sim1.scenario.ownship().model().params.limits.max_thrust_n;
    let starts_at_max = recs
        .first()
        .is_some_and(|r| r.thrust_n >= t_max_thrust - 1e-9);
    let thrust_off = recs.iter().find(|r| r.thrust_n <= 1e-9).map(|r| r.t_s);
    claims.push(Claim {
        id: "sim1-thrust-initial",
        description: "The engine pushes the UAV to speed first, t = 0–2.1 s (Fig. 10c)",
        paper: "thrust on for 0–2.1 s".into(),
        ours: format!(
            "at the limit from t = 0 ({}), off from {}",
            if starts_at_max { "yes" } else { "no" },
            fmt_opt(thrust_off, "s")
        ),
        tolerance: "off within ±0.5 s of 2.1 s".into(),
        verdict: verdict(starts_at_max && thrust_off.is_some_and(|t| within(t, 2.1, 0.5))),
        reason: "first record with zero thrust (records every 50 ms)".into(),
    });
    let avo_thrust = recs
        .iter()
        .filter(|r| r.t_s >= start && r.t_s <= end)
        .map(|r| r.thrust_n)
        .fold(0.0, f64::max);
    claims.push(Claim {
        id: "sim1-thrust-zero-during-avoidance",
        description: "The thrust stays at 0 during avoidance (Fig. 10c)",
        paper: "0 N".into(),
        ours: format!("max {avo_thrust:.2} N over {start:.1}–{end:.1} s"),
        tolerance: "0 N".into(),
        verdict: verdict(avo_thrust == 0.0),
        reason:
            "the dive keeps the speed above v_d, so eq. 44 asks for negative thrust, clipped to 0"
                .into(),
    });
    let ids = [
        "sim2-flight-time-delta0",
        "sim2-flight-time-delta-45",
        "sim2-flight-time-delta45",
        "sim2-flight-time-delta90",
    ];
    let descs = [
        "Simulation 2, δ = 0°: flight time 42.4 s",
        "Simulation 2, δ = −45°: flight time 42.4 s",
        "Simulation 2, δ = 45°: flight time 44.9 s",
        "Simulation 2, δ = 90°: flight time 46.2 s",
    ];
    for (i, (d, f, paper_t)) in fixed.iter().enumerate() {
        let t = f.result.summary.arrival_time_s;
        claims.push(Claim {
            id: ids[i],
            description: descs[i],
            paper: format!("{paper_t} s"),
            ours: fmt_opt(t, "s"),
            tolerance: "±10 %".into(),
            verdict: verdict(t.is_some_and(|t| within(t, *paper_t, 0.1 * paper_t))),
            reason: format!("plane fixed at δ = {d}°; a prediction"),
        });
    }
    let ft = |f: &Flown| f.result.summary.arrival_time_s.unwrap_or(f64::INFINITY);
    let (tu, t0, tm45, t45, t90) = (
        ft(sim1),
        ft(fixed[0].1),
        ft(fixed[1].1),
        ft(fixed[2].1),
        ft(fixed[3].1),
    );
    let ordered = tu < t0.min(tm45) && t0.max(tm45) < t45 && t45 < t90;
    claims.push(Claim {
        id: "sim2-ordering",
        description: "Flight times order as updated < {0°, −45°} < 45° < 90°",
        paper: "41.35 < 42.4 = 42.4 < 44.9 < 46.2 s".into(),
        ours: format!("updated {tu:.2}, 0° {t0:.2}, −45° {tm45:.2}, 45° {t45:.2}, 90° {t90:.2} s"),
        tolerance: "order only".into(),
        verdict: verdict(ordered),
        reason: "in our model the 90° plane tilts the avoidance into a steeper dive, which is faster, not slower".into(),
    });
    let s45 = fixed[2]
        .1
        .result
        .summary
        .min_separation_m
        .unwrap_or(f64::NAN);
    claims.push(Claim {
        id: "sim2-delta45-min-separation",
        description: "Simulation 2, δ = 45°: minimum separation 113.84 m (Fig. 11b)",
        paper: "113.84 m".into(),
        ours: format!("{s45:.2} m"),
        tolerance: "±15 %".into(),
        verdict: verdict(within(s45, 113.84, 0.15 * 113.84)),
        reason: "\"β/4\" in the text read as π/4".into(),
    });
    let mut usage: BTreeMap<i64, usize> = BTreeMap::new();
    for g in sim1.result.guidance.iter().filter(|g| g.avoiding) {
        if let Some(p) = g.plane {
            *usage
                .entry(p.delta_rad.to_degrees().round() as i64)
                .or_default() += 1;
        }
    }
    let usage_text: Vec<String> = usage.iter().map(|(d, n)| format!("{d}° × {n}")).collect();
    let fixed_min: Vec<f64> = fixed
        .iter()
        .map(|(_, f, _)| f.result.summary.min_separation_m.unwrap_or(f64::NAN))
        .collect();
    let less = fixed_min.iter().all(|m| s1_min < *m) && s1_min > r_ps;
    claims.push(Claim {
        id: "sim1-less-conservative",
        description: "Updated planes are less conservative than every fixed plane: smaller minimum separation, still > r_ps",
        paper: "smaller than every fixed plane, > r_ps".into(),
        ours: format!(
            "updated {s1_min:.1} m; fixed 0° {:.1}, −45° {:.1}, 45° {:.1}, 90° {:.1} m",
            fixed_min[0], fixed_min[1], fixed_min[2], fixed_min[3]
        ),
        tolerance: "order only".into(),
        verdict: verdict(less),
        reason: format!(
            "the updated policy minimises the turn angle α per step, not the separation; planes used per guidance step: {}",
            usage_text.join(", ")
        ),
    });
    let paper_runs: Vec<&Flown> = runs
        .values()
        .filter(|f| f.scenario.name().starts_with("paper-"))
        .collect();
    let worst_defl = paper_runs
        .iter()
        .map(|f| f.result.summary.max_abs_deflection_deg)
        .fold(0.0, f64::max);
    let worst_thrust = paper_runs
        .iter()
        .map(|f| f.result.summary.max_thrust_n)
        .fold(0.0, f64::max);
    let min_thrust = paper_runs
        .iter()
        .flat_map(|f| f.result.records.iter().map(|r| r.thrust_n))
        .fold(f64::INFINITY, f64::min);
    let sat_share = s1.saturated_time_s / s1.sim_time_s.max(1e-9);
    claims.push(Claim {
        id: "limits-respected",
        description: "Deflections stay within ±15° and thrust within [0, 250] N",
        paper: "±15°, [0, 250] N".into(),
        ours: format!("largest deflection {worst_defl:.2}°, thrust {min_thrust:.1}–{worst_thrust:.1} N over all paper runs"),
        tolerance: "limits".into(),
        verdict: verdict(worst_defl <= 15.0 + 1e-9 && worst_thrust <= 250.0 && min_thrust >= 0.0),
        reason: format!(
            "the laws clip their commands; Sim. 1 spends {:.0} % of its time with a limit reached (thrust {:.0} %, surfaces {:.1} %)",
            100.0 * sat_share,
            100.0 * s1.thrust_saturated_time_s / s1.sim_time_s,
            100.0 * s1.surface_saturated_time_s / s1.sim_time_s
        ),
    });
    let tp = printed_pd.result.summary.arrival_time_s;
    claims.push(Claim {
        id: "pd-as-printed",
        description: "p_d = [20 10 10]ᵀ·10³ as printed gives a flight time far from 41.35 s",
        paper: "41.35 s (if the printed p_d were meant)".into(),
        ours: fmt_opt(tp, "s"),
        tolerance: "differs by more than 50 %".into(),
        verdict: verdict(tp.is_none_or(|t| (t - 41.35).abs() > 0.5 * 41.35)),
        reason: "24.5 km at ~60 m/s; hence the reading p_d = [2000, 1000, 1000]".into(),
    });

    let bound = safe_distance_bound(40.0, r_ps, 0.5, core::f64::consts::FRAC_PI_2, 40.0)
        .map_err(|e| e.to_string())?;
    let unc_cpa = run(&with_uncalibrated(&noavo.scenario, UNCALIBRATED_CD0)?)
        .map_err(|e| e.to_string())?
        .summary
        .min_separation_time_s;
    let run_lines: Vec<RunLine> = runs
        .values()
        .map(|f| {
            let m = &f.result.summary;
            let share = |x: f64| x / m.sim_time_s.max(1e-9);
            RunLine {
                scenario: m.scenario.clone(),
                arrival_time_s: m.arrival_time_s,
                min_separation_m: m.min_separation_m,
                min_separation_time_s: m.min_separation_time_s,
                avoidance_intervals_s: m.avoidance_intervals_s.clone(),
                saturated_share: share(m.saturated_time_s),
                thrust_saturated_share: share(m.thrust_saturated_time_s),
                surface_saturated_share: share(m.surface_saturated_time_s),
                max_thrust_n: m.max_thrust_n,
                max_abs_deflection_deg: m.max_abs_deflection_deg,
            }
        })
        .collect();
    let report = Report {
        claims,
        runs: run_lines,
        eq24_d_min_m: bound.d_min_m,
        eq24_t_s: bound.t_s,
        uncalibrated_sim1_flight_time_s: unc_sim1,
        uncalibrated_no_avoidance_cpa_time_s: unc_cpa,
    };
    let md = markdown(&report);
    print!("{md}");
    output::write_atomic(&out.join("report.md"), md.as_bytes()).map_err(|e| e.to_string())?;
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    output::write_atomic(&out.join("report.json"), json.as_bytes()).map_err(|e| e.to_string())?;
    println!(
        "\nWrote {} (report.md, report.json, plots per run, fig11/)",
        out.display()
    );

    if check {
        let listed = std::fs::read_to_string(root.join("docs/reproduction.md"))
            .map_err(|e| e.to_string())?;
        let mut lost = Vec::new();
        for line in listed.lines().filter(|l| l.starts_with("| `")) {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            let (Some(id), Some(v)) = (cells.get(1), cells.get(6)) else {
                continue;
            };
            let id = id.trim_matches('`');
            if *v == "reproduced" {
                match report.claims.iter().find(|c| c.id == id) {
                    Some(c) if c.verdict == Verdict::Reproduced => {}
                    Some(c) => lost.push(format!("{id}: now {} ({})", c.verdict.text(), c.ours)),
                    None => lost.push(format!("{id}: no longer measured")),
                }
            }
        }
        if !lost.is_empty() {
            return Err(format!(
                "claims listed as reproduced in docs/reproduction.md are not:\n{}",
                lost.join("\n")
            ));
        }
        println!("check: every claim docs/reproduction.md lists as reproduced still is");
    }
    Ok(())
}

fn markdown(r: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# quatvo reproduction report\n");
    let _ = writeln!(
        s,
        "| id | claim | paper | ours | tolerance | verdict | reason |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for c in &r.claims {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {} | {} | {} | {} |",
            c.id,
            c.description,
            c.paper,
            c.ours,
            c.tolerance,
            c.verdict.text(),
            c.reason
        );
    }
    let n_ok = r
        .claims
        .iter()
        .filter(|c| c.verdict == Verdict::Reproduced)
        .count();
    let _ = writeln!(s, "\n{n_ok} of {} claims reproduced.\n", r.claims.len());
    let _ = writeln!(
        s,
        "Eq. 24 bound for Table 1 (v = 40 m/s, r_ps = 100 m, τ = 0.5 s, α_max = 90°, ‖v_OBS‖ = 40 m/s): d_min = {:.2} m, T = {:.3} s (d_safe = 500 m).\n",
        r.eq24_d_min_m, r.eq24_t_s
    );
    let _ = writeln!(
        s,
        "Uncalibrated aircraft (C_D0 = 0.0437): Simulation 1 flight time {}, no-avoidance closest approach at {}.\n",
        fmt_opt(r.uncalibrated_sim1_flight_time_s, "s"),
        fmt_opt(r.uncalibrated_no_avoidance_cpa_time_s, "s")
    );
    let _ = writeln!(
        s,
        "| run | arrival (s) | min sep. (m) at (s) | avoidance (s) | limit reached (% of run: any / thrust / surfaces) | peak thrust (N) | peak defl. (deg) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for l in &r.runs {
        let iv: Vec<String> = l
            .avoidance_intervals_s
            .iter()
            .map(|[a, b]| format!("{a:.1}–{b:.1}"))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.1} / {:.1} / {:.1} | {:.1} | {:.2} |",
            l.scenario,
            l.arrival_time_s.map_or("—".into(), |t| format!("{t:.2}")),
            match (l.min_separation_m, l.min_separation_time_s) {
                (Some(d), Some(t)) => format!("{d:.1} at {t:.2}"),
                _ => "—".into(),
            },
            if iv.is_empty() {
                "—".into()
            } else {
                iv.join(", ")
            },
            100.0 * l.saturated_share,
            100.0 * l.thrust_saturated_share,
            100.0 * l.surface_saturated_share,
            l.max_thrust_n,
            l.max_abs_deflection_deg
        );
    }
    s
}
