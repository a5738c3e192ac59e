//! An airspace run's plots: the density sweep (`los-per-flight-hour.svg`:
//! each arm's losses of separation per flight hour against the spawn rate,
//! on a log scale, with Garwood's 95 % interval; an arm with no loss at a
//! density is drawn as its interval's upper bound, an open triangle), and
//! each cell's top view (`top-view.svg`: the sector, every flight's track,
//! and where each loss of separation was closest).

use crate::airspace_run::AirspaceSummary;
use crate::airspace_tracks::Tracks;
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

/// The top view's size in pixels for a sector `north` × `east` m: 900
/// across the longer side.
#[must_use]
pub fn top_view_size(north_m: [f64; 2], east_m: [f64; 2]) -> (u32, u32) {
    let (h, w) = (north_m[1] - north_m[0], east_m[1] - east_m[0]);
    let scale = 820.0 / h.max(w).max(1.0);
    let px = |x: f64| (x * scale).clamp(120.0, 820.0) as u32;
    (px(w) + 80, px(h) + 80)
}

/// Draws `tracks` over the sector (`north_m`, `east_m`) on `area`, east to
/// the right and north up, in km; `title` heads it.
pub fn top_view(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    tracks: &Tracks,
    (north_m, east_m): ([f64; 2], [f64; 2]),
    title: &str,
) -> Res<()> {
    let km = |r: [f64; 2]| {
        let pad = 0.02 * (r[1] - r[0]);
        (r[0] - pad) / 1e3..(r[1] + pad) / 1e3
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 15))
        .margin(10)
        .x_label_area_size(34)
        .y_label_area_size(44)
        .build_cartesian_2d(km(east_m), km(north_m))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("east, km")
        .y_desc("north, km")
        .draw()?;
    let corners = [
        (east_m[0], north_m[0]),
        (east_m[1], north_m[0]),
        (east_m[1], north_m[1]),
        (east_m[0], north_m[1]),
        (east_m[0], north_m[0]),
    ]
    .map(|(e, n)| (e / 1e3, n / 1e3));
    chart.draw_series(std::iter::once(PathElement::new(
        corners.to_vec(),
        BLACK.stroke_width(1),
    )))?;
    // Fainter lines for more tracks, so that a dense sector stays legible.
    let n = tracks.all().count().max(1) as f64;
    let line = PALETTE[0]
        .mix((40.0 / n).sqrt().clamp(0.1, 0.5))
        .stroke_width(1);
    chart.draw_series(tracks.all().filter(|t| t.points.len() > 1).map(|t| {
        let pts = t
            .points
            .iter()
            .map(|p| (f64::from(p[1]) / 1e3, f64::from(p[0]) / 1e3));
        PathElement::new(pts.collect::<Vec<_>>(), line)
    }))?;
    let red = PALETTE[1].stroke_width(2);
    chart.draw_series(
        tracks
            .losses
            .iter()
            .map(|p| Cross::new((f64::from(p[1]) / 1e3, f64::from(p[0]) / 1e3), 4, red)),
    )?;
    Ok(())
}
