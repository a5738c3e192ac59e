//! DAIDALUS encounter files (`.daa`): reading both forms, writing the
//! Euclidean one, and turning an encounter into a scenario.
//!
//! The format (NASA DAIDALUS): a header row of column names, an optional
//! units row (`[deg] [ft] [knot] …`, or `unitless`), then one row per
//! aircraft per time; fields are separated by commas and/or blanks; `#`
//! starts a comment line. The first aircraft named is the ownship. Two
//! forms:
//! - Euclidean: `sx sy sz vx vy vz` (x east, y north, z up; without a units
//!   row nmi, nmi, ft, knot, knot, fpm);
//! - geodetic: `lat lon alt trk gs vs` (track clockwise from true north;
//!   without a units row deg, deg, ft, deg, knot, fpm);
//!
//! and a `time` column (s without a units row). Geodetic states go into
//! the local NED frame whose origin is the ownship's first latitude and
//! longitude at height 0 (WGS-84, [`crate::geodesy`]), so NED down is minus
//! the altitude.

use crate::geodesy::{Geodetic, LocalNed};
use glam::DVec3;
use std::fmt::Write as _;

/// What is wrong with a `.daa` file; every message names the line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DaaError {
    /// No header row.
    #[error("no header row (column names) was found")]
    NoHeader,
    /// The header lacks a column.
    #[error(
        "the header has no `{0}` column (a .daa file needs `name`, `time`, and `sx sy sz vx vy vz` or `lat lon alt trk gs vs`)"
    )]
    MissingColumn(&'static str),
    /// A unit is not known for its column.
    #[error("units row: `{unit}` is not a unit of column `{column}`")]
    Unit {
        /// The column.
        column: String,
        /// The unit as written.
        unit: String,
    },
    /// A row is malformed.
    #[error("line {line}: {problem}")]
    Row {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        problem: String,
    },
    /// No aircraft rows.
    #[error("no aircraft rows")]
    Empty,
    /// The units row does not give one unit per column.
    #[error("units row: lists {units} units, the header names {columns} columns")]
    UnitCount {
        /// Units listed.
        units: usize,
        /// Columns named.
        columns: usize,
    },
}

/// One aircraft's state at one time: n-frame (NED), m, m/s, s.
#[derive(Clone, Debug, PartialEq)]
pub struct DaaState {
    /// The aircraft's name.
    pub name: String,
    /// Time, s.
    pub t_s: f64,
    /// Position p^n, m.
    pub p_n: DVec3,
    /// Velocity v^n, m/s.
    pub v_n: DVec3,
}

/// A parsed `.daa` file in the n-frame.
#[derive(Clone, Debug, PartialEq)]
pub struct DaaFile {
    /// Every state, in file order.
    pub states: Vec<DaaState>,
    /// The geodetic origin of the n-frame (geodetic files only).
    pub origin: Option<Geodetic>,
}

impl DaaFile {
    /// The ownship's name (the first row's).
    #[must_use]
    pub fn ownship(&self) -> &str {
        self.states.first().map_or("", |s| s.name.as_str())
    }

    /// The names of the aircraft, ownship first, in order of appearance.
    #[must_use]
    pub fn names(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for s in &self.states {
            if !out.contains(&s.name.as_str()) {
                out.push(&s.name);
            }
        }
        out
    }

    /// One aircraft's states, in time order ([`read_daa`] refuses a file
    /// whose times go back or repeat an aircraft's time).
    #[must_use]
    pub fn track(&self, name: &str) -> Vec<&DaaState> {
        self.states.iter().filter(|s| s.name == name).collect()
    }
}

/// The columns a form needs, and their units when no units row is given.
const EUCLIDEAN: [(&str, &str); 6] = [
    ("sx", "nmi"),
    ("sy", "nmi"),
    ("sz", "ft"),
    ("vx", "knot"),
    ("vy", "knot"),
    ("vz", "fpm"),
];
const GEODETIC: [(&str, &str); 6] = [
    ("lat", "deg"),
    ("lon", "deg"),
    ("alt", "ft"),
    ("trk", "deg"),
    ("gs", "knot"),
    ("vs", "fpm"),
];

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Length,
    Speed,
    Angle,
    Time,
}

fn kind_of(column: &str) -> Kind {
    match column {
        "sx" | "sy" | "sz" | "alt" => Kind::Length,
        "vx" | "vy" | "vz" | "gs" | "vs" => Kind::Speed,
        "lat" | "lon" | "trk" => Kind::Angle,
        _ => Kind::Time,
    }
}

/// The SI factor of `unit` for a column of `kind` (angles to radians).
fn factor(kind: Kind, unit: &str) -> Option<f64> {
    let u = unit
        .trim_start_matches('[')
        .trim_end_matches(']')
        .to_ascii_lowercase();
    let ft = 0.3048;
    Some(match (kind, u.as_str()) {
        (Kind::Length, "m") => 1.0,
        (Kind::Length, "km") => 1000.0,
        (Kind::Length, "ft") => ft,
        (Kind::Length, "nmi" | "nm") => 1852.0,
        (Kind::Length, "mi") => 1609.344,
        (Kind::Speed, "m/s" | "mps") => 1.0,
        (Kind::Speed, "knot" | "kn" | "kts" | "kt") => 1852.0 / 3600.0,
        (Kind::Speed, "fpm" | "ft/min") => ft / 60.0,
        (Kind::Speed, "ft/s" | "fps") => ft,
        (Kind::Speed, "km/h" | "kph") => 1.0 / 3.6,
        (Kind::Speed, "mph") => 1609.344 / 3600.0,
        (Kind::Angle, "deg") => core::f64::consts::PI / 180.0,
        (Kind::Angle, "rad") => 1.0,
        (Kind::Time, "s") => 1.0,
        (Kind::Time, "ms") => 1e-3,
        (Kind::Time, "min") => 60.0,
        (Kind::Time, "h" | "hr") => 3600.0,
        _ => return None,
    })
}

fn fields(line: &str) -> Vec<&str> {
    line.split([',', ' ', '\t'])
        .map(str::trim)
        .filter(|f| !f.is_empty())
        .collect()
}

/// The columns in use: their positions and SI factors.
struct Layout {
    name: usize,
    time: (usize, f64),
    geodetic: bool,
    six: [(usize, f64); 6],
}

fn layout(header: &[String], units: Option<&[&str]>) -> Result<Layout, DaaError> {
    let find = |c: &'static str| {
        header
            .iter()
            .position(|h| h == c)
            .ok_or(DaaError::MissingColumn(c))
    };
    let geodetic = header.iter().any(|h| h == "lat");
    let form = if geodetic { GEODETIC } else { EUCLIDEAN };
    let unit_of = |i: usize, column: &str, default: &str| -> Result<f64, DaaError> {
        let u = units.and_then(|u| u.get(i).copied()).unwrap_or(default);
        factor(kind_of(column), u).ok_or_else(|| DaaError::Unit {
            column: column.to_owned(),
            unit: u.to_owned(),
        })
    };
    let mut six = [(0, 0.0); 6];
    for (k, (c, default)) in form.iter().enumerate() {
        let i = find(c)?;
        six[k] = (i, unit_of(i, c, default)?);
    }
    let t = find("time")?;
    Ok(Layout {
        name: find("name")?,
        time: (t, unit_of(t, "time", "s")?),
        geodetic,
        six,
    })
}

/// Whether a row is a units row.
fn is_units(f: &[&str]) -> bool {
    !f.is_empty()
        && f.iter().all(|x| {
            x.starts_with('[')
                || x.eq_ignore_ascii_case("unitless")
                || x.eq_ignore_ascii_case("none")
        })
}

/// Reads `.daa` text into the n-frame. Rows must come in time order (as
/// DAIDALUS's file walker reads them: all aircraft at one time, then the
/// next), with one row per aircraft and time.
pub fn read_daa(text: &str) -> Result<DaaFile, DaaError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#') && !l.contains('='));
    let (_, header) = lines.next().ok_or(DaaError::NoHeader)?;
    let header: Vec<String> = fields(header)
        .iter()
        .map(|h| h.to_ascii_lowercase())
        .collect();
    let mut rows: Vec<(usize, Vec<&str>)> = lines.map(|(n, l)| (n, fields(l))).collect();
    let units = match rows.first() {
        Some((_, f)) if is_units(f) => Some(rows.remove(0).1),
        _ => None,
    };
    if let Some(u) = &units {
        // `unitless` alone stands for every column.
        let all_unitless = u.len() == 1 && !u[0].starts_with('[');
        if u.len() != header.len() && !all_unitless {
            return Err(DaaError::UnitCount {
                units: u.len(),
                columns: header.len(),
            });
        }
    }
    let lay = layout(&header, units.as_deref())?;
    let mut raw = Vec::with_capacity(rows.len());
    for (line, f) in &rows {
        let row = parse_row(*line, f, &header, &lay)?;
        check_order(*line, &row, &raw, &rows)?;
        raw.push(row);
    }
    let origin = match raw.first().ok_or(DaaError::Empty)?.1 {
        Position::Geodetic(g) => Some(Geodetic { height_m: 0.0, ..g }),
        Position::Ned(_) => None,
    };
    let frame = origin.map(LocalNed::new);
    let states = raw
        .into_iter()
        .map(|(name, pos, v, t_s)| {
            let (p_n, v_n) = match (pos, &frame) {
                (Position::Geodetic(g), Some(f)) => (f.to_ned(&g), f.velocity_to_ned(&g, v)),
                (Position::Geodetic(_), None) => unreachable!("a geodetic file has an origin"),
                (Position::Ned(p), _) => (p, v),
            };
            DaaState {
                name,
                t_s,
                p_n,
                v_n,
            }
        })
        .collect();
    Ok(DaaFile { states, origin })
}

/// Refuses a row earlier than the one before it, or a second row of one
/// aircraft at one time.
fn check_order(
    line: usize,
    row: &(String, Position, DVec3, f64),
    before: &[(String, Position, DVec3, f64)],
    rows: &[(usize, Vec<&str>)],
) -> Result<(), DaaError> {
    let bad = |problem: String| DaaError::Row { line, problem };
    if let Some(last) = before.last()
        && row.3 < last.3
    {
        return Err(bad(format!(
            "time {} s is earlier than the row before (rows must be in time order)",
            row.3
        )));
    }
    // Rows of one time are together, so a repeat is among the last ones.
    let mut same_time = before
        .iter()
        .enumerate()
        .rev()
        .take_while(|(_, r)| r.3 == row.3);
    if let Some((k, _)) = same_time.find(|(_, r)| r.0 == row.0) {
        return Err(bad(format!(
            "repeats aircraft `{}` at time {} s (line {})",
            row.0, row.3, rows[k].0
        )));
    }
    Ok(())
}

/// A row's position as written.
#[derive(Clone, Copy)]
enum Position {
    Geodetic(Geodetic),
    /// The Euclidean form, already in NED, m.
    Ned(DVec3),
}

/// One row: the name, the position, the velocity (local NED, m/s), the
/// time (s).
fn parse_row(
    line: usize,
    f: &[&str],
    header: &[String],
    lay: &Layout,
) -> Result<(String, Position, DVec3, f64), DaaError> {
    let bad = |problem: String| DaaError::Row { line, problem };
    if f.len() < header.len() {
        return Err(bad(format!(
            "has {} fields, the header names {}",
            f.len(),
            header.len()
        )));
    }
    let num = |(i, k): (usize, f64)| -> Result<f64, DaaError> {
        let v: f64 = f[i].parse().map_err(|_| {
            bad(format!(
                "column `{}`: `{}` is not a number",
                header[i], f[i]
            ))
        })?;
        if !v.is_finite() || v.abs() > 1e9 {
            return Err(bad(format!(
                "column `{}`: `{}` is out of range",
                header[i], f[i]
            )));
        }
        Ok(v * k)
    };
    let x: Vec<f64> = lay.six.iter().map(|c| num(*c)).collect::<Result<_, _>>()?;
    let t = num(lay.time)?;
    let name = f[lay.name].to_owned();
    if lay.geodetic {
        if x[0].abs() > core::f64::consts::FRAC_PI_2 {
            return Err(bad("latitude beyond ±90°".into()));
        }
        if x[1].abs() > core::f64::consts::PI {
            return Err(bad("longitude beyond ±180°".into()));
        }
        let g = Geodetic {
            lat_rad: x[0],
            lon_rad: x[1],
            height_m: x[2],
        };
        let (s, c) = x[3].sin_cos();
        let v = DVec3::new(x[4] * c, x[4] * s, -x[5]);
        Ok((name, Position::Geodetic(g), v, t))
    } else {
        // x east, y north, z up → NED.
        let p = DVec3::new(x[1], x[0], -x[2]);
        Ok((name, Position::Ned(p), DVec3::new(x[4], x[3], -x[5]), t))
    }
}

/// The header and units rows of the Euclidean form in SI units, as
/// [`DaaWriter`] writes them.
pub const EUCLIDEAN_SI_HEADER: &str =
    "NAME sx sy sz vx vy vz time\n[none] [m] [m] [m] [m/s] [m/s] [m/s] [s]\n";

/// Writes states in the Euclidean form, SI units (x east, y north, z up),
/// four decimals.
#[derive(Default)]
pub struct DaaWriter {
    text: String,
}

impl DaaWriter {
    /// A file with its header.
    #[must_use]
    pub fn new() -> Self {
        Self {
            text: EUCLIDEAN_SI_HEADER.to_owned(),
        }
    }

    /// One row. A name's blanks and commas become `_`.
    pub fn row(&mut self, name: &str, t_s: f64, p_n: DVec3, v_n: DVec3) {
        let name: String = name
            .chars()
            .map(|c| {
                if c == ',' || c.is_whitespace() {
                    '_'
                } else {
                    c
                }
            })
            .collect();
        let _ = writeln!(
            self.text,
            "{name}, {:.4}, {:.4}, {:.4}, {:.4}, {:.4}, {:.4}, {:.4}",
            p_n.y, p_n.x, -p_n.z, v_n.y, v_n.x, -v_n.z, t_s
        );
    }

    /// The text.
    #[must_use]
    pub fn finish(self) -> String {
        self.text
    }
}

/// The run's traffic as a `.daa` file: at every recorded sample, each
/// flying UAV (the first UAV is the ownship) and every obstacle
/// (`obstacle<i>`), in the Euclidean form ([`DaaWriter`]).
pub struct DaaTraffic {
    names: Vec<String>,
    writer: DaaWriter,
    last_t: Option<f64>,
}

impl DaaTraffic {
    /// The recorder for `config`.
    #[must_use]
    pub fn new(config: &quatvo_sim::SimConfig) -> Self {
        Self {
            names: config
                .uavs()
                .iter()
                .map(|u| u.spec().name.clone())
                .collect(),
            writer: DaaWriter::new(),
            last_t: None,
        }
    }

    /// The file's text.
    #[must_use]
    pub fn finish(self) -> String {
        self.writer.finish()
    }
}

impl quatvo_sim::Observer for DaaTraffic {
    fn on_step(&mut self, v: &quatvo_sim::StepView<'_>) -> Result<(), quatvo_sim::SimError> {
        if !v.record_due {
            return Ok(());
        }
        let s = v.state;
        self.writer.row(&self.names[v.uav], v.t_s, s.p_n, s.v_n());
        if self.last_t != Some(v.t_s) {
            self.last_t = Some(v.t_s);
            for (i, st) in v.obstacle_states.iter().enumerate() {
                self.writer
                    .row(&format!("obstacle{i}"), v.t_s, st.p_n, st.v_n);
            }
        }
        Ok(())
    }
}

/// A scenario made from a `.daa` encounter and a template.
#[derive(Clone, Debug)]
pub struct Imported {
    /// The scenario (its recorded tracks name the files below).
    pub scenario: crate::ScenarioFile,
    /// Each recorded track: its file name (beside the scenario) and CSV
    /// text.
    pub tracks: Vec<(String, String)>,
    /// Things the user should know (a speed far from the template's).
    pub notes: Vec<String>,
}

/// Turns `daa` into a scenario: the ownship's first state becomes the
/// start (wings level, the body along the velocity) and its goal lies
/// ahead along its first track, as far as the template's goal lies from its
/// start, at the same altitude, flown at the ownship's speed; every other
/// aircraft becomes an intruder: a recorded track (`<stem>-<name>.csv`) if
/// it has two or more states, else constant velocity. Times start at the
/// ownship's first. The template gives everything else; its obstacles and
/// further UAVs are dropped.
pub fn to_scenario(
    daa: &DaaFile,
    template: &crate::ScenarioFile,
    stem: &str,
) -> Result<Imported, DaaError> {
    let own = daa.track(daa.ownship());
    let first = *own.first().ok_or(DaaError::Empty)?;
    let t0 = first.t_s;
    let mut sc = template.clone();
    let speed = first.v_n.length();
    if !(speed > 1.0) {
        return Err(DaaError::Row {
            line: 0,
            problem: format!(
                "the ownship `{}` must fly faster than 1 m/s at its first state",
                first.name
            ),
        });
    }
    let (psi, theta) = (
        first.v_n.y.atan2(first.v_n.x),
        (-first.v_n.z).atan2(first.v_n.x.hypot(first.v_n.y)),
    );
    let q = glam::DQuat::from_euler(glam::EulerRot::ZYX, psi, theta, 0.0);
    let start = DVec3::from_array(template.aircraft.position_n_m);
    let reach = (DVec3::from_array(template.goal.position_n_m) - start)
        .length()
        .max(100.0);
    let goal = first.p_n + DVec3::new(psi.cos(), psi.sin(), 0.0) * reach;
    sc.aircraft.position_n_m = first.p_n.to_array();
    sc.aircraft.velocity_b_m_s = [speed, 0.0, 0.0];
    sc.aircraft.attitude = [q.w, q.x, q.y, q.z];
    sc.aircraft.rates_b_rad_s = [0.0; 3];
    sc.goal.position_n_m = goal.to_array();
    let mut notes = Vec::new();
    if (speed / template.goal.speed_m_s - 1.0).abs() > 0.25 {
        notes.push(format!(
            "the ownship flies at {speed:.1} m/s, the template's aircraft at {:.1} m/s: `goal.speed_m_s` is {speed:.1}",
            template.goal.speed_m_s
        ));
    }
    sc.goal.speed_m_s = speed;
    sc.uavs.clear();
    sc.obstacles.clear();
    let mut tracks = Vec::new();
    for name in daa.names().into_iter().skip(1) {
        let tr = daa.track(name);
        if tr.len() == 1 {
            let s = tr[0];
            let p0 = s.p_n - s.v_n * (s.t_s - t0);
            sc.obstacles
                .push(crate::scenario::ObstacleSection::constant(
                    p0.to_array(),
                    s.v_n.to_array(),
                ));
            continue;
        }
        let file = format!("{stem}-{}.csv", file_safe(name));
        let mut csv = crate::scenario::TRACK_HEADER.join(",");
        csv.push('\n');
        for s in &tr {
            let _ = writeln!(csv, "{},{},{},{}", s.t_s - t0, s.p_n.x, s.p_n.y, s.p_n.z);
        }
        sc.obstacles.push(crate::scenario::ObstacleSection {
            track: Some(file.clone()),
            ..Default::default()
        });
        tracks.push((file, csv));
    }
    Ok(Imported {
        scenario: sc,
        tracks,
        notes,
    })
}

/// A name as a plain file-name component.
fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// DAIDALUS units: 1 nmi = 1852 m, 1 knot = 1852/3600 m/s, 1 fpm =
    /// 0.00508 m/s, 1 ft = 0.3048 m; x east, y north, z up.
    #[test]
    fn euclidean_units_and_axes() {
        let text = "NAME sx sy sz vx vy vz time\n\
                    [none] [nmi] [nmi] [ft] [knot] [knot] [fpm] [s]\n\
                    own, 1.0, 2.0, 1000.0, 100.0, 0.0, 500.0, 0.0\n";
        let f = read_daa(text).unwrap();
        let s = &f.states[0];
        assert!((s.p_n - DVec3::new(3704.0, 1852.0, -304.8)).length() < 1e-9);
        assert!((s.v_n - DVec3::new(0.0, 51.444_444_444, -2.54)).length() < 1e-6);
    }

    #[test]
    fn bad_files_name_the_line_or_column() {
        let e = read_daa("NAME sx sy sz vx vy time\nown 0 0 0 0 0 0\n").unwrap_err();
        assert_eq!(e, DaaError::MissingColumn("vz"));
        let e = read_daa(
            "NAME sx sy sz vx vy vz time\n[none] [m] [m] [furlong] [m/s] [m/s] [m/s] [s]\n",
        )
        .unwrap_err();
        assert!(matches!(e, DaaError::Unit { .. }), "{e}");
        let e = read_daa("NAME sx sy sz vx vy vz time\nown 0 0 x 0 0 0 0\n").unwrap_err();
        assert!(e.to_string().starts_with("line 2: column `sz`"), "{e}");
        let e = read_daa("NAME sx sy sz vx vy vz time\nown 0 0 nan 0 0 0 0\n").unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
        assert_eq!(read_daa("# only a comment\n"), Err(DaaError::NoHeader));
    }
}
