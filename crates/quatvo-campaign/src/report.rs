//! A campaign's output folder, written as one set (`quatvo_io::output::
//! OutputSet`): `runs.parquet`, `summary.json`, and `summary.md` with its
//! SVG plots: the CDF of the minimum separation per arm, the risk ratio
//! per arm with its interval, and for each equipped arm the drawn miss
//! distance against the approach angle, coloured by outcome.

use crate::campaign::{Row, Summary};
use plotters::coord::Shift;
use plotters::prelude::*;
use quatvo_io::output::{OutputSet, write_atomic};
use quatvo_io::plot::{PALETTE, Res, svg};
use quatvo_sim::SimError;
use std::fmt::Write as _;
use std::path::Path;

fn io(path: &Path, e: impl std::fmt::Display) -> SimError {
    SimError::Output {
        path: path.display().to_string(),
        problem: e.to_string(),
    }
}

/// Writes `dir` as one set: the rows, the summary and the report.
pub fn write_dir(dir: &Path, summary: &Summary, rows: &[Row], r_ps: f64) -> Result<(), SimError> {
    let set = OutputSet::begin(dir)?;
    let p = set.path();
    let parquet = crate::rows::to_parquet(rows, summary.seed, &summary.provenance.digest)
        .map_err(|e| io(dir, e))?;
    write_atomic(&p.join("runs.parquet"), &parquet)?;
    let json = serde_json::to_string_pretty(summary).map_err(|e| io(dir, e))?;
    write_atomic(&p.join("summary.json"), json.as_bytes())?;
    let equipped: Vec<&String> = summary.arms.keys().filter(|a| *a != "none").collect();
    // The plots show the flown encounters (a failed one has no outcome).
    let flown: Vec<Row> = rows.iter().filter(|r| r.error.is_none()).cloned().collect();
    let rows = &flown[..];
    svg(&p.join("min-separation-cdf.svg"), (900, 560), |a| {
        cdf(a, summary, rows, r_ps)
    })?;
    svg(&p.join("risk-ratio.svg"), (900, 560), |a| {
        ratios(a, summary)
    })?;
    for arm in &equipped {
        let name = format!("miss-vs-angle-{}.svg", file_safe(arm));
        svg(&p.join(&name), (900, 560), |a| scatter(a, arm, rows))?;
    }
    write_atomic(
        &p.join("summary.md"),
        markdown(summary, &equipped).as_bytes(),
    )?;
    set.commit()
}

fn file_safe(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect()
}

/// A risk ratio as summary.md shows it: the upper bound when the arm had
/// no loss, else the ratio and its interval.
fn ratio_cell(name: &str, ratio: Option<f64>, ci95: Option<[f64; 2]>) -> String {
    match (ratio, ci95) {
        (Some(r), _) if name == "none" => format!("{r:.3}"),
        (Some(0.0), Some([_, hi])) => format!("< {hi:.4} (none: upper bound)"),
        (Some(r), Some([lo, hi])) => format!("{r:.4} ({lo:.4}–{hi:.4})"),
        (Some(r), None) => format!("{r:.4}"),
        _ => "undefined".into(),
    }
}

fn markdown(s: &Summary, equipped: &[&String]) -> String {
    let mut m = String::new();
    let _ = writeln!(m, "# Campaign `{}`\n", s.name);
    let _ = writeln!(
        m,
        "{} encounters, seed {}, inputs SHA-256 `{}` (quatvo {}). Every arm flies the same encounters.\n",
        s.encounters, s.seed, s.provenance.digest, s.provenance.quatvo_version
    );
    if s.failed > 0 {
        let _ = writeln!(
            m,
            "**{} encounters could not be flown** and are left out of every figure below; \
             their rows in runs.parquet say why (`error`).\n",
            s.failed
        );
    }
    let _ = writeln!(
        m,
        "| arm | LoS | LoS rate (Wilson 95 %) | risk ratio (95 %) | induced | unresolved | NMAC, risk ratio (95 %) | LoWC, risk ratio (95 %) | alert rate | mean / p95 extra time (s) |"
    );
    let _ = writeln!(m, "|---|---|---|---|---|---|---|---|---|---|");
    for (name, a) in &s.arms {
        let rr = ratio_cell(name, a.risk_ratio, a.risk_ratio_ci95);
        let nmac = ratio_cell(name, a.nmac_risk_ratio, a.nmac_risk_ratio_ci95);
        let lowc = ratio_cell(name, a.lowc_risk_ratio, a.lowc_risk_ratio_ci95);
        let _ = writeln!(
            m,
            "| {name} | {} | {:.4} ({:.4}–{:.4}) | {rr} | {} | {} | {}, {nmac} | {}, {lowc} | {:.3} | {:.2} / {:.2} |",
            a.los,
            a.los_rate,
            a.los_rate_ci95[0],
            a.los_rate_ci95[1],
            a.induced,
            a.unresolved,
            a.nmac,
            a.lowc,
            a.alert_rate,
            a.mean_extra_time_s,
            a.p95_extra_time_s
        );
    }
    let _ = writeln!(
        m,
        "\nLoS: the 3-D separation below r_ps. NMAC: the cylinder of the base's \
         `[separation]` (default 152.4 m wide, 30.48 m tall). LoWC: DO-365 DAA well \
         clear lost, as DAIDALUS defines it (DTHR, ZTHR, τ_mod; default Phase I). The risk ratio's interval is exact and \
         conditional: Clopper-Pearson on the arm's share x/(x + y) of the losses of \
         the arm (x) and of `none` (y), as a ratio; it errs wide, and covered 98 % of \
         2,400 synthetic campaigns with 0-20 losses in the arm. With no LoS in an arm, \
         its upper bound. Extra time: the difference of the estimated arrival times \
         (end time plus the remaining distance at v_d) against `none`.\n"
    );
    excursions_table(&mut m, s);
    let _ = writeln!(m, "![minimum separation](min-separation-cdf.svg)\n");
    let _ = writeln!(m, "![risk ratio](risk-ratio.svg)\n");
    for arm in equipped {
        let _ = writeln!(
            m,
            "![{arm}: miss against angle](miss-vs-angle-{}.svg)\n",
            file_safe(arm)
        );
    }
    m
}

/// The height and airspeed excursions per arm, which no loss counts.
fn excursions_table(m: &mut String, s: &Summary) {
    let _ = writeln!(
        m,
        "| arm | descent below start, p95 / max (m) | flights > {:.0} m below start | climb above start, p95 (m) | airspeed, max (m/s) |\n|---|---|---|---|---|",
        crate::campaign::DEEP_DESCENT_M
    );
    for (name, a) in &s.arms {
        let _ = writeln!(
            m,
            "| {name} | {:.1} / {:.1} | {} | {:.1} | {:.1} |",
            a.p95_descent_below_start_m,
            a.max_descent_below_start_m,
            a.descents_over_100_m,
            a.p95_climb_above_start_m,
            a.max_airspeed_m_s
        );
    }
    let grounded = s.arms.values().any(|a| a.ground_collisions.is_some());
    if grounded {
        ground_table(m, s);
    }
    let scored = if grounded {
        "The base's `[terrain]` scores them against its ground (the table above)."
    } else {
        "The base models no ground, so no metric above scores them."
    };
    let _ = writeln!(
        m,
        "\nExcursions: the ownship's height from its start and its airspeed, on the true \
         state at every plant step of the flight as flown (to arrival, the early end or \
         the duration). {scored}\n"
    );
}

/// With terrain: per arm, the flights that reached the ground and the
/// smallest height above it.
fn ground_table(m: &mut String, s: &Summary) {
    let _ = writeln!(
        m,
        "\n| arm | ground collisions | smallest height above the ground (m) |\n|---|---|---|"
    );
    for (name, a) in &s.arms {
        if let (Some(n), Some(h)) = (a.ground_collisions, a.min_height_m) {
            let _ = writeln!(m, "| {name} | {n} | {h:.1} |");
        }
    }
}

fn cdf(area: &DrawingArea<SVGBackend<'_>, Shift>, s: &Summary, rows: &[Row], r_ps: f64) -> Res<()> {
    let finite = |r: &&Row| r.outcome.min_separation_m.is_finite();
    let hi = rows
        .iter()
        .filter(finite)
        .map(|r| r.outcome.min_separation_m)
        .fold(r_ps, f64::max);
    let mut chart = ChartBuilder::on(area)
        .caption("minimum separation, per arm (CDF)", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..hi * 1.05, 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_desc("minimum separation (m)")
        .y_desc("share of encounters")
        .draw()?;
    for (k, name) in s.arms.keys().enumerate() {
        let mut d: Vec<f64> = rows
            .iter()
            .filter(|r| &r.arm == name)
            .filter(finite)
            .map(|r| r.outcome.min_separation_m)
            .collect();
        d.sort_by(f64::total_cmp);
        let n = d.len().max(1) as f64;
        let color = PALETTE[k % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(
                d.iter().enumerate().map(|(i, x)| (*x, (i + 1) as f64 / n)),
                color.stroke_width(2),
            ))?
            .label(name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .draw_series(LineSeries::new(
            vec![(r_ps, 0.0), (r_ps, 1.0)],
            BLACK.stroke_width(1),
        ))?
        .label("r_ps")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

fn ratios(area: &DrawingArea<SVGBackend<'_>, Shift>, s: &Summary) -> Res<()> {
    let arms: Vec<(&String, f64, [f64; 2])> = s
        .arms
        .iter()
        .filter_map(|(n, a)| {
            a.risk_ratio
                .map(|r| (n, r, a.risk_ratio_ci95.unwrap_or([r, r])))
        })
        .collect();
    let hi = arms.iter().map(|a| a.2[1]).fold(1.0, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(
            "risk ratio against none, with 95 % interval",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(-0.5..(arms.len() as f64 - 0.5), 0.0..hi)?;
    let labels: Vec<String> = arms.iter().map(|a| a.0.clone()).collect();
    chart
        .configure_mesh()
        .x_labels(arms.len().max(1))
        .x_label_formatter(&|x| labels.get(x.round() as usize).cloned().unwrap_or_default())
        .y_desc("risk ratio")
        .draw()?;
    for (i, (_, r, [lo, hi])) in arms.iter().enumerate() {
        let x = i as f64;
        let c = PALETTE[i % PALETTE.len()];
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, *lo), (x, *hi)],
            c.stroke_width(2),
        )))?;
        chart.draw_series(std::iter::once(Circle::new((x, *r), 5, c.filled())))?;
    }
    Ok(())
}

fn scatter(area: &DrawingArea<SVGBackend<'_>, Shift>, arm: &str, rows: &[Row]) -> Res<()> {
    let none: std::collections::BTreeMap<u64, bool> = rows
        .iter()
        .filter(|r| r.arm == "none")
        .map(|r| (r.draw.index, r.outcome.los))
        .collect();
    let mine: Vec<&Row> = rows.iter().filter(|r| r.arm == arm).collect();
    let hi = mine
        .iter()
        .map(|r| r.draw.horizontal_miss_m)
        .fold(1.0, f64::max)
        * 1.05;
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{arm}: drawn miss against approach angle"),
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..360.0, 0.0..hi)?;
    chart
        .configure_mesh()
        .x_desc("approach angle (deg)")
        .y_desc("drawn horizontal miss (m)")
        .draw()?;
    let classes = [
        ("no LoS in either", RGBColor(170, 170, 170)),
        ("resolved", PALETTE[2]),
        ("unresolved", PALETTE[1]),
        ("induced", PALETTE[4]),
    ];
    for (k, (label, color)) in classes.iter().enumerate() {
        let pts = mine.iter().filter(|r| {
            let base = none.get(&r.draw.index).copied().unwrap_or(false);
            let class = match (base, r.outcome.los) {
                (false, false) => 0,
                (true, false) => 1,
                (true, true) => 2,
                (false, true) => 3,
            };
            class == k
        });
        let color = *color;
        chart
            .draw_series(pts.map(|r| {
                let angle = r.draw.approach_angle_rad.to_degrees().rem_euclid(360.0);
                Circle::new((angle, r.draw.horizontal_miss_m), 3, color.filled())
            }))?
            .label(*label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
