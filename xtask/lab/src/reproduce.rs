//! `cargo xtask reproduce [--check]`: flies every scenario of
//! `scenarios/paper/` (and `scenarios/examples/`), measures the paper's §6
//! claims ([`crate::claims`]), prints a table that fits in 100 columns, and
//! writes `target/reproduce/report.md` (with the long reasons),
//! `report.json` and the plots.
//!
//! `--check` compares every claim's verdict with `xtask/claims.toml` and
//! fails on any change, in either direction: a claim newly reproduced must
//! be recorded too.

use crate::aircraft::{UNCALIBRATED_CD0, with_uncalibrated};
use crate::claims::{
    CheckResult, ClaimResult, Flown, Runs, Verdict, evaluate, evaluate_checks, fmt_opt,
};
use quatvo_geometry::safe_distance_bound;
use quatvo_io::LoadScenario as _;
use quatvo_io::output;
use quatvo_io::plot::{PlotContext, PlotRun, write_comparison_plots, write_run_plots_with_twin};
use quatvo_sim::{SimConfig, run};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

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
    claims: Vec<ClaimResult>,
    checks: Vec<CheckResult>,
    runs: Vec<RunLine>,
    eq24_d_min_m: f64,
    eq24_t_s: f64,
    uncalibrated_sim1_flight_time_s: Option<f64>,
    uncalibrated_no_avoidance_cpa_time_s: Option<f64>,
}

/// Flies the `.toml` files of `scenarios/<sub>/` for each `sub`, each
/// configuration first passed through `adjust`.
pub fn fly_all(
    root: &Path,
    subs: &[&str],
    adjust: &dyn Fn(SimConfig) -> Result<SimConfig, String>,
) -> Result<Runs, String> {
    let mut runs = BTreeMap::new();
    for sub in subs {
        let mut files: Vec<_> = std::fs::read_dir(root.join("scenarios").join(sub))
            .map_err(|e| e.to_string())?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        for f in files {
            let config = adjust(SimConfig::from_path(&f).map_err(|e| e.to_string())?)?;
            let result = run(&config).map_err(|e| format!("{}: {e}", f.display()))?;
            runs.insert(config.name().to_owned(), Flown { config, result });
        }
    }
    Ok(Runs(runs))
}

fn write_outputs(out: &Path, runs: &Runs) -> Result<(), String> {
    for f in runs.0.values() {
        let dir = out.join(f.config.name());
        output::write_run(&dir, &f.result, &f.config).map_err(|e| e.to_string())?;
        write_run_plots_with_twin(&dir, &f.config, &f.result.records).map_err(|e| e.to_string())?;
    }
    // Fig. 11: the fixed planes and the updated one together.
    let sim1 = runs.get("paper-sim1")?;
    let mut fig11 = vec![PlotRun {
        label: "updated planes (Sim. 1)",
        records: &sim1.result.records,
    }];
    for (label, name) in [
        ("delta = 0 deg", "paper-sim2-delta0"),
        ("delta = -45 deg", "paper-sim2-delta-45"),
        ("delta = 45 deg", "paper-sim2-delta45"),
        ("delta = 90 deg", "paper-sim2-delta90"),
    ] {
        fig11.push(PlotRun {
            label,
            records: &runs.get(name)?.result.records,
        });
    }
    let ctx = PlotContext {
        title: "Simulation 2",
        ..PlotContext::of(&sim1.config)
    };
    write_comparison_plots(&out.join("fig11"), &ctx, &fig11).map_err(|e| e.to_string())
}

fn run_lines(runs: &Runs) -> Vec<RunLine> {
    runs.0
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
        .collect()
}

pub fn reproduce(root: &Path, check: bool) -> Result<(), String> {
    let out = root.join("target/reproduce");
    let runs = fly_all(root, &["paper", "examples"], &Ok)?;
    write_outputs(&out, &runs)?;
    let bound = safe_distance_bound(40.0, 100.0, 0.5, core::f64::consts::FRAC_PI_2, 40.0)
        .map_err(|e| e.to_string())?;
    let unc = |name: &str| -> Result<quatvo_sim::Summary, String> {
        let c = with_uncalibrated(&runs.get(name)?.config, UNCALIBRATED_CD0)?;
        Ok(run(&c).map_err(|e| e.to_string())?.summary)
    };
    let report = Report {
        claims: evaluate(&runs)?,
        checks: evaluate_checks(&runs)?,
        runs: run_lines(&runs),
        eq24_d_min_m: bound.d_min_m,
        eq24_t_s: bound.t_s,
        uncalibrated_sim1_flight_time_s: unc("paper-sim1")?.arrival_time_s,
        uncalibrated_no_avoidance_cpa_time_s: unc("paper-no-avoidance")?.min_separation_time_s,
    };
    print!("{}", console(&report));
    let md = markdown(&report);
    output::write_atomic(&out.join("report.md"), md.as_bytes()).map_err(|e| e.to_string())?;
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    output::write_atomic(&out.join("report.json"), json.as_bytes()).map_err(|e| e.to_string())?;
    println!(
        "\nWrote {} (report.md with the reasons, report.json, plots)",
        out.display()
    );
    if check {
        check_verdicts(root, &report.claims)?;
    }
    Ok(())
}

/// The verdicts recorded in `xtask/claims.toml` (`id = "reproduced"`).
pub fn recorded_verdicts(root: &Path) -> Result<BTreeMap<String, Verdict>, String> {
    let path = root.join("xtask/claims.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let table: BTreeMap<String, BTreeMap<String, String>> =
        toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let v = table
        .get("verdicts")
        .ok_or_else(|| format!("{}: no [verdicts] table", path.display()))?;
    v.iter()
        .map(|(id, s)| {
            Verdict::parse(s)
                .map(|v| (id.clone(), v))
                .ok_or_else(|| format!("{}: `{id}` has unknown verdict \"{s}\"", path.display()))
        })
        .collect()
}

fn check_verdicts(root: &Path, claims: &[ClaimResult]) -> Result<(), String> {
    let recorded = recorded_verdicts(root)?;
    let mut changed = Vec::new();
    for c in claims {
        match recorded.get(c.id) {
            Some(v) if *v == c.verdict => {}
            Some(v) => changed.push(format!(
                "{}: recorded {}, now {} ({})",
                c.id,
                v.text(),
                c.verdict.text(),
                c.ours
            )),
            None => changed.push(format!("{}: measured but not recorded", c.id)),
        }
    }
    for id in recorded.keys() {
        if !claims.iter().any(|c| c.id == id) {
            changed.push(format!("{id}: recorded but no longer measured"));
        }
    }
    if !changed.is_empty() {
        return Err(format!(
            "verdicts differ from xtask/claims.toml (update it, and docs/reproduction.md, if \
             the change is meant):\n{}",
            changed.join("\n")
        ));
    }
    println!(
        "check: all {} verdicts match xtask/claims.toml",
        claims.len()
    );
    Ok(())
}

/// `s` cut to `n` characters, with an ellipsis.
fn cut(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_owned()
    } else {
        let mut t: String = s.chars().take(n - 1).collect();
        t.push('…');
        t
    }
}

/// `(reproduced, comparable)` claims.
pub fn tally(claims: &[ClaimResult]) -> (usize, usize) {
    let ok = claims
        .iter()
        .filter(|c| c.verdict == Verdict::Reproduced)
        .count();
    (ok, claims.len())
}

/// The printed table: 100 columns at most; the reasons are in report.md.
fn console(r: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "quatvo reproduction: the paper's §6 claims\n");
    let _ = writeln!(s, "{:<36} {:<20} {:<27} verdict", "claim", "paper", "ours");
    for c in &r.claims {
        let _ = writeln!(
            s,
            "{:<36} {:<20} {:<27} {}",
            cut(c.id, 36),
            cut(c.paper, 20),
            cut(&c.ours, 27),
            c.verdict.text()
        );
    }
    let (ok, n) = tally(&r.claims);
    let _ = writeln!(s, "\n{ok} of {n} claims reproduced.\n");
    let _ = writeln!(s, "Checks (hold by construction, not counted):");
    for c in &r.checks {
        let mark = if c.holds { "holds" } else { "FAILS" };
        let _ = writeln!(s, "  {:<24} {:<8} {}", c.id, mark, cut(&c.ours, 64));
    }
    s
}

/// A Markdown table: the header row, the rule, then the rows.
/// Replaces the text between `<!-- NAME:begin -->` and `<!-- NAME:end -->`
/// of the file at `path` by `text` (atomically).
pub fn write_between_marks(path: &Path, name: &str, text: &str) -> Result<(), String> {
    let doc = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (begin, end) = (
        format!("<!-- {name}:begin -->\n"),
        format!("<!-- {name}:end -->"),
    );
    let (Some(a), Some(b)) = (doc.find(&begin), doc.find(&end)) else {
        return Err(format!(
            "{}: no {name}:begin/{name}:end marks",
            path.display()
        ));
    };
    let new = format!("{}{begin}{text}{}", &doc[..a], &doc[b..]);
    quatvo_io::output::write_atomic(path, new.as_bytes()).map_err(|e| e.to_string())
}

pub fn md_table(header: &[&str], rows: impl Iterator<Item = Vec<String>>) -> String {
    let line = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
    let mut s = line(&header.iter().map(|h| (*h).to_owned()).collect::<Vec<_>>());
    s.push_str(&format!("|{}\n", "---|".repeat(header.len())));
    for r in rows {
        s.push_str(&line(&r));
    }
    s
}

fn markdown(r: &Report) -> String {
    let mut s = String::from("# quatvo reproduction report\n\n");
    s.push_str(&md_table(
        &[
            "id",
            "claim",
            "paper",
            "ours",
            "tolerance",
            "verdict",
            "reason",
        ],
        r.claims.iter().map(|c| {
            vec![
                format!("`{}`", c.id),
                c.description.to_owned(),
                c.paper.to_owned(),
                c.ours.clone(),
                c.tolerance.to_owned(),
                c.verdict.text().to_owned(),
                c.reason.clone(),
            ]
        }),
    ));
    let (ok, n) = tally(&r.claims);
    let _ = writeln!(s, "\n{ok} of {n} claims reproduced.\n");
    s.push_str("## Checks\n\nThese hold by construction; they are not claims.\n\n");
    s.push_str(&md_table(
        &["id", "check", "ours", "holds", "why it is not a claim"],
        r.checks.iter().map(|c| {
            vec![
                format!("`{}`", c.id),
                c.description.to_owned(),
                c.ours.clone(),
                (if c.holds { "yes" } else { "no" }).to_owned(),
                c.why_not_a_claim.to_owned(),
            ]
        }),
    ));
    let _ = writeln!(
        s,
        "\nEq. 24 bound for Table 1 (v = 40 m/s, r_ps = 100 m, τ = 0.5 s, α_max = 90°, \
         ‖v_OBS‖ = 40 m/s): d_min = {:.2} m, T = {:.3} s (d_safe = 500 m).\n",
        r.eq24_d_min_m, r.eq24_t_s
    );
    let _ = writeln!(
        s,
        "Uncalibrated aircraft (C_D0 = 0.0437): Simulation 1 flight time {}, no-avoidance \
         closest approach at {}.\n",
        fmt_opt(r.uncalibrated_sim1_flight_time_s, "s"),
        fmt_opt(r.uncalibrated_no_avoidance_cpa_time_s, "s")
    );
    s.push_str(&runs_table(&r.runs));
    s
}

fn runs_table(runs: &[RunLine]) -> String {
    let header = [
        "run",
        "arrival (s)",
        "min sep. (m) at (s)",
        "avoidance (s)",
        "limit reached (% of run: any / thrust / surfaces)",
        "peak thrust (N)",
        "peak defl. (deg)",
    ];
    md_table(
        &header,
        runs.iter().map(|l| {
            let iv: Vec<String> = l
                .avoidance_intervals_s
                .iter()
                .map(|[a, b]| format!("{a:.1}–{b:.1}"))
                .collect();
            vec![
                l.scenario.clone(),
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
                format!(
                    "{:.1} / {:.1} / {:.1}",
                    100.0 * l.saturated_share,
                    100.0 * l.thrust_saturated_share,
                    100.0 * l.surface_saturated_share
                ),
                format!("{:.1}", l.max_thrust_n),
                format!("{:.2}", l.max_abs_deflection_deg),
            ]
        }),
    )
}
