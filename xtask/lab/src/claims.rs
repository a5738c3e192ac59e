//! The paper's §6 claims as data: each [`Claim`] names the paper's figure,
//! our tolerance, and the function that measures it on the flown runs and
//! returns a verdict that can go either way. [`CHECKS`] are reported apart:
//! they hold by construction (a limit the laws enforce, the figure the drag
//! was calibrated on, our reading of Table 1), so they are not claims.

use quatvo_geometry::AvoidanceCase;
use quatvo_sim::{RunResult, SimConfig};
use serde::Serialize;
use std::collections::BTreeMap;

/// A verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Verdict {
    /// Within the tolerance.
    #[serde(rename = "reproduced")]
    Reproduced,
    /// Outside it.
    #[serde(rename = "not reproduced")]
    NotReproduced,
}

impl Verdict {
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::NotReproduced => "not reproduced",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "reproduced" => Some(Verdict::Reproduced),
            "not reproduced" => Some(Verdict::NotReproduced),
            _ => None,
        }
    }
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

pub fn fmt_opt(v: Option<f64>, unit: &str) -> String {
    v.map_or("—".into(), |x| format!("{x:.2} {unit}"))
}

/// One flown scenario.
pub struct Flown {
    pub config: SimConfig,
    pub result: RunResult,
}

/// The flown scenarios by name.
pub struct Runs(pub BTreeMap<String, Flown>);

impl Runs {
    pub fn get(&self, name: &str) -> Result<&Flown, String> {
        self.0
            .get(name)
            .ok_or_else(|| format!("scenario `{name}` is missing from scenarios/paper/"))
    }

    fn arrival(&self, name: &str) -> Result<Option<f64>, String> {
        Ok(self.get(name)?.result.summary.arrival_time_s)
    }

    fn min_sep(&self, name: &str) -> Result<f64, String> {
        Ok(self
            .get(name)?
            .result
            .summary
            .min_separation_m
            .unwrap_or(f64::NAN))
    }
}

/// What a measurement found.
pub struct Measured {
    pub ours: String,
    pub verdict: Verdict,
    pub reason: String,
}

/// A claim of the paper that our run can contradict.
pub struct Claim {
    pub id: &'static str,
    pub description: &'static str,
    pub paper: &'static str,
    pub tolerance: &'static str,
    pub measure: fn(&Runs) -> Result<Measured, String>,
}

/// A claim's result, for the report.
#[derive(Clone, Debug, Serialize)]
pub struct ClaimResult {
    pub id: &'static str,
    pub description: &'static str,
    pub paper: &'static str,
    pub ours: String,
    pub tolerance: &'static str,
    pub verdict: Verdict,
    pub reason: String,
}

/// A check that holds by construction, reported apart from the claims.
pub struct Check {
    pub id: &'static str,
    pub description: &'static str,
    /// Why it is not a claim.
    pub why_not_a_claim: &'static str,
    pub measure: fn(&Runs) -> Result<(String, bool), String>,
}

/// A check's result.
#[derive(Clone, Debug, Serialize)]
pub struct CheckResult {
    pub id: &'static str,
    pub description: &'static str,
    pub ours: String,
    pub holds: bool,
    pub why_not_a_claim: &'static str,
}

const SIM1: &str = "paper-sim1";
const NOAVO: &str = "paper-no-avoidance";
/// The fixed planes of Simulation 2: (δ label, scenario, paper flight time).
const FIXED: [(&str, &str, f64); 4] = [
    ("0", "paper-sim2-delta0", 42.4),
    ("-45", "paper-sim2-delta-45", 42.4),
    ("45", "paper-sim2-delta45", 44.9),
    ("90", "paper-sim2-delta90", 46.2),
];
/// Tolerance on a plane's flight time minus δ = 0°'s, s: under half the
/// smallest gap between the paper's distinct differences (2.5 and 3.8 s),
/// so no value passes two planes' bands.
pub const DELTA_TOL_S: f64 = 0.6;

fn avoidance_interval(r: &RunResult) -> (f64, f64) {
    r.summary
        .avoidance_intervals_s
        .first()
        .map_or((f64::NAN, f64::NAN), |iv| (iv[0], iv[1]))
}

fn flight_time_claim(runs: &Runs, i: usize) -> Result<Measured, String> {
    let (d, name, paper) = FIXED[i];
    let t = runs.arrival(name)?;
    Ok(Measured {
        ours: fmt_opt(t, "s"),
        verdict: verdict(t.is_some_and(|t| within(t, paper, 0.1 * paper))),
        reason: format!("plane fixed at δ = {d}°; a prediction"),
    })
}

fn delta_claim(runs: &Runs, i: usize, paper_delta_s: f64) -> Result<Measured, String> {
    let (d, name, _) = FIXED[i];
    let t0 = runs.arrival(FIXED[0].1)?;
    let t = runs.arrival(name)?;
    let diff = t.zip(t0).map(|(a, b)| a - b);
    Ok(Measured {
        ours: diff.map_or("no arrival".into(), |x| format!("{x:+.2} s")),
        verdict: verdict(diff.is_some_and(|x| within(x, paper_delta_s, DELTA_TOL_S))),
        reason: format!(
            "flight time at δ = {d}° minus δ = 0°'s; the paper's times are given to 0.1 s"
        ),
    })
}

/// The planes the updated policy chose while avoiding, counting only the
/// steps where it had to choose (v_UAV inside the VO), as "δ° × n".
pub fn plane_usage(r: &RunResult) -> String {
    let mut usage: BTreeMap<i64, usize> = BTreeMap::new();
    for g in r.guidance.iter().filter(|g| g.avoiding) {
        if let Some(p) = g.plane.filter(|p| p.case != Some(AvoidanceCase::Clear)) {
            *usage
                .entry(p.delta_rad.to_degrees().round() as i64)
                .or_default() += 1;
        }
    }
    let v: Vec<String> = usage.iter().map(|(d, n)| format!("{d}° × {n}")).collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

/// Share of a run in which the unclipped surface command left ±δ_max.
fn surface_saturation_share(r: &RunResult) -> f64 {
    r.summary.surface_saturated_time_s / r.summary.sim_time_s.max(1e-9)
}

pub const CLAIMS: &[Claim] = &[
    Claim {
        id: "no-avoidance-collision-time",
        description: "Without avoidance the UAV meets the obstacle at t = 23.8 s (Fig. 9a)",
        paper: "23.8 s",
        tolerance: "±1.5 s, and inside r_ps",
        measure: |runs| {
            let na = &runs.get(NOAVO)?.result.summary;
            let t = na.min_separation_time_s.unwrap_or(f64::NAN);
            Ok(Measured {
                ours: format!("{t:.2} s, {:.1} m", na.min_separation_m.unwrap_or(f64::NAN)),
                verdict: verdict(within(t, 23.8, 1.5) && na.conflict),
                reason: "closest approach of the no-avoidance run; a prediction".into(),
            })
        },
    },
    Claim {
        id: "sim1-min-separation",
        description: "Simulation 1 keeps the separation above r_ps (Fig. 9b)",
        paper: "> 100 m",
        tolerance: "> r_ps",
        measure: |runs| {
            let s = &runs.get(SIM1)?.result.summary;
            let d = s.min_separation_m.unwrap_or(0.0);
            Ok(Measured {
                ours: format!(
                    "{d:.2} m at {:.2} s",
                    s.min_separation_time_s.unwrap_or(f64::NAN)
                ),
                verdict: verdict(d > s.protected_radius_m),
                reason: "minimum over the run, checked every plant step".into(),
            })
        },
    },
    Claim {
        id: "sim1-avoidance-start",
        description: "Avoidance mode starts at t = 17.2 s (Fig. 10a)",
        paper: "17.2 s",
        tolerance: "±1.5 s, one interval",
        measure: |runs| {
            let r = &runs.get(SIM1)?.result;
            let (start, _) = avoidance_interval(r);
            let n = r.summary.avoidance_intervals_s.len();
            Ok(Measured {
                ours: format!("{start:.2} s ({n} interval(s))"),
                verdict: verdict(within(start, 17.2, 1.5) && n == 1),
                reason: "first guidance step with eq. 15 true (τ = 0.5 s steps)".into(),
            })
        },
    },
    Claim {
        id: "sim1-avoidance-end",
        description: "Avoidance mode ends at t = 18.8 s (Fig. 10a)",
        paper: "18.8 s",
        tolerance: "±1.5 s",
        measure: |runs| {
            let (_, end) = avoidance_interval(&runs.get(SIM1)?.result);
            Ok(Measured {
                ours: format!("{end:.2} s"),
                verdict: verdict(within(end, 18.8, 1.5)),
                reason: "our mode ends when λ < 90°, i.e. at the closest approach; the \
                         paper's λ is not defined and its mode ends earlier"
                    .into(),
            })
        },
    },
    Claim {
        id: "sim1-thrust-initial",
        description: "The engine pushes the UAV to speed first, t = 0–2.1 s (Fig. 10c)",
        paper: "on for 0–2.1 s",
        tolerance: "off within ±0.5 s of 2.1 s",
        measure: |runs| {
            let f = runs.get(SIM1)?;
            let recs = &f.result.records;
            let max = f.config.ownship().model().params.limits.max_thrust_n;
            let at_max = recs.first().is_some_and(|r| r.thrust_n >= max - 1e-9);
            let off = recs.iter().find(|r| r.thrust_n <= 1e-9).map(|r| r.t_s);
            Ok(Measured {
                ours: format!(
                    "at the limit from 0 s: {}; off from {}",
                    if at_max { "yes" } else { "no" },
                    fmt_opt(off, "s")
                ),
                verdict: verdict(at_max && off.is_some_and(|t| within(t, 2.1, 0.5))),
                reason: "first record with zero thrust (records every 50 ms)".into(),
            })
        },
    },
    Claim {
        id: "sim1-thrust-zero-during-avoidance",
        description: "The thrust stays at 0 during avoidance (Fig. 10c)",
        paper: "0 N",
        tolerance: "0 N",
        measure: |runs| {
            let r = &runs.get(SIM1)?.result;
            let (start, end) = avoidance_interval(r);
            let max = r
                .records
                .iter()
                .filter(|x| x.t_s >= start && x.t_s <= end)
                .map(|x| x.thrust_n)
                .fold(0.0, f64::max);
            Ok(Measured {
                ours: format!("max {max:.2} N over {start:.1}–{end:.1} s"),
                verdict: verdict(max == 0.0),
                reason: "the dive keeps the speed above v_d, so eq. 44 asks for negative \
                         thrust, which the plant clips to 0"
                    .into(),
            })
        },
    },
    Claim {
        id: "sim1-surface-commands-within-limits",
        description: "Avoidance under allowable torque: the surface commands stay within ±15° (§7)",
        paper: "within ±15°",
        tolerance: "unclipped command beyond ±15° ≤ 5 % of the run",
        measure: |runs| {
            let r = &runs.get(SIM1)?.result;
            let share = surface_saturation_share(r);
            Ok(Measured {
                ours: format!("{:.1} % of the run", 100.0 * share),
                verdict: verdict(share <= 0.05),
                reason: "share of plant steps in which the plant clipped a surface command \
                         (the laws hand it unclipped)"
                    .into(),
            })
        },
    },
    Claim {
        id: "sim2-flight-time-delta0",
        description: "Simulation 2, δ = 0°: flight time 42.4 s",
        paper: "42.4 s",
        tolerance: "±10 %",
        measure: |runs| flight_time_claim(runs, 0),
    },
    Claim {
        id: "sim2-flight-time-delta-45",
        description: "Simulation 2, δ = −45°: flight time 42.4 s",
        paper: "42.4 s",
        tolerance: "±10 %",
        measure: |runs| flight_time_claim(runs, 1),
    },
    Claim {
        id: "sim2-flight-time-delta45",
        description: "Simulation 2, δ = 45°: flight time 44.9 s",
        paper: "44.9 s",
        tolerance: "±10 %",
        measure: |runs| flight_time_claim(runs, 2),
    },
    Claim {
        id: "sim2-flight-time-delta90",
        description: "Simulation 2, δ = 90°: flight time 46.2 s",
        paper: "46.2 s",
        tolerance: "±10 %",
        measure: |runs| flight_time_claim(runs, 3),
    },
    Claim {
        id: "sim2-delta-45-minus-delta0",
        description: "Simulation 2: δ = −45° takes as long as δ = 0°",
        paper: "+0.0 s",
        tolerance: "±0.6 s",
        measure: |runs| delta_claim(runs, 1, 0.0),
    },
    Claim {
        id: "sim2-delta45-minus-delta0",
        description: "Simulation 2: δ = 45° takes 2.5 s longer than δ = 0°",
        paper: "+2.5 s",
        tolerance: "±0.6 s",
        measure: |runs| delta_claim(runs, 2, 2.5),
    },
    Claim {
        id: "sim2-delta90-minus-delta0",
        description: "Simulation 2: δ = 90° takes 3.8 s longer than δ = 0°",
        paper: "+3.8 s",
        tolerance: "±0.6 s",
        measure: |runs| delta_claim(runs, 3, 3.8),
    },
    Claim {
        id: "sim2-ordering",
        description: "Flight times order as updated < {0°, −45°} < 45° < 90°",
        paper: "41.35 < 42.4 = 42.4 < 44.9 < 46.2 s",
        tolerance: "order only",
        measure: |runs| {
            let ft = |n: &str| runs.arrival(n).map(|t| t.unwrap_or(f64::INFINITY));
            let (tu, t0, tm45) = (ft(SIM1)?, ft(FIXED[0].1)?, ft(FIXED[1].1)?);
            let (t45, t90) = (ft(FIXED[2].1)?, ft(FIXED[3].1)?);
            Ok(Measured {
                ours: format!("{tu:.2}, 0° {t0:.2}, −45° {tm45:.2}, 45° {t45:.2}, 90° {t90:.2} s"),
                verdict: verdict(tu < t0.min(tm45) && t0.max(tm45) < t45 && t45 < t90),
                reason: "in our model the 90° plane tilts the avoidance into a steeper dive, \
                         which is faster, not slower"
                    .into(),
            })
        },
    },
    Claim {
        id: "sim2-delta45-min-separation",
        description: "Simulation 2, δ = 45°: minimum separation 113.84 m (Fig. 11b)",
        paper: "113.84 m",
        tolerance: "±15 %",
        measure: |runs| {
            let d = runs.min_sep(FIXED[2].1)?;
            Ok(Measured {
                ours: format!("{d:.2} m"),
                verdict: verdict(within(d, 113.84, 0.15 * 113.84)),
                reason: "\"β/4\" in the text read as π/4".into(),
            })
        },
    },
    Claim {
        id: "sim1-less-conservative",
        description: "Updated planes are less conservative than every fixed plane: \
                      smaller minimum separation, still > r_ps",
        paper: "smallest, > r_ps",
        tolerance: "order only",
        measure: |runs| {
            let s1 = runs.min_sep(SIM1)?;
            let r_ps = runs.get(SIM1)?.result.summary.protected_radius_m;
            let fixed = FIXED
                .iter()
                .map(|(_, n, _)| runs.min_sep(n))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Measured {
                ours: format!(
                    "{s1:.1} m; fixed {:.1}, {:.1}, {:.1}, {:.1} m",
                    fixed[0], fixed[1], fixed[2], fixed[3]
                ),
                verdict: verdict(fixed.iter().all(|m| s1 < *m) && s1 > r_ps),
                reason: format!(
                    "the updated policy minimises the turn angle α per step, not the \
                     separation; planes it chose (steps with v_UAV inside the VO): {}",
                    plane_usage(&runs.get(SIM1)?.result)
                ),
            })
        },
    },
];

pub const CHECKS: &[Check] = &[
    Check {
        id: "applied-within-limits",
        description: "Applied deflections within ±15°, thrust within [0, 250] N, every paper run",
        why_not_a_claim: "the plant clips every command, so this holds by construction",
        measure: |runs| {
            let paper = runs
                .0
                .values()
                .filter(|f| f.config.name().starts_with("paper-"));
            let (mut defl, mut tmax, mut tmin) = (0.0_f64, 0.0_f64, f64::INFINITY);
            for f in paper {
                defl = defl.max(f.result.summary.max_abs_deflection_deg);
                tmax = tmax.max(f.result.summary.max_thrust_n);
                for r in &f.result.records {
                    tmin = tmin.min(r.thrust_n);
                }
            }
            Ok((
                format!("≤ {defl:.2}°, {tmin:.1}–{tmax:.1} N"),
                defl <= 15.0 + 1e-9 && tmax <= 250.0 && tmin >= 0.0,
            ))
        },
    },
    Check {
        id: "calibration-target",
        description: "Simulation 1 takes 41.35 s (the figure C_D0 is calibrated on)",
        why_not_a_claim: "C_D0 was fitted to this figure, so matching it tests nothing",
        measure: |runs| {
            let t = runs.arrival(SIM1)?;
            Ok((fmt_opt(t, "s"), t.is_some_and(|t| within(t, 41.35, 0.01))))
        },
    },
    Check {
        id: "pd-as-printed",
        description: "Reading check: Table 1's p_d = [20 10 10]ᵀ·10³ as printed cannot give 41.35 s",
        why_not_a_claim: "it tests our reading of Table 1, not a result of the paper",
        measure: |runs| {
            let f = runs.get("paper-sim1-pd-as-printed")?;
            let s = &f.result.summary;
            let ours = match s.arrival_time_s {
                Some(t) => format!("arrives at {t:.2} s"),
                None => format!("no arrival within {:.0} s", s.sim_time_s),
            };
            Ok((
                ours,
                s.arrival_time_s
                    .is_none_or(|t| (t - 41.35).abs() > 0.5 * 41.35),
            ))
        },
    },
];

/// Every claim measured on `runs`.
pub fn evaluate(runs: &Runs) -> Result<Vec<ClaimResult>, String> {
    CLAIMS
        .iter()
        .map(|c| {
            let m = (c.measure)(runs)?;
            Ok(ClaimResult {
                id: c.id,
                description: c.description,
                paper: c.paper,
                ours: m.ours,
                tolerance: c.tolerance,
                verdict: m.verdict,
                reason: m.reason,
            })
        })
        .collect()
}

/// Every check measured on `runs`.
pub fn evaluate_checks(runs: &Runs) -> Result<Vec<CheckResult>, String> {
    CHECKS
        .iter()
        .map(|c| {
            let (ours, holds) = (c.measure)(runs)?;
            Ok(CheckResult {
                id: c.id,
                description: c.description,
                ours,
                holds,
                why_not_a_claim: c.why_not_a_claim,
            })
        })
        .collect()
}
