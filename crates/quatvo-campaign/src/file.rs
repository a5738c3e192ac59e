//! Campaign files (`scenarios/campaigns/*.toml`): the schema, a public
//! interface, and its validation. Every error names the key.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The most encounters one campaign may fly.
pub const MAX_ENCOUNTERS: u64 = 100_000_000;

pub use crate::error::CampaignError;

/// A drawn quantity: one number, or a uniform `[min, max]` range.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Span {
    /// Always this value.
    Fixed(f64),
    /// Uniform on `[min, max]`.
    Uniform([f64; 2]),
}

impl Span {
    /// The value at `u` in [0, 1).
    #[must_use]
    pub fn at(&self, u: f64) -> f64 {
        match *self {
            Span::Fixed(v) => v,
            Span::Uniform([lo, hi]) => lo + (hi - lo) * u,
        }
    }

    fn bounds(&self) -> (f64, f64) {
        match *self {
            Span::Fixed(v) => (v, v),
            Span::Uniform([lo, hi]) => (lo, hi),
        }
    }
}

/// `[geometry]`: the encounter at its closest point of approach, against
/// the ownship's unequipped path.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySection {
    /// Time of the closest approach from the start, s.
    pub time_to_cpa_s: Span,
    /// Horizontal miss distance at the horizontal CPA, m (≥ 0; the side is
    /// drawn).
    pub horizontal_miss_m: Span,
    /// Vertical miss distance there, m (positive: the intruder above).
    pub vertical_miss_m: Span,
    /// The intruder's course relative to the ownship's at CPA, degrees.
    pub approach_angle_deg: Span,
    /// The intruder's horizontal speed, m/s.
    pub intruder_speed_m_s: Span,
    /// The intruder's climb rate, m/s (positive up).
    pub intruder_climb_m_s: Span,
    /// Intruders per encounter, a whole number from 1 to
    /// [`MAX_INTRUDERS`] (default 1). Each is drawn from these same spans
    /// and placed against the ownship's unequipped path on its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intruders: Option<Span>,
    /// A manoeuvring intruder's turn rate, °/s, at most 10 (its sense,
    /// left or right, is drawn); the turn ends at the CPA
    /// ([`crate::draw::Manoeuvre`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intruder_turn_rate_deg_s: Option<Span>,
    /// The intruder's climb rate before its manoeuvre differs from
    /// `intruder_climb_m_s` (the one at the CPA) by minus this, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intruder_climb_change_m_s: Option<Span>,
    /// How long before the CPA the manoeuvre starts, s (required with a
    /// turn rate or a climb change).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub manoeuvre_before_cpa_s: Option<Span>,
    /// Whether a draw must also start outside DO-365 well clear (the
    /// base's `[separation]`, as the summary scores it, at t = 0), so that
    /// a loss of well clear is one the flight could avoid; a draw that
    /// starts in one is drawn again, as one within d_safe is. Default
    /// false: d_safe alone.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub start_well_clear: bool,
    /// Whether the intruders avoid too (set (e)): `"none"` (the default:
    /// they fly their drawn straight line, whatever the ownship does),
    /// `"full"` (each intruder is a UAV of the base's airframe flying the
    /// arm's avoidance, every aircraft taking the whole of it) or
    /// `"reciprocal"` (the same, each taking half: RVO's split, ORCA's
    /// responsibility 1:1). See [`IntrudersAvoid`].
    #[serde(default, skip_serializing_if = "IntrudersAvoid::is_none")]
    pub intruders_avoid: IntrudersAvoid,
}

/// `geometry.intruders_avoid`: who else avoids.
///
/// With `"full"` or `"reciprocal"` each drawn intruder is placed as it is
/// otherwise (its straight line through the drawn CPA, against the
/// ownship's unequipped path) and flown as a further UAV (`[[uavs]]`) of
/// the base's airframe, at the drawn speed, to a goal far along that line.
/// Every UAV flies the arm's avoidance (`none`: no one avoids), with
/// `avoidance.responsibility` set to this key's choice; a velocity source
/// (`orca`) is given to every UAV.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntrudersAvoid {
    /// The intruders do not avoid (the default; the safest assumption).
    #[default]
    None,
    /// Every aircraft avoids as if the others did not.
    Full,
    /// Every aircraft takes half of each pair's avoidance.
    Reciprocal,
}

impl IntrudersAvoid {
    /// Whether the intruders do not avoid.
    #[must_use]
    pub fn is_none(&self) -> bool {
        *self == IntrudersAvoid::None
    }
}

/// The most intruders one drawn encounter may have.
pub const MAX_INTRUDERS: usize = 4;

impl GeometrySection {
    /// Whether its intruders manoeuvre.
    #[must_use]
    pub fn manoeuvres(&self) -> bool {
        self.manoeuvre_before_cpa_s.is_some()
    }
}

/// A whole campaign file.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignFile {
    /// Short name.
    pub name: String,
    /// The base scenario (relative to this file): ownship, goal,
    /// avoidance, control, wind and sensing; its obstacles and further UAVs
    /// are ignored.
    pub base: String,
    /// How many encounters to draw, or a table of them (a `.csv` or
    /// `.parquet` path relative to this file: [`crate::table`]).
    pub encounters: Encounters,
    /// The campaign's seed.
    pub seed: u64,
    /// The arms, `"none"` among them: `"none"`, `"quatvo"`, `"orca"`,
    /// `"fixed:<deg>"`.
    pub arms: Vec<String>,
    /// The encounter geometry drawn (required with a count; none with a
    /// table).
    #[serde(default)]
    pub geometry: Option<GeometrySection>,
}

/// `encounters`: a count of drawn encounters, or a table's path.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Encounters {
    /// Draw this many from `[geometry]`.
    Count(u64),
    /// Fly the rows of this table.
    Table(String),
}

/// One arm: how the ownship avoids.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Arm {
    /// No avoidance: the reference.
    None,
    /// The base scenario's avoidance (updated planes).
    Quatvo,
    /// The base's avoidance with the straight-line VO
    /// (`avoidance.intent = "straight"`): quatvo without intent from the
    /// track, an ablation.
    QuatvoStraight,
    /// The base's avoidance keeping DO-365 well clear
    /// (`avoidance.protect = "well-clear"`, D51).
    QuatvoWellClear,
    /// The base's avoidance with its protected radii grown by the turn's
    /// gap from the kinodynamic model (`avoidance.turn_buffer = true`,
    /// D53).
    QuatvoTurnBuffer,
    /// The base's avoidance searching its planes even while an intruder
    /// turns (`avoidance.vertical_when_turning = false`, D59): quatvo's
    /// default before D59.
    QuatvoPlanesWhenTurning,
    /// The base's avoidance ending only once the way to the goal is clear
    /// (`avoidance.mode_logic = "resume-when-clear"`, D54).
    QuatvoResume,
    /// [`Arm::QuatvoWellClear`] and [`Arm::QuatvoResume`] together.
    QuatvoWellClearResume,
    /// The base's avoidance in the vertical plane alone
    /// (`avoidance.planes_deg = [90]`, updated): a climb or a descent,
    /// and the refined planes only where that plane has no free velocity
    /// (D55).
    QuatvoVertical,
    /// [`Arm::QuatvoVertical`] and [`Arm::QuatvoResume`] together.
    QuatvoVerticalResume,
    /// The base's avoidance with its climbs and descents levelled off
    /// once level flight is clear (`avoidance.level_off = true`, D56).
    QuatvoLevel,
    /// [`Arm::QuatvoVertical`] and [`Arm::QuatvoLevel`] together.
    QuatvoVerticalLevel,
    /// [`Arm::QuatvoVerticalResume`] and [`Arm::QuatvoLevel`] together.
    QuatvoVerticalResumeLevel,
    /// The base's avoidance with its height bounded
    /// (`avoidance.vertical_bound_m`: the base's, or
    /// [`crate::ARM_VERTICAL_BOUND_M`] where it has none; D57).
    QuatvoBounded,
    /// [`Arm::QuatvoVerticalResume`] and [`Arm::QuatvoBounded`] together.
    QuatvoVerticalBounded,
    /// One fixed plane δ, rad.
    Fixed(f64),
    /// dodgy_3d's ORCA chooses the avoidance velocity, made fair: its
    /// preferred velocity towards the goal, the full r_ps, and the same
    /// response delay as quatvo's kinodynamic VO ([`crate::orca`]).
    Orca,
    /// ORCA as it was first fed: the current velocity preferred, r_ps/2 a
    /// side, no delay.
    OrcaPlain,
    /// The paper as printed: the d_safe gate alone, the instantaneous VO,
    /// skid-to-turn, the most urgent obstacle, updated planes.
    Paper,
    /// A vertical rule in the style of TCAS ([`crate::vertical`]).
    TcasLike,
    /// The Modified Voltage Potential, BlueSky's reference resolution
    /// ([`quatvo_guidance::mvp`]), heading-only: the base with
    /// `decision = "mvp"`.
    Mvp,
    /// `python:<module>:<function>`: the base's `all-threats` decision
    /// with the velocity of a source the caller supplies
    /// ([`crate::external`]); the arm's name says which.
    External,
}

impl Arm {
    /// Parses an arm's name (`none`, `quatvo`, `quatvo-straight`,
    /// `quatvo-well-clear`, `quatvo-turn-buffer`,
    /// `quatvo-planes-when-turning`, `quatvo-resume`,
    /// `quatvo-well-clear-resume`, `quatvo-vertical`, `quatvo-vertical-resume`,
    /// `quatvo-level`, `quatvo-vertical-level`, `quatvo-vertical-resume-level`,
    /// `quatvo-bounded`, `quatvo-vertical-bounded`, `paper`, `fixed:<deg>`,
    /// `orca`, `orca-plain`, `tcas-like`, `mvp`,
    /// `python:<module>:<function>`).
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Arm::None),
            "quatvo" => Ok(Arm::Quatvo),
            "quatvo-straight" => Ok(Arm::QuatvoStraight),
            "quatvo-well-clear" => Ok(Arm::QuatvoWellClear),
            "quatvo-turn-buffer" => Ok(Arm::QuatvoTurnBuffer),
            "quatvo-planes-when-turning" => Ok(Arm::QuatvoPlanesWhenTurning),
            "quatvo-resume" => Ok(Arm::QuatvoResume),
            "quatvo-well-clear-resume" => Ok(Arm::QuatvoWellClearResume),
            "quatvo-vertical" => Ok(Arm::QuatvoVertical),
            "quatvo-vertical-resume" => Ok(Arm::QuatvoVerticalResume),
            "quatvo-level" => Ok(Arm::QuatvoLevel),
            "quatvo-vertical-level" => Ok(Arm::QuatvoVerticalLevel),
            "quatvo-vertical-resume-level" => Ok(Arm::QuatvoVerticalResumeLevel),
            "quatvo-bounded" => Ok(Arm::QuatvoBounded),
            "quatvo-vertical-bounded" => Ok(Arm::QuatvoVerticalBounded),
            "orca" => Ok(Arm::Orca),
            "orca-plain" => Ok(Arm::OrcaPlain),
            "paper" => Ok(Arm::Paper),
            "tcas-like" => Ok(Arm::TcasLike),
            "mvp" => Ok(Arm::Mvp),
            _ if crate::external::is_external_name(s) => Ok(Arm::External),
            _ if s.starts_with(crate::external::PREFIX) => Err(format!(
                "`{s}` is not a Python arm: python:<module>:<function>, each part an identifier \
                 (the module's parts separated by dots)"
            )),
            _ => {
                let deg = s
                    .strip_prefix("fixed:")
                    .and_then(|d| d.parse::<f64>().ok())
                    .filter(|d| d.is_finite() && d.abs() <= 360.0)
                    .ok_or_else(|| {
                        format!(
                            "`{s}` is not an arm: none, quatvo, quatvo-straight, quatvo-well-clear, quatvo-turn-buffer, quatvo-planes-when-turning, quatvo-resume, quatvo-well-clear-resume, quatvo-vertical, quatvo-vertical-resume, quatvo-level, quatvo-vertical-level, quatvo-vertical-resume-level, quatvo-bounded, quatvo-vertical-bounded, paper, orca, orca-plain, \
                             tcas-like, mvp, fixed:<deg> with |deg| ≤ 360, or python:<module>:<function>"
                        )
                    })?;
                Ok(Arm::Fixed(deg.to_radians()))
            }
        }
    }
}

/// A validated campaign: the file, its folder, its arms.
#[derive(Clone, Debug)]
pub struct Campaign {
    /// The file as read.
    pub file: CampaignFile,
    /// Where it came from (for messages).
    pub origin: String,
    /// The base scenario's path.
    pub base_path: PathBuf,
    /// The arms, in file order (their names are `file.arms`).
    pub arms: Vec<Arm>,
    /// How many encounters are flown: the file's count, a table's rows, or
    /// the command line's `--encounters` ([`crate::shard::load`]).
    pub count: u64,
    /// The table of encounters, when `encounters` names one.
    pub table: Option<std::sync::Arc<crate::table::EncounterTable>>,
    /// The old key names the base file used, once it was read
    /// ([`crate::shard::load`]): warnings for the user.
    pub base_renamed: Vec<quatvo_io::scenario::RenamedKey>,
    /// What its results are of (the SHA-256 of every input), once its
    /// files were read ([`crate::shard::load`]).
    pub provenance: Option<crate::provenance::Provenance>,
    /// The sources of its external arms, when the caller gave them
    /// ([`crate::shard::Shard::fly_external`]); without them a campaign
    /// with an external arm is refused before it flies.
    pub external: Option<crate::external::ExternalArms>,
}

impl Campaign {
    /// Reads and validates a campaign file.
    pub fn from_path(path: &Path) -> Result<Self, CampaignError> {
        let origin = path.display().to_string();
        let text = quatvo_io::input::read_text(path)?;
        Self::from_toml_str(&text, &origin, path.parent())
    }

    /// Parses and validates campaign text; `dir` resolves `base`.
    pub fn from_toml_str(
        text: &str,
        origin: &str,
        dir: Option<&Path>,
    ) -> Result<Self, CampaignError> {
        let (file, arms) = parse(text, origin)?;
        let bad = |key: &str, problem: String| CampaignError::Invalid {
            file: origin.to_owned(),
            key: key.to_owned(),
            problem,
        };
        let (count, table) = encounters(&file, origin, dir)?;
        // The base must lie in the campaign file's folder.
        let base_path = quatvo_io::input::resolve(&file.base, dir, dir.is_some())
            .map_err(|e| bad("base", e.to_string()))?;
        Ok(Self {
            file,
            origin: origin.to_owned(),
            base_path,
            arms,
            count,
            table,
            base_renamed: Vec::new(),
            provenance: None,
            external: None,
        })
    }

    /// Parses and validates campaign text, reading no file it names: no
    /// base path, no table, no count (a shard's own text, for a merge or a
    /// write, which need only its arms, name and seed).
    pub fn parse_unresolved(text: &str, origin: &str) -> Result<Self, CampaignError> {
        let (file, arms) = parse(text, origin)?;
        Ok(Self {
            file,
            origin: origin.to_owned(),
            base_path: std::path::PathBuf::new(),
            arms,
            count: 0,
            table: None,
            base_renamed: Vec::new(),
            provenance: None,
            external: None,
        })
    }
}

/// The campaign file in `text` and its arms, every value checked but the
/// files it names.
fn parse(text: &str, origin: &str) -> Result<(CampaignFile, Vec<Arm>), CampaignError> {
    let file: CampaignFile = toml::from_str(text).map_err(|e| CampaignError::Parse {
        file: origin.to_owned(),
        message: e.to_string().trim_end().to_owned(),
    })?;
    let bad = |key: &str, problem: String| CampaignError::Invalid {
        file: origin.to_owned(),
        key: key.to_owned(),
        problem,
    };
    let mut arms = Vec::with_capacity(file.arms.len());
    for (i, a) in file.arms.iter().enumerate() {
        if file.arms[..i].contains(a) {
            return Err(bad(&format!("arms[{i}]"), format!("`{a}` is listed twice")));
        }
        arms.push(Arm::parse(a).map_err(|p| bad(&format!("arms[{i}]"), p))?);
    }
    if !arms.contains(&Arm::None) {
        return Err(bad(
            "arms",
            "must include \"none\", the reference every ratio is taken against".into(),
        ));
    }
    Ok((file, arms))
}

/// The encounter count and the table, from `encounters` and `[geometry]`.
fn encounters(
    file: &CampaignFile,
    origin: &str,
    dir: Option<&Path>,
) -> Result<(u64, Option<std::sync::Arc<crate::table::EncounterTable>>), CampaignError> {
    let bad = |key: &str, problem: String| CampaignError::Invalid {
        file: origin.to_owned(),
        key: key.to_owned(),
        problem,
    };
    match (&file.encounters, &file.geometry) {
        (Encounters::Count(n), Some(g)) => {
            if !(1..=MAX_ENCOUNTERS).contains(n) {
                return Err(bad(
                    "encounters",
                    format!("must be from 1 to {MAX_ENCOUNTERS}, got {n}"),
                ));
            }
            check_geometry(g).map_err(|(k, p)| bad(&format!("geometry.{k}"), p))?;
            Ok((*n, None))
        }
        (Encounters::Count(_), None) => Err(bad(
            "geometry",
            "is missing: a count of encounters draws them from [geometry] (or give \
             `encounters` a table's path)"
                .into(),
        )),
        (Encounters::Table(t), None) => {
            // The table, as the base, must lie in the campaign file's folder.
            let path = quatvo_io::input::resolve(t, dir, dir.is_some())
                .map_err(|e| bad("encounters", e.to_string()))?;
            let table = crate::table::load(&path, origin)?;
            let n = table.rows.len() as u64;
            if !(1..=MAX_ENCOUNTERS).contains(&n) {
                return Err(bad(
                    "encounters",
                    format!(
                        "the table `{t}` has {n} rows; it must have from 1 to {MAX_ENCOUNTERS}"
                    ),
                ));
            }
            Ok((n, Some(std::sync::Arc::new(table))))
        }
        (Encounters::Table(t), Some(_)) => Err(bad(
            "geometry",
            format!(
                "the encounters come from the table `{t}`: a campaign with a table draws none, so give no [geometry]"
            ),
        )),
    }
}

/// Each span: finite, min ≤ max, within its own range.
fn check_geometry(g: &GeometrySection) -> Result<(), (&'static str, String)> {
    let spans = [
        g.time_to_cpa_s,
        g.horizontal_miss_m,
        g.vertical_miss_m,
        g.approach_angle_deg,
        g.intruder_speed_m_s,
        g.intruder_climb_m_s,
    ];
    for ((key, lo, hi), span) in crate::table::GEOMETRY_BOUNDS.into_iter().zip(spans) {
        check_span(key, span, lo, hi)?;
    }
    check_manoeuvre(g)?;
    if !g.intruders_avoid.is_none() && g.manoeuvres() {
        return Err((
            "intruders_avoid",
            "an intruder that avoids flies its own guidance, not a drawn manoeuvre: give no \
             `manoeuvre_before_cpa_s` with it"
                .into(),
        ));
    }
    if let Some(n) = g.intruders {
        check_span("intruders", n, 1.0, MAX_INTRUDERS as f64)?;
        let (a, b) = n.bounds();
        if a.fract() != 0.0 || b.fract() != 0.0 {
            return Err((
                "intruders",
                format!("must be whole numbers, got [{a}, {b}]"),
            ));
        }
    }
    Ok(())
}

/// A span: finite, min ≤ max, within `[lo, hi]`.
fn check_span(
    key: &'static str,
    span: Span,
    lo: f64,
    hi: f64,
) -> Result<(), (&'static str, String)> {
    let (a, b) = span.bounds();
    if !(a.is_finite() && b.is_finite()) {
        return Err((key, "must be finite".into()));
    }
    if a > b {
        return Err((key, format!("[{a}, {b}]: min is above max")));
    }
    if a < lo || b > hi {
        return Err((key, format!("must lie within [{lo}, {hi}], got [{a}, {b}]")));
    }
    Ok(())
}

/// The manoeuvre's spans: each within [`crate::table::MANOEUVRE_BOUNDS`],
/// a start whenever there is a turn or a climb change, and a turn of at
/// most 150° in all (so a fly-by arc exists: no reversal).
fn check_manoeuvre(g: &GeometrySection) -> Result<(), (&'static str, String)> {
    let spans = [
        g.intruder_turn_rate_deg_s,
        g.intruder_climb_change_m_s,
        g.manoeuvre_before_cpa_s,
    ];
    for ((key, lo, hi), span) in crate::table::MANOEUVRE_BOUNDS.into_iter().zip(spans) {
        if let Some(span) = span {
            check_span(key, span, lo, hi)?;
        }
    }
    let Some(before) = g.manoeuvre_before_cpa_s else {
        return match (g.intruder_turn_rate_deg_s, g.intruder_climb_change_m_s) {
            (None, None) => Ok(()),
            _ => Err((
                "manoeuvre_before_cpa_s",
                "is required with a turn rate or a climb change: when the manoeuvre starts".into(),
            )),
        };
    };
    let rate = g.intruder_turn_rate_deg_s.map_or(0.0, |r| r.bounds().1);
    let turn = rate * before.bounds().1;
    if turn > crate::table::MAX_TURN_DEG {
        return Err((
            "intruder_turn_rate_deg_s",
            format!(
                "with `manoeuvre_before_cpa_s` turns up to {turn}°; at most {}° \
                 (a longer turn would reverse the intruder)",
                crate::table::MAX_TURN_DEG
            ),
        ));
    }
    Ok(())
}
