//! The density sweep's plot (`los-per-flight-hour.svg`): each arm's losses
//! of separation per flight hour against the spawn rate, on a log scale,
//! with Garwood's 95 % interval; an arm with no loss at a density is drawn
//! as its interval's upper bound, an open triangle.

use crate::airspace_run::AirspaceSummary;
use plotters::coord::Shift;
use plotters::prelude::*;
use quatvo_io::plot::{PALETTE, Res};

/// Draws the sweep of `s` on `area`.
pub fn sweep(area: &DrawingArea<SVGBackend<'_>, Shift>, s: &AirspaceSummary) -> Res<()> {
    let rates: Vec<f64> = s.densities.iter().map(|d| d.rate_per_hour).collect();
    let x_hi = rates.iter().copied().fold(1.0, f64::max) * 1.1;
    let y = |d: &crate::airspace_run::DensitySummary, arm: &str| {
        let a = d.arms.get(arm)?;
        Some((a.los_per_flight_hour?, a.los_per_flight_hour_ci95?))
    };
    let highs = s
        .densities
        .iter()
        .flat_map(|d| d.arms.keys().filter_map(|k| y(d, k)));
    let y_hi = highs.map(|(_, ci)| ci[1]).fold(1.0, f64::max) * 2.0;
    let mut chart = ChartBuilder::on(area)
        .caption(
            "losses of separation per flight hour (95 %; ▽: none seen, upper bound)",
            ("sans-serif", 17),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x_hi, (1e-3..y_hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("spawn rate, flights per hour")
        .y_desc("losses per flight hour")
        .draw()?;
    let arms: Vec<&String> = s
        .densities
        .first()
        .map(|d| d.arms.keys().collect())
        .unwrap_or_default();
    for (i, arm) in arms.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let pts: Vec<(f64, f64, [f64; 2])> = s
            .densities
            .iter()
            .filter_map(|d| y(d, arm).map(|(v, ci)| (d.rate_per_hour, v, ci)))
            .collect();
        let line = pts.iter().map(|p| (p.0, p.1.max(1e-3)));
        chart
            .draw_series(LineSeries::new(line, c.stroke_width(2)))?
            .label(arm.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        for &(x, v, [lo, hi]) in &pts {
            let bar = vec![(x, lo.max(1e-3)), (x, hi.max(1e-3))];
            chart.draw_series(std::iter::once(PathElement::new(bar, c.stroke_width(1))))?;
            if v > 0.0 {
                chart.draw_series(std::iter::once(Circle::new((x, v), 4, c.filled())))?;
            } else {
                let t = TriangleMarker::new((x, hi), 6, c.stroke_width(2));
                chart.draw_series(std::iter::once(t))?;
            }
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
