//! The scenario keys renamed in 0.1 so that every key carries its unit
//! (`duration` → `duration_s`) and vectors their frame (`position` →
//! `position_n_m`). A file or dict that still uses an old name loads, with
//! one [`RenamedKey`] per old key for the caller to show as a warning;
//! the old names go in the next minor version. This list is the only
//! place old names appear: the schema, the JSON Schema and
//! docs/scenarios.md know only the new ones.

/// Old → new key names of one table.
type Renames = &'static [(&'static str, &'static str)];

const TIME: Renames = &[
    ("duration", "duration_s"),
    ("plant_step", "plant_step_s"),
    ("control_period", "control_period_s"),
    ("guidance_period", "guidance_period_s"),
    ("record_interval", "record_interval_s"),
];
const AIRCRAFT: Renames = &[
    ("position", "position_n_m"),
    ("velocity_body", "velocity_b_m_s"),
    ("body_rates", "rates_b_rad_s"),
];
const GOAL: Renames = &[
    ("position", "position_n_m"),
    ("arrival_radius", "arrival_radius_m"),
    ("speed", "speed_m_s"),
];
const AVOIDANCE: Renames = &[
    ("protected_radius", "protected_radius_m"),
    ("safe_distance", "safe_distance_m"),
    ("lookahead_time", "lookahead_time_s"),
];
const GUIDANCE: Renames = &[("heading_time", "heading_time_s")];
const TERRAIN: Renames = &[
    ("ground_altitude", "ground_altitude_m"),
    ("floor_height", "floor_height_m"),
];
const CONTROL: Renames = &[("max_thrust", "max_thrust_n")];
const OBSTACLE: Renames = &[
    ("position", "position_n_m"),
    ("velocity", "velocity_n_m_s"),
    ("waypoints", "waypoints_s_m"),
    ("protected_radius", "protected_radius_m"),
];
const SENSING: Renames = &[
    ("position_sigma", "position_sigma_m"),
    ("velocity_sigma", "velocity_sigma_m_s"),
    ("range", "range_m"),
    ("period", "period_s"),
    ("latency", "latency_s"),
    ("filter_accel_sigma", "filter_accel_sigma_m_s2"),
];
const WIND: Renames = &[("steady", "steady_n_m_s")];

/// The tables of a scenario (or of one `[[uavs]]` entry) and their renames.
const SECTIONS: &[(&str, Renames)] = &[
    ("time", TIME),
    ("aircraft", AIRCRAFT),
    ("goal", GOAL),
    ("avoidance", AVOIDANCE),
    ("guidance", GUIDANCE),
    ("terrain", TERRAIN),
    ("control", CONTROL),
    ("sensing", SENSING),
    ("wind", WIND),
];

pub use quatvo_sim::RenamedKey;

/// Both an old key and its new name were given: (the old key, the problem).
pub(crate) type Clash = (String, String);

/// Renames every old key of a scenario's top-level table in place.
pub(crate) fn rename_old_keys(root: &mut toml::Table) -> Result<Vec<RenamedKey>, Clash> {
    let mut out = Vec::new();
    for (section, renames) in SECTIONS {
        if let Some(toml::Value::Table(t)) = root.get_mut(*section) {
            rename(t, section, renames, &mut out)?;
        }
    }
    each_table(root, "obstacles", |t, at| {
        rename(t, &at, OBSTACLE, &mut out)
    })?;
    let mut uav_keys = Vec::new();
    each_table(root, "uavs", |t, at| {
        for (section, renames) in [("aircraft", AIRCRAFT), ("goal", GOAL)] {
            if let Some(toml::Value::Table(s)) = t.get_mut(section) {
                rename(s, &format!("{at}.{section}"), renames, &mut uav_keys)?;
            }
        }
        Ok(())
    })?;
    out.append(&mut uav_keys);
    Ok(out)
}

/// Calls `f` on each table of the array `key` with its path (`key[i]`).
fn each_table(
    root: &mut toml::Table,
    key: &str,
    mut f: impl FnMut(&mut toml::Table, String) -> Result<(), Clash>,
) -> Result<(), Clash> {
    if let Some(toml::Value::Array(items)) = root.get_mut(key) {
        for (i, item) in items.iter_mut().enumerate() {
            if let toml::Value::Table(t) = item {
                f(t, format!("{key}[{i}]"))?;
            }
        }
    }
    Ok(())
}

fn rename(
    t: &mut toml::Table,
    at: &str,
    renames: Renames,
    out: &mut Vec<RenamedKey>,
) -> Result<(), Clash> {
    for (old, new) in renames {
        let Some(v) = t.remove(*old) else { continue };
        if t.contains_key(*new) {
            let problem = format!("is the old name of `{at}.{new}`, which is also given; keep one");
            return Err((format!("{at}.{old}"), problem));
        }
        t.insert((*new).to_owned(), v);
        out.push(RenamedKey {
            old: format!("{at}.{old}"),
            new: format!("{at}.{new}"),
        });
    }
    Ok(())
}
