//! An airspace file (`scenarios/airspace/*.toml`): a base scenario as
//! every flight's template, the arms, `[traffic]`
//! ([`quatvo_sim::TrafficSpec`]) and an optional density sweep
//! (`[sweep] rate_per_hour = [...]`). [`AirspaceRun::from_path`] reads and
//! validates it with everything it names, once.
//!
//! A sweep scales every flow by one factor so that their rates sum to each
//! value in turn; every arm of one density flies the same spawn schedule
//! (the same seed).

use crate::CampaignError;
use crate::encounter::Base;
use crate::file::Arm;
use crate::provenance::{InputFile, Provenance, sha256_hex};
use quatvo_sim::{SimConfig, SourceFactory, TrafficSpec};
use std::path::Path;
use std::sync::Arc;

/// The most densities one sweep may hold.
pub const MAX_DENSITIES: usize = 32;

/// The file as written.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirspaceFile {
    /// Short name: a plain file-name component.
    pub name: String,
    /// What it is.
    #[serde(default)]
    pub description: String,
    /// The base scenario (in this file's folder): every flight's aircraft,
    /// laws, guidance, rates, wind and `[separation]`. Its start, goal,
    /// duration, obstacles and further UAVs are not used.
    pub base: String,
    /// The arms (default `["none", "quatvo"]`); `none` is required: the
    /// domino effect is taken against it.
    #[serde(default = "default_arms")]
    pub arms: Vec<String>,
    /// The traffic.
    pub traffic: TrafficSpec,
    /// A density sweep (none: the traffic's own rates).
    #[serde(default)]
    pub sweep: Option<SweepSpec>,
}

fn default_arms() -> Vec<String> {
    vec!["none".into(), "quatvo".into()]
}

/// `[sweep]`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Total spawn rates, flights per hour, each flown by every arm.
    pub rate_per_hour: Vec<f64>,
}

/// An airspace file, validated, with its base read.
pub struct AirspaceRun {
    /// The file.
    pub file: AirspaceFile,
    /// Where it came from (for messages).
    pub origin: String,
    /// The arms, in file order.
    pub arms: Vec<Arm>,
    /// The traffic of each density, in sweep order.
    pub densities: Vec<TrafficSpec>,
    /// Each density's summed spawn rate, flights per hour: the sweep's
    /// values as written (the flows' sum without a sweep).
    pub rates_per_hour: Vec<f64>,
    /// The base.
    pub base: Base,
    /// SHA-256 of every input.
    pub provenance: Provenance,
}

impl AirspaceRun {
    /// Reads and validates `path` and its base.
    ///
    /// # Errors
    /// A key out of range (named), an unreadable file, a base that does
    /// not load, or a traffic its aircraft cannot fly.
    pub fn from_path(path: &Path) -> Result<Self, CampaignError> {
        let origin = path.display().to_string();
        let text = quatvo_io::input::read_text(path)?;
        let file: AirspaceFile = toml::from_str(&text).map_err(|e| CampaignError::Parse {
            file: origin.clone(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        let bad = |key: &str, problem: String| CampaignError::Invalid {
            file: origin.clone(),
            key: key.to_owned(),
            problem,
        };
        let arms = arms(&file).map_err(|(k, p)| bad(&k, p))?;
        let densities = densities(&file).map_err(|(k, p)| bad(&k, p))?;
        let dir = path.parent();
        let base_path = quatvo_io::input::resolve(&file.base, dir, dir.is_some())
            .map_err(|e| bad("base", e.to_string()))?;
        let base_err = |e: quatvo_sim::SimError| CampaignError::Base {
            file: origin.clone(),
            source: Box::new(e),
        };
        let base = Base::from_path(&base_path).map_err(base_err)?;
        let name = path
            .file_name()
            .map_or(origin.clone(), |n| n.to_string_lossy().into());
        let provenance = provenance(&file, &base, &text, name);
        let rates_per_hour = match &file.sweep {
            Some(sw) => sw.rate_per_hour.clone(),
            None => vec![file.traffic.flows.iter().map(|f| f.rate_per_hour).sum()],
        };
        let run = Self {
            file,
            origin: origin.clone(),
            arms,
            densities,
            rates_per_hour,
            base,
            provenance,
        };
        // Every arm's template, and every density's traffic with it.
        for &arm in &run.arms {
            let config = run.config(arm).map_err(base_err)?;
            for t in &run.densities {
                quatvo_sim::Airspace::new(&config, t).map_err(|e| match e {
                    quatvo_sim::SimError::Invalid { key, problem, .. } => bad(&key, problem),
                    other => base_err(other),
                })?;
            }
        }
        Ok(run)
    }

    /// `arm`'s template: the base with the arm's avoidance.
    ///
    /// # Errors
    /// The base's own errors.
    pub fn config(&self, arm: Arm) -> Result<SimConfig, quatvo_sim::SimError> {
        let raw = self.base.arm_scenario(arm);
        self.base.config(&raw)
    }

    /// The velocity source `arm` installs in every flight, if any.
    #[must_use]
    pub fn source(arm: Arm) -> Option<SourceFactory> {
        match arm {
            Arm::Orca => Some(Arc::new(|g: &quatvo_guidance::GuidanceConfig| {
                let horizon_s = g.lookahead_time_s.max(10.0);
                Box::new(crate::orca::Orca::fair(g, horizon_s)) as Box<_>
            })),
            Arm::OrcaPlain => Some(Arc::new(|g: &quatvo_guidance::GuidanceConfig| {
                let horizon_s = g.lookahead_time_s.max(10.0);
                Box::new(crate::orca::Orca::plain(horizon_s, g.period_s)) as Box<_>
            })),
            Arm::TcasLike => Some(Arc::new(|g: &quatvo_guidance::GuidanceConfig| {
                let floor = g.altitude_floor.and_then(|f| f.decision_floor());
                Box::new(crate::vertical::VerticalRule::with_floor(floor)) as Box<_>
            })),
            _ => None,
        }
    }
}

fn arms(file: &AirspaceFile) -> Result<Vec<Arm>, (String, String)> {
    if !quatvo_sim::traffic::is_plain_name(&file.name) {
        return Err(("name".into(), quatvo_sim::traffic::PLAIN_NAME_RULE.into()));
    }
    let mut out = Vec::new();
    for (i, a) in file.arms.iter().enumerate() {
        let key = format!("arms[{i}]");
        if file.arms[..i].contains(a) {
            return Err((key, format!("`{a}` is listed twice")));
        }
        let arm = Arm::parse(a).map_err(|p| (key.clone(), p))?;
        if arm == Arm::External {
            return Err((
                key,
                "a Python policy flies campaigns (quatvo.campaign.run), not airspaces".into(),
            ));
        }
        if arm == Arm::Paper {
            return Err((
                key,
                "`paper` decides by the most urgent obstacle, latched by index, which traffic \
                 that comes and goes reorders: it does not fly an airspace"
                    .into(),
            ));
        }
        out.push(arm);
    }
    if !out.contains(&Arm::None) {
        return Err((
            "arms".into(),
            "must include \"none\": the domino effect is taken against it".into(),
        ));
    }
    Ok(out)
}

fn densities(file: &AirspaceFile) -> Result<Vec<TrafficSpec>, (String, String)> {
    let t = &file.traffic;
    t.validate().map_err(|e| (e.key, e.problem))?;
    let Some(sweep) = &file.sweep else {
        return Ok(vec![t.clone()]);
    };
    let n = sweep.rate_per_hour.len();
    if n == 0 || n > MAX_DENSITIES {
        return Err((
            "sweep.rate_per_hour".into(),
            format!("must hold 1 to {MAX_DENSITIES} rates"),
        ));
    }
    let total: f64 = t.flows.iter().map(|f| f.rate_per_hour).sum();
    if total <= 0.0 {
        return Err((
            "traffic.flows".into(),
            "must have a positive summed rate for a sweep to scale".into(),
        ));
    }
    let mut out = Vec::with_capacity(n);
    for (i, &r) in sweep.rate_per_hour.iter().enumerate() {
        let key = format!("sweep.rate_per_hour[{i}]");
        if !(r.is_finite() && r > 0.0 && r <= 1e6) {
            return Err((key, "must be in (0, 10^6] flights per hour".into()));
        }
        let mut d = t.clone();
        for f in &mut d.flows {
            f.rate_per_hour *= r / total;
        }
        d.validate()
            .map_err(|e| (key, format!("{}: {}", e.key, e.problem)))?;
        out.push(d);
    }
    Ok(out)
}

fn provenance(file: &AirspaceFile, base: &Base, text: &str, name: String) -> Provenance {
    let mut inputs = vec![
        InputFile {
            role: "airspace".into(),
            path: name,
            sha256: sha256_hex(text.as_bytes()),
        },
        InputFile {
            role: "base".into(),
            path: file.base.clone(),
            sha256: base.sha256.clone(),
        },
    ];
    for (role, _, path, sha256) in &base.named {
        inputs.push(InputFile {
            role: (*role).into(),
            path: path.clone(),
            sha256: sha256.clone(),
        });
    }
    Provenance::from_inputs(inputs, 0)
}
