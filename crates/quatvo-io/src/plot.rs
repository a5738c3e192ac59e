//! SVG plots of runs, laid out like the paper's figures (plotters, SVG
//! backend; text is laid out by plotters' built-in estimate, so no font
//! library is needed). Every file is written atomically.
//!
//! - [`write_run_plots`]: `trajectory.svg` (Fig. 9a: top and side views with
//!   the obstacle track and the no-avoidance path), `distance.svg` (Fig. 9b:
//!   separation against time with r_ps) and `states.svg` (Fig. 10a–h).
//! - [`write_comparison_plots`]: several runs of one encounter together
//!   (Fig. 11a–b): `comparison_trajectory.svg`, `comparison_distance.svg`.

use crate::atomic::write_atomic;
use glam::DVec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use quatvo_sim::SimError;
use quatvo_sim::obstacle::ObstacleTrack;
use quatvo_sim::record::Record;
use std::ops::Range;
use std::path::Path;

/// One run to plot.
#[derive(Clone, Copy, Debug)]
pub struct PlotRun<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Its records.
    pub records: &'a [Record],
}

/// What a run's plots show besides the run itself.
#[derive(Clone, Copy, Debug)]
pub struct PlotContext<'a> {
    /// Title prefix (the scenario name).
    pub title: &'a str,
    /// Obstacles at t = 0 (constant velocity).
    pub obstacles: &'a [ObstacleTrack],
    /// r_ps, m.
    pub protected_radius_m: f64,
    /// Destination p_d^n, m.
    pub goal_n: DVec3,
    /// The other UAVs' destinations, m (drawn like `goal_n`).
    pub other_goals_n: &'a [DVec3],
}

/// The plots' colours, in order.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];
const GREY: RGBColor = RGBColor(110, 110, 110);

/// What a drawing function returns.
pub type Res<T> = Result<T, Box<dyn std::error::Error>>;
/// A chart of distance (m) against time (s).
type DistanceChart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;
/// A projection of n-frame positions onto one plot axis, m.
type Axis = fn(DVec3) -> f64;
/// A named quantity of a record, for a time plot.
type Series<'a> = (&'a str, fn(&Record) -> f64);

fn io_err(path: &Path, e: impl std::fmt::Display) -> SimError {
    SimError::Output {
        path: path.display().to_string(),
        problem: format!("plot: {e}"),
    }
}

/// Draws into an SVG string of `size` and writes it atomically to `path`.
pub fn svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Res<()>,
) -> Result<(), SimError> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| io_err(path, e))?;
        draw(&root).map_err(|e| io_err(path, e))?;
        root.present().map_err(|e| io_err(path, e))?;
    }
    write_atomic(path, text.as_bytes())
}

/// A padded range holding every finite value of `vals` (and `extra`).
fn range(vals: impl Iterator<Item = f64>, extra: &[f64]) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.chain(extra.iter().copied()).filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo - pad)..(hi + pad)
}

/// Obstacle `o`'s track over `[0, t_end]`, n-frame: its two ends when it
/// flies at constant velocity, else 200 samples.
fn track(o: &ObstacleTrack, t_end: f64) -> Vec<DVec3> {
    let n = if o.is_constant() { 1 } else { 200 };
    (0..=n)
        .map(|k| o.at(t_end * k as f64 / n as f64).p_n)
        .collect()
}

/// Top view (east → right, north → up) or side view (north → right,
/// altitude → up) of several runs plus obstacle tracks.
fn trajectory_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    ctx: &PlotContext<'_>,
    runs: &[PlotRun<'_>],
    dashed_from: usize,
    top: bool,
) -> Res<()> {
    let (hx, hy): (Axis, Axis) = if top {
        (|p| p.y, |p| p.x)
    } else {
        (|p| p.x, |p| -p.z)
    };
    let t_end = runs
        .iter()
        .filter_map(|r| r.records.last().map(|x| x.t_s))
        .fold(0.0, f64::max);
    let mut pts: Vec<DVec3> = runs
        .iter()
        .flat_map(|r| r.records.iter().map(|x| x.p_n))
        .collect();
    for o in ctx.obstacles {
        pts.extend(track(o, t_end));
    }
    pts.push(ctx.goal_n);
    pts.extend(ctx.other_goals_n);
    let xr = range(pts.iter().map(|p| hx(*p)), &[]);
    let yr = range(pts.iter().map(|p| hy(*p)), &[]);
    let (title, xd, yd) = if top {
        ("top view", "east y (m)", "north x (m)")
    } else {
        ("side view", "north x (m)", "altitude -z (m)")
    };
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{}: {title}", ctx.title), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc(xd)
        .y_desc(yd)
        .label_style(("sans-serif", 13))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()?;
    for (i, r) in runs.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let line: Vec<(f64, f64)> = r.records.iter().map(|x| (hx(x.p_n), hy(x.p_n))).collect();
        if i >= dashed_from {
            chart
                .draw_series(DashedLineSeries::new(line, 6, 4, color.stroke_width(2)))?
                .label(r.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        } else {
            chart
                .draw_series(LineSeries::new(line, color.stroke_width(2)))?
                .label(r.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
    }
    for (k, o) in ctx.obstacles.iter().enumerate() {
        let line = track(o, t_end);
        let a = line[0];
        let s = chart.draw_series(DashedLineSeries::new(
            line.iter().map(|p| (hx(*p), hy(*p))).collect::<Vec<_>>(),
            2,
            4,
            GREY.stroke_width(2),
        ))?;
        if k == 0 {
            s.label("obstacle track")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREY.stroke_width(2)));
        }
        chart.draw_series(std::iter::once(Circle::new(
            (hx(a), hy(a)),
            4,
            GREY.filled(),
        )))?;
    }
    let starts = runs
        .iter()
        .take(dashed_from.max(1))
        .filter_map(|r| r.records.first());
    chart.draw_series(starts.map(|x| Circle::new((hx(x.p_n), hy(x.p_n)), 4, BLACK.filled())))?;
    let goals = std::iter::once(&ctx.goal_n).chain(ctx.other_goals_n);
    chart
        .draw_series(goals.map(|g| Cross::new((hx(*g), hy(*g)), 7, BLACK.stroke_width(2))))?
        .label("destination")
        .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

/// The nearest obstacle or other UAV of a record, m.
fn nearest_m(x: &Record) -> f64 {
    let uavs = x.uav_distances_m.iter().flatten();
    x.obstacle_distances_m
        .iter()
        .chain(uavs)
        .copied()
        .fold(f64::INFINITY, f64::min)
}

/// Each run's separation from its nearest obstacle or other UAV against
/// time, with r_ps (several UAVs: one line per UAV).
fn nearest_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    ctx: &PlotContext<'_>,
    runs: &[PlotRun<'_>],
) -> Res<()> {
    let all = || runs.iter().flat_map(|r| r.records.iter());
    let t_end = all().map(|x| x.t_s).fold(1.0, f64::max);
    let d_max = all()
        .map(nearest_m)
        .filter(|d| d.is_finite())
        .fold(ctx.protected_radius_m * 2.0, f64::max);
    distance_chart(
        area,
        ctx,
        "distance to the nearest obstacle or UAV",
        t_end,
        d_max,
        |chart| {
            for (i, r) in runs.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                let line = r.records.iter().map(|x| (x.t_s, nearest_m(x)));
                chart
                    .draw_series(LineSeries::new(
                        line.filter(|(_, d)| d.is_finite()),
                        color.stroke_width(2),
                    ))?
                    .label(r.label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
            Ok(())
        },
    )
}

/// A distance-against-time chart: the axes, the caller's series, r_ps
/// dashed and the legend.
fn distance_chart(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    ctx: &PlotContext<'_>,
    what: &str,
    t_end: f64,
    d_max: f64,
    series: impl FnOnce(&mut DistanceChart<'_, '_>) -> Res<()>,
) -> Res<()> {
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{}: {what}", ctx.title), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, 0.0..d_max * 1.05)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("distance (m)")
        .label_style(("sans-serif", 13))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()?;
    series(&mut chart)?;
    let r = ctx.protected_radius_m;
    chart
        .draw_series(DashedLineSeries::new(
            vec![(0.0, r), (t_end, r)],
            3,
            3,
            BLACK.stroke_width(1),
        ))?
        .label(format!("r_ps = {r} m"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

/// Separation from each obstacle against time, with r_ps.
fn distance_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    ctx: &PlotContext<'_>,
    runs: &[PlotRun<'_>],
    dashed_from: usize,
) -> Res<()> {
    let t_end = runs
        .iter()
        .filter_map(|r| r.records.last().map(|x| x.t_s))
        .fold(1.0, f64::max);
    let d_max = runs
        .iter()
        .flat_map(|r| {
            r.records
                .iter()
                .flat_map(|x| x.obstacle_distances_m.iter().copied())
        })
        .fold(ctx.protected_radius_m * 2.0, f64::max);
    distance_chart(area, ctx, "distance to obstacle", t_end, d_max, |chart| {
        for (i, r) in runs.iter().enumerate() {
            let n_obs = r
                .records
                .first()
                .map_or(0, |x| x.obstacle_distances_m.len());
            for k in 0..n_obs {
                // One colour per (run, obstacle) pair; later runs may also be dashed.
                let color = PALETTE[(i * n_obs + k) % PALETTE.len()];
                let line: Vec<(f64, f64)> = r
                    .records
                    .iter()
                    .map(|x| (x.t_s, x.obstacle_distances_m[k]))
                    .collect();
                let label = if n_obs > 1 {
                    format!("{} (obstacle {k})", r.label)
                } else {
                    r.label.to_owned()
                };
                let style = color.stroke_width(2);
                let s = if i >= dashed_from {
                    chart.draw_series(DashedLineSeries::new(line, 6, 4, style))?
                } else {
                    chart.draw_series(LineSeries::new(line, style))?
                };
                s.label(label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            }
        }
        Ok(())
    })
}

/// One Fig. 10 panel: several named series against time.
fn time_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    y_desc: &str,
    recs: &[Record],
    series: &[Series<'_>],
) -> Res<()> {
    let t_end = recs.last().map_or(1.0, |x| x.t_s.max(1e-3));
    let yr = range(series.iter().flat_map(|(_, f)| recs.iter().map(f)), &[0.0]);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..t_end, yr)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_desc)
        .label_style(("sans-serif", 12))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()?;
    for (i, (name, f)) in series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(
                recs.iter().map(|x| (x.t_s, f(x))),
                color.stroke_width(2),
            ))?
            .label(*name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    if series.len() > 1 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()?;
    }
    Ok(())
}

impl<'a> PlotContext<'a> {
    /// The context of `config`'s ownship.
    #[must_use]
    pub fn of(config: &'a quatvo_sim::SimConfig) -> Self {
        let g = config.ownship().guidance();
        Self {
            title: config.name(),
            obstacles: config.obstacles(),
            protected_radius_m: g.protected_radius_m,
            goal_n: g.goal_n,
            other_goals_n: &[],
        }
    }
}

/// The plots of a run of `config` from each UAV's recorder, in file
/// order: one UAV as [`write_run_plots_with_twin`]; several UAVs
/// `trajectory.svg` with every UAV in its own colour, `distance.svg` with
/// each UAV's nearest separation, and `states.svg` of the first UAV.
pub fn write_run_plots_all(
    dir: &Path,
    config: &quatvo_sim::SimConfig,
    recorders: &[quatvo_sim::observe::Recorder],
) -> Result<(), SimError> {
    let Some(first) = recorders.first() else {
        return Ok(());
    };
    if recorders.len() == 1 {
        return write_run_plots_with_twin(dir, config, &first.records);
    }
    let goals: Vec<DVec3> = config.uavs()[1..]
        .iter()
        .map(|u| u.guidance().goal_n)
        .collect();
    let ctx = PlotContext {
        other_goals_n: &goals,
        ..PlotContext::of(config)
    };
    let runs: Vec<PlotRun<'_>> = config
        .uavs()
        .iter()
        .zip(recorders)
        .map(|(u, r)| PlotRun {
            label: &u.spec().name,
            records: &r.records,
        })
        .collect();
    svg(&dir.join("trajectory.svg"), (1400, 650), |root| {
        let (l, r) = root.split_horizontally(700);
        trajectory_panel(&l, &ctx, &runs, usize::MAX, true)?;
        trajectory_panel(&r, &ctx, &runs, usize::MAX, false)
    })?;
    svg(&dir.join("distance.svg"), (900, 500), |root| {
        nearest_panel(root, &ctx, &runs)
    })?;
    write_states(dir, &first.records)
}

/// The ownship's records of `config` flown without avoidance, when there is
/// something to avoid (at most [`quatvo_sim::observe::PLOT_SAMPLES`] samples).
pub fn no_avoidance_twin(config: &quatvo_sim::SimConfig) -> Result<Option<Vec<Record>>, SimError> {
    if !config.avoids_anything() {
        return Ok(None);
    }
    let off = config.without_avoidance()?;
    let mut rec =
        quatvo_sim::observe::Recorder::bounded(&off, 0, quatvo_sim::observe::PLOT_SAMPLES);
    quatvo_sim::Simulation::new(&off)?.run_until(f64::INFINITY, &mut [&mut rec])?;
    Ok(Some(rec.records))
}

/// [`write_run_plots`] for `config`'s run `records`, with its
/// no-avoidance twin flown here.
pub fn write_run_plots_with_twin(
    dir: &Path,
    config: &quatvo_sim::SimConfig,
    records: &[Record],
) -> Result<(), SimError> {
    let twin = no_avoidance_twin(config)?;
    write_run_plots(dir, &PlotContext::of(config), records, twin.as_deref())
}

/// `trajectory.svg`, `distance.svg` and `states.svg` for one run, with the
/// same encounter flown without avoidance drawn dashed when given.
pub fn write_run_plots(
    dir: &Path,
    ctx: &PlotContext<'_>,
    run: &[Record],
    no_avoidance: Option<&[Record]>,
) -> Result<(), SimError> {
    let mut runs = vec![PlotRun {
        label: "UAV",
        records: run,
    }];
    if let Some(r) = no_avoidance {
        runs.push(PlotRun {
            label: "UAV without avoidance",
            records: r,
        });
    }
    svg(&dir.join("trajectory.svg"), (1400, 650), |root| {
        let (l, r) = root.split_horizontally(700);
        trajectory_panel(&l, ctx, &runs, 1, true)?;
        trajectory_panel(&r, ctx, &runs, 1, false)
    })?;
    if !ctx.obstacles.is_empty() {
        svg(&dir.join("distance.svg"), (900, 500), |root| {
            distance_panel(root, ctx, &runs, 1)
        })?;
    }
    write_states(dir, run)
}

/// `states.svg` (Fig. 10a–h) of one UAV's records.
fn write_states(dir: &Path, run: &[Record]) -> Result<(), SimError> {
    svg(&dir.join("states.svg"), (1400, 2000), |root| {
        let panels = root.split_evenly((5, 2));
        time_panel(
            &panels[0],
            "(a) mode flag Y",
            "Y",
            run,
            &[("Y", |x| f64::from(u8::from(x.avoiding)))],
        )?;
        time_panel(
            &panels[1],
            "(b) deflections",
            "deflection (deg)",
            run,
            &[
                ("aileron", |x| f64::to_degrees(x.surfaces_rad.x)),
                ("elevator", |x| f64::to_degrees(x.surfaces_rad.y)),
                ("rudder", |x| f64::to_degrees(x.surfaces_rad.z)),
            ],
        )?;
        time_panel(
            &panels[2],
            "(c) thrust",
            "thrust (N)",
            run,
            &[("T_x", |x| x.thrust_n)],
        )?;
        time_panel(
            &panels[3],
            "(d) attitude error q*_ds",
            "q* (-)",
            run,
            &[
                ("q*0", |x| x.q_star.x),
                ("q*1", |x| x.q_star.y),
                ("q*2", |x| x.q_star.z),
                ("q*3", |x| x.q_star.w),
            ],
        )?;
        time_panel(
            &panels[4],
            "(e) rate error s = w_nb - w_ref",
            "rate error (rad/s)",
            run,
            &[
                ("p", |x| x.rate_error_b.x),
                ("q", |x| x.rate_error_b.y),
                ("r", |x| x.rate_error_b.z),
            ],
        )?;
        time_panel(
            &panels[5],
            "(f) velocity, n-frame",
            "velocity (m/s)",
            run,
            &[
                ("v_x north", |x| x.v_n.x),
                ("v_y east", |x| x.v_n.y),
                ("v_z down", |x| x.v_n.z),
            ],
        )?;
        time_panel(
            &panels[6],
            "(g) attitude",
            "angle (deg)",
            run,
            &[
                ("roll", |x| f64::to_degrees(x.euler_rad.x)),
                ("pitch", |x| f64::to_degrees(x.euler_rad.y)),
                ("yaw", |x| f64::to_degrees(x.euler_rad.z)),
            ],
        )?;
        time_panel(
            &panels[7],
            "(h) angle of attack and sideslip",
            "angle (deg)",
            run,
            &[
                ("alpha", |x| f64::to_degrees(x.alpha_rad)),
                ("beta", |x| f64::to_degrees(x.beta_rad)),
            ],
        )?;
        time_panel(
            &panels[8],
            "(i) airspeed and ground speed",
            "speed (m/s)",
            run,
            &[
                ("airspeed", |x| x.speed_m_s),
                ("ground speed", |x| x.v_n.length()),
            ],
        )?;
        time_panel(
            &panels[9],
            "(j) wind at the UAV, n-frame",
            "wind (m/s)",
            run,
            &[
                ("north", |x| x.wind_n.x),
                ("east", |x| x.wind_n.y),
                ("down", |x| x.wind_n.z),
            ],
        )
    })
}

/// Several runs of one encounter together (Fig. 11a–b):
/// `comparison_trajectory.svg` and `comparison_distance.svg`.
pub fn write_comparison_plots(
    dir: &Path,
    ctx: &PlotContext<'_>,
    runs: &[PlotRun<'_>],
) -> Result<(), SimError> {
    svg(
        &dir.join("comparison_trajectory.svg"),
        (1400, 650),
        |root| {
            let (l, r) = root.split_horizontally(700);
            trajectory_panel(&l, ctx, runs, usize::MAX, true)?;
            trajectory_panel(&r, ctx, runs, usize::MAX, false)
        },
    )?;
    svg(&dir.join("comparison_distance.svg"), (900, 500), |root| {
        distance_panel(root, ctx, runs, usize::MAX)
    })
}
