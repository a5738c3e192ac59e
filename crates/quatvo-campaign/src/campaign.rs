//! Flying a campaign: every encounter of a range, every arm, in parallel
//! (rayon), the results in encounter order whatever the thread count; and
//! the per-arm summary.

use crate::draw::Draw;
use crate::encounter::{Base, Outcome, fly_with, place_and_fly_none, starts_in_lowc};
use crate::file::{Arm, Campaign, CampaignError};
use crate::provenance::Provenance;
use crate::stats::{RiskRatio, Z95, risk_ratio, wilson};
use quatvo_io::scenario::ObstacleSection;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// One row: one arm of one encounter.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    /// The encounter.
    pub draw: Draw,
    /// The arm's name, as in the file.
    pub arm: String,
    /// What it gave.
    pub outcome: Outcome,
    /// Extra flight time against `none`, s: the difference of the
    /// estimated arrival times, end time + remaining distance / v_d.
    pub extra_time_s: f64,
    /// Extra path length against `none`, m: flown plus remaining.
    pub extra_path_m: f64,
    /// Why the encounter could not be flown (`None`: it was). A failed
    /// encounter's rows carry no outcome (its columns are null in
    /// runs.parquet) and are left out of every statistic; summary.json
    /// counts them (`failed`).
    pub error: Option<String>,
}

fn sim_err(c: &Campaign, e: quatvo_sim::SimError) -> CampaignError {
    CampaignError::Base {
        file: c.origin.clone(),
        source: Box::new(e),
    }
}

/// The base scenario of `c`, read once, with the campaign's
/// `geometry.intruders_avoid`, every arm's scenario validated
/// ([`Base::check_arms`]), and, when the intruders avoid too, an intruder
/// UAV at each end of `geometry.intruder_speed_m_s` validated with every
/// arm (the base's airframe must fly it).
pub fn base_of(c: &Campaign) -> Result<Base, quatvo_sim::SimError> {
    let mut base = Base::from_path(&c.base_path)?;
    base.check_arms(&c.arms)?;
    let Some(g) = c
        .file
        .geometry
        .as_ref()
        .filter(|g| !g.intruders_avoid.is_none())
    else {
        return Ok(base);
    };
    base.intruders_avoid = g.intruders_avoid;
    let speeds = [g.intruder_speed_m_s.at(0.0), g.intruder_speed_m_s.at(1.0)];
    for (&arm, s) in c.arms.iter().zip(&c.file.arms) {
        for v in speeds {
            let o =
                quatvo_io::scenario::ObstacleSection::constant([1e4, 0.0, -100.0], [v, 0.0, 0.0]);
            let raw = base.scenario(arm, &unplaced(0), &[o]);
            base.config(&raw).map_err(|e| quatvo_sim::SimError::Invalid {
                file: c.origin.clone(),
                key: "geometry.intruder_speed_m_s".into(),
                problem: format!(
                    "{v} m/s: an intruder that avoids too flies the base's airframe at its drawn \
                     speed, and arm `{s}` cannot: {e}"
                ),
            })?;
        }
    }
    Ok(base)
}

/// Flies encounters `range` of `c` (on the current rayon pool); `done` is
/// called once per encounter finished (for a progress bar). Rows come in
/// encounter order, then arm order.
pub fn fly_range(
    c: &Campaign,
    range: std::ops::Range<u64>,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<Row>, CampaignError> {
    fly_range_until(c, range, done, &|| false)
}

/// [`fly_range`], stopped once `stop` says so: no encounter starts after
/// it does (those in flight finish), and the result is
/// [`CampaignError::Interrupted`]. For Ctrl-C from Python.
pub fn fly_range_until(
    c: &Campaign,
    range: std::ops::Range<u64>,
    done: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<Row>, CampaignError> {
    external_given(c)?;
    let base = base_of(c).map_err(|e| sim_err(c, e))?;
    if let Some(p) = &c.provenance {
        unchanged(c, &base, p)?;
    }
    let per: Vec<Vec<Row>> = range
        .into_par_iter()
        .map(|i| {
            if stop() {
                return Vec::new();
            }
            let r = encounter_rows(c, &base, i);
            done();
            r
        })
        .collect();
    if stop() {
        return Err(CampaignError::Interrupted);
    }
    Ok(per.into_iter().flatten().collect())
}

/// Refuses a campaign with an external arm whose source was not given
/// (the command line has none), before anything flies.
fn external_given(c: &Campaign) -> Result<(), CampaignError> {
    let missing = (c.arms.iter().zip(&c.file.arms)).find(|(a, _)| **a == Arm::External);
    match (missing, &c.external) {
        (Some((_, name)), None) => Err(CampaignError::Invalid {
            file: c.origin.clone(),
            key: "arms".into(),
            problem: format!(
                "`{name}` is a Python policy: it flies from Python (quatvo.campaign.run), \
                 not from the command line"
            ),
        }),
        _ => Ok(()),
    }
}

/// Refuses to fly `base` if it is not what `p` digested: a base or a file
/// it names edited since the campaign was loaded (the file named), so that
/// no result is of inputs other than its digest's.
fn unchanged(c: &Campaign, base: &Base, p: &Provenance) -> Result<(), CampaignError> {
    let now = std::iter::once(("base", c.file.base.as_str(), base.sha256.as_str())).chain(
        base.named
            .iter()
            .map(|(role, _, path, sha)| (*role, path.as_str(), sha.as_str())),
    );
    for (role, path, sha) in now {
        let was = p.inputs.iter().find(|f| f.role == role && f.path == path);
        if was.is_none_or(|f| f.sha256 != sha) {
            return Err(CampaignError::Invalid {
                file: c.origin.clone(),
                key: "base".into(),
                problem: format!(
                    "the {role} file `{path}` changed after the campaign was loaded; \
                     run it again to fly one set of inputs"
                ),
            });
        }
    }
    Ok(())
}

/// Whether the campaign's draws must start outside well clear
/// (`[geometry] start_well_clear`).
fn start_well_clear(c: &Campaign) -> bool {
    c.file.geometry.as_ref().is_some_and(|g| g.start_well_clear)
}

/// The most draws of one encounter refused for starting within the
/// alerting range before the campaign is refused.
pub const MAX_REDRAWS: u32 = 100;

/// Encounter `i`'s first draw that starts outside the alerting range
/// ([`crate::encounter::starts_inside`]), placed, and its `none` arm flown.
fn placed(
    c: &Campaign,
    base: &Base,
    i: u64,
) -> Result<(Draw, Vec<ObstacleSection>, Outcome), CampaignError> {
    let mut attempt = 0;
    while let Some(d) = c.encounter(i, attempt).filter(|_| attempt <= MAX_REDRAWS) {
        // The placement flight is the `none` arm's (it does not see the
        // intruder): one simulation for both.
        if let Some((intruder, none)) = place_and_fly_none(base, &d).map_err(|e| sim_err(c, e))? {
            if !(start_well_clear(c)
                && starts_in_lowc(base, &d, &intruder).map_err(|e| sim_err(c, e))?)
            {
                return Ok((d, intruder, none));
            }
        }
        attempt += 1;
    }
    let d_safe = base.raw.avoidance.safe_distance_m;
    Err(
        match c.table.as_ref().and_then(|t| t.rows.get(i as usize)) {
            // A table's row is flown as given: it cannot be drawn again.
            Some(row) => CampaignError::Invalid {
                file: c.origin.clone(),
                key: "encounters".into(),
                problem: format!(
                    "the table's row {} (id {}) starts within d_safe ({d_safe} m) of the ownship; \
                 encounters start outside the alerting range: give it a longer time to the CPA",
                    i + 1,
                    row.id
                ),
            },
            None => CampaignError::Invalid {
                file: c.origin.clone(),
                key: "geometry".into(),
                problem: format!(
                    "encounter {i}: {} draws in a row start within d_safe ({d_safe} m) of the ownship{}; \
                 draw longer times to the CPA or faster closing",
                    MAX_REDRAWS + 1,
                    if start_well_clear(c) {
                        " or in loss of well clear (`geometry.start_well_clear`)"
                    } else {
                        ""
                    }
                ),
            },
        },
    )
}

/// The scenario encounter `i` of `c` flies for `arm`, validated: the
/// draw the campaign keeps (redraws included) with its intruder placed as
/// the campaign places it. To step one encounter (a Python `Simulation`,
/// a Gymnasium environment) as the campaign would fly it.
pub fn encounter_config(
    c: &Campaign,
    i: u64,
    arm: Arm,
) -> Result<(Draw, quatvo_sim::SimConfig), CampaignError> {
    let base = base_of(c).map_err(|e| sim_err(c, e))?;
    let (d, intruder, _) = placed(c, &base, i)?;
    let cfg = base
        .config(&base.scenario(arm, &d, &intruder))
        .map_err(|e| sim_err(c, e))?;
    Ok((d, cfg))
}

/// Encounter `i`'s rows, one per arm; an encounter that cannot be placed
/// or flown gives rows with its error instead (the shard goes on).
fn encounter_rows(c: &Campaign, base: &Base, i: u64) -> Vec<Row> {
    let mut last = None;
    match flown_rows(c, base, i, &mut last) {
        Ok(rows) => rows,
        Err(e) => {
            let draw = last.or_else(|| c.draw(i)).unwrap_or_else(|| unplaced(i));
            failed_rows(c, draw, &e.to_string())
        }
    }
}

/// A draw for an encounter that has none (past a table's end): its index.
fn unplaced(index: u64) -> Draw {
    Draw {
        index,
        time_to_cpa_s: 0.0,
        horizontal_miss_m: 0.0,
        side: 1.0,
        vertical_miss_m: 0.0,
        approach_angle_rad: 0.0,
        intruder_speed_m_s: 0.0,
        intruder_climb_m_s: 0.0,
        noise_seed: 0,
        redraws: 0,
        table_id: None,
        manoeuvre: crate::draw::Manoeuvre::NONE,
        intruders: 1,
        others: Default::default(),
    }
}

/// One row per arm of a failed encounter, each with `error`.
fn failed_rows(c: &Campaign, draw: Draw, error: &str) -> Vec<Row> {
    (c.file.arms.iter())
        .map(|name| Row {
            draw,
            arm: name.clone(),
            outcome: Outcome::NOT_FLOWN,
            extra_time_s: 0.0,
            extra_path_m: 0.0,
            error: Some(error.to_owned()),
        })
        .collect()
}

fn flown_rows(
    c: &Campaign,
    base: &Base,
    i: u64,
    last: &mut Option<Draw>,
) -> Result<Vec<Row>, CampaignError> {
    let (d, intruder, none_outcome) = placed(c, base, i)?;
    *last = Some(d);
    let outcomes =
        arm_outcomes(c, base, (&d, &intruder), none_outcome).map_err(|e| sim_err(c, e))?;
    let none = c.arms.iter().position(|a| *a == Arm::None).unwrap_or(0);
    let v_d = base.raw.goal.speed_m_s;
    let eta = |o: &Outcome| o.end_time_s + o.remaining_m / v_d;
    let reach = |o: &Outcome| o.path_length_m + o.remaining_m;
    let reference = outcomes[none];
    Ok(c.file
        .arms
        .iter()
        .zip(&outcomes)
        .map(|(name, o)| Row {
            draw: d,
            arm: name.clone(),
            outcome: *o,
            extra_time_s: eta(o) - eta(&reference),
            extra_path_m: reach(o) - reach(&reference),
            error: None,
        })
        .collect())
}

/// Every arm's outcome of the placed encounter `(d, intruder)`, in arm
/// order: `none`'s is the placement's; arms that share a trunk
/// ([`crate::branch`]) fly it once and branch at the first alert.
fn arm_outcomes(
    c: &Campaign,
    base: &Base,
    (d, intruder): (&Draw, &[ObstacleSection]),
    none_outcome: Outcome,
) -> Result<Vec<Outcome>, quatvo_sim::SimError> {
    let named: Vec<(Arm, &str)> = (c.arms.iter().copied())
        .zip(c.file.arms.iter().map(String::as_str))
        .collect();
    let mut out: Vec<Outcome> = vec![none_outcome; named.len()];
    let external = c.external.as_ref();
    for group in crate::branch::groups(base, &named) {
        let arms: Vec<(Arm, &str)> = group.iter().map(|&i| named[i]).collect();
        let got = match arms.as_slice() {
            [one] => vec![fly_with(base, *one, d, intruder, true, external)?],
            _ => crate::branch::fly_group(base, &arms, d, intruder, external)?,
        };
        for (&i, o) in group.iter().zip(got) {
            out[i] = o;
        }
    }
    Ok(out)
}

/// A campaign's encounters, drawn or from its table.
impl Campaign {
    /// Draw number `attempt` of encounter `i` (a table's row has one draw
    /// only: `None` for a later attempt, or past the table's end).
    #[must_use]
    pub fn encounter(&self, i: u64, attempt: u32) -> Option<crate::draw::Draw> {
        match (&self.table, &self.file.geometry) {
            (Some(t), _) => (attempt == 0)
                .then(|| table_draw(t, self.file.seed, i))
                .flatten(),
            (None, Some(g)) => Some(crate::draw::redraw(g, self.file.seed, i, attempt)),
            (None, None) => None,
        }
    }

    /// Encounter `i`'s first draw ([`Self::encounter`] with attempt 0).
    #[must_use]
    pub fn draw(&self, i: u64) -> Option<crate::draw::Draw> {
        self.encounter(i, 0)
    }
}

/// Row `index` of `table` as a draw of a campaign with `seed`, seeded as a
/// drawn encounter's first draw.
fn table_draw(table: &crate::table::EncounterTable, seed: u64, index: u64) -> Option<Draw> {
    let r = table.rows.get(usize::try_from(index).ok()?)?;
    let g = r.geometry;
    Some(Draw {
        index,
        time_to_cpa_s: g[0],
        horizontal_miss_m: g[1],
        side: r.side,
        vertical_miss_m: g[2],
        approach_angle_rad: g[3].to_radians(),
        intruder_speed_m_s: g[4],
        intruder_climb_m_s: g[5],
        noise_seed: crate::draw::noise_seed(seed, index),
        redraws: 0,
        table_id: Some(r.id),
        manoeuvre: crate::draw::Manoeuvre {
            turn_rate_rad_s: r.manoeuvre[0].to_radians(),
            climb_change_m_s: r.manoeuvre[1],
            before_cpa_s: r.manoeuvre[2],
        },
        intruders: 1,
        others: Default::default(),
    })
}

/// One arm's line of summary.json.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ArmSummary {
    /// Encounters with a loss of separation.
    pub los: u64,
    /// Their share.
    pub los_rate: f64,
    /// Its Wilson 95 % interval.
    pub los_rate_ci95: [f64; 2],
    /// P(LoS | arm) / P(LoS | none) (null when `none` has no LoS).
    pub risk_ratio: Option<f64>,
    /// Its 95 % interval.
    pub risk_ratio_ci95: Option<[f64; 2]>,
    /// How that interval was made.
    pub risk_ratio_method: &'static str,
    /// Losses of separation with the arm but not with `none`.
    pub induced: u64,
    /// Losses of separation in both.
    pub unresolved: u64,
    /// Mean extra flight time against `none`, s.
    pub mean_extra_time_s: f64,
    /// Its 95th percentile, s.
    pub p95_extra_time_s: f64,
    /// Share of encounters with an alert.
    pub alert_rate: f64,
    /// Share of encounters with an alert whose unequipped flight (`none`)
    /// kept separation: alerts that were not needed.
    pub nuisance_alert_rate: f64,
    /// Encounters with a near mid-air collision (the NMAC cylinder).
    pub nmac: u64,
    /// Their share.
    pub nmac_rate: f64,
    /// Its Wilson 95 % interval.
    pub nmac_rate_ci95: [f64; 2],
    /// P(NMAC | arm) / P(NMAC | none), as `risk_ratio` is for LoS.
    pub nmac_risk_ratio: Option<f64>,
    /// Its 95 % interval.
    pub nmac_risk_ratio_ci95: Option<[f64; 2]>,
    /// NMACs with the arm but not with `none`.
    pub nmac_induced: u64,
    /// Encounters with a loss of DAA well clear.
    pub lowc: u64,
    /// Their share.
    pub lowc_rate: f64,
    /// Its Wilson 95 % interval.
    pub lowc_rate_ci95: [f64; 2],
    /// P(LoWC | arm) / P(LoWC | none).
    pub lowc_risk_ratio: Option<f64>,
    /// Its 95 % interval.
    pub lowc_risk_ratio_ci95: Option<[f64; 2]>,
    /// Losses of well clear with the arm but not with `none`.
    pub lowc_induced: u64,
    /// Mean time in loss of well clear per encounter, s.
    pub mean_lowc_time_s: f64,
    /// Losses of separation the physical limit called avoidable when the
    /// arm was first warned (`quatvo_sim::limit`).
    pub los_avoidable: u64,
    /// Losses it called unavoidable.
    pub los_unavoidable: u64,
    /// Losses with no warning (the arm never entered its avoidance mode:
    /// `none`, or a threat never seen).
    pub los_unwarned: u64,
    /// The 95th percentile of the flights' greatest depth below their
    /// starting height, m (runs.parquet's `max_descent_below_start_m`).
    pub p95_descent_below_start_m: f64,
    /// The greatest of them, m.
    pub max_descent_below_start_m: f64,
    /// Flights that went more than [`DEEP_DESCENT_M`] below their start.
    pub descents_over_100_m: u64,
    /// The 95th percentile of the flights' greatest climb above their
    /// starting height, m.
    pub p95_climb_above_start_m: f64,
    /// The greatest airspeed of any flight, m/s.
    pub max_airspeed_m_s: f64,
    /// With the base's `[terrain]`, the flights that reached its ground
    /// (their smallest height above it zero or less); `None` without
    /// terrain, where nothing scores the ground.
    pub ground_collisions: Option<u64>,
    /// With terrain, the smallest height above the ground of any flight,
    /// m; `None` without.
    pub min_height_m: Option<f64>,
}

/// The flights' smallest heights above the ground, ascending, when the
/// base has terrain (every flown row then has one); `None` without.
fn ground_heights(mine: &[&&Row]) -> Option<Vec<f64>> {
    let mut h: Vec<f64> = (mine.iter())
        .filter_map(|r| r.outcome.excursion.min_height_m)
        .collect();
    h.sort_by(f64::total_cmp);
    (!h.is_empty()).then_some(h)
}

/// The depth below the start that [`ArmSummary::descents_over_100_m`]
/// counts: 100 m, the starting height of the shipped bases over a ground
/// at z = 0 that they do not model.
pub const DEEP_DESCENT_M: f64 = 100.0;

/// The 95th percentile of `sorted` (ascending; the nearest rank), 0 if empty.
fn p95(sorted: &[f64]) -> f64 {
    sorted
        .get(((0.95 * sorted.len() as f64).ceil() as usize).saturating_sub(1))
        .copied()
        .unwrap_or(0.0)
}

/// `key` of every row, ascending.
fn sorted_by(mine: &[&&Row], key: impl Fn(&Row) -> f64) -> Vec<f64> {
    let mut v: Vec<f64> = mine.iter().map(|r| key(r)).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// summary.json.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Summary {
    /// The version of the schema ([`quatvo_sim::SCHEMA_VERSION`]); the
    /// quatvo version is the provenance's.
    pub schema_version: u32,
    /// The campaign's name.
    pub name: String,
    /// Encounters flown and counted (the failed ones are not).
    pub encounters: u64,
    /// Encounters that could not be placed or flown: their rows carry the
    /// error, and no statistic counts them.
    pub failed: u64,
    /// The campaign's seed.
    pub seed: u64,
    /// What the results are of: the SHA-256 of every input (`digest`),
    /// the quatvo version and the inputs themselves.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// Draws refused in all for starting within the alerting range, and
    /// drawn again (`crate::draw::redraw`).
    pub redrawn: u64,
    /// One line per arm, by name.
    pub arms: BTreeMap<String, ArmSummary>,
}

/// The summary of `rows` (any order: they are sorted by encounter first).
#[must_use]
pub fn summarise(c: &Campaign, provenance: &Provenance, rows: &[Row]) -> Summary {
    let failed = rows
        .iter()
        .filter(|r| r.arm == "none" && r.error.is_some())
        .count() as u64;
    let mut rows: Vec<&Row> = rows.iter().filter(|r| r.error.is_none()).collect();
    rows.sort_by_key(|r| r.draw.index);
    let reference: BTreeMap<u64, Outcome> = rows
        .iter()
        .filter(|r| r.arm == "none")
        .map(|r| (r.draw.index, r.outcome))
        .collect();
    let n = reference.len() as u64;
    let arms = c
        .file
        .arms
        .iter()
        .map(|name| {
            let mine: Vec<&&Row> = rows.iter().filter(|r| &r.arm == name).collect();
            (name.clone(), arm_summary(name, &mine, &reference, n))
        })
        .collect();
    Summary {
        schema_version: quatvo_sim::SCHEMA_VERSION,
        name: c.file.name.clone(),
        encounters: n,
        failed,
        seed: c.file.seed,
        provenance: provenance.clone(),
        redrawn: rows
            .iter()
            .filter(|r| r.arm == "none")
            .map(|r| u64::from(r.draw.redraws))
            .sum(),
        arms,
    }
}

/// One volume's losses in an arm: the count, its rate with the Wilson
/// interval, the risk ratio against `none` with its interval, and the
/// losses the arm induced.
struct Losses {
    count: u64,
    rate: f64,
    rate_ci95: [f64; 2],
    ratio: RiskRatio,
    induced: u64,
}

/// The losses `lost` counts in `mine` (the arm's rows), paired with
/// `reference` (`none`'s outcome per encounter), over `n` encounters.
fn losses(
    name: &str,
    mine: &[&&Row],
    reference: &BTreeMap<u64, Outcome>,
    n: u64,
    lost: fn(&Outcome) -> bool,
) -> Losses {
    let pairs: Vec<(bool, bool)> = mine
        .iter()
        .map(|r| {
            (
                reference.get(&r.draw.index).is_some_and(lost),
                lost(&r.outcome),
            )
        })
        .collect();
    let count = pairs.iter().filter(|p| p.1).count() as u64;
    let ratio = if name == "none" {
        RiskRatio {
            ratio: Some(1.0),
            ci95: None,
            method: "reference",
        }
    } else {
        risk_ratio(&pairs)
    };
    Losses {
        count,
        rate: count as f64 / n.max(1) as f64,
        rate_ci95: wilson(count, n, Z95),
        ratio,
        induced: pairs.iter().filter(|p| p.1 && !p.0).count() as u64,
    }
}

fn arm_summary(
    name: &str,
    mine: &[&&Row],
    reference: &BTreeMap<u64, Outcome>,
    n: u64,
) -> ArmSummary {
    let los = losses(name, mine, reference, n, |o| o.los);
    let nmac = losses(name, mine, reference, n, |o| o.nmac);
    let lowc = losses(name, mine, reference, n, |o| o.lowc);
    let by_limit = |a: Option<bool>| {
        (mine.iter())
            .filter(|r| r.outcome.los && r.outcome.avoidable == a)
            .count() as u64
    };
    let safe_without = |r: &&&Row| !reference.get(&r.draw.index).is_some_and(|o| o.los);
    let extra = sorted_by(mine, |r| r.extra_time_s);
    let mean = extra.iter().sum::<f64>() / extra.len().max(1) as f64;
    let descent = sorted_by(mine, |r| r.outcome.excursion.max_descent_m);
    let climb = sorted_by(mine, |r| r.outcome.excursion.max_climb_m);
    let airspeed = sorted_by(mine, |r| r.outcome.excursion.max_airspeed_m_s);
    let heights = ground_heights(mine);
    let share = |k: usize| k as f64 / n.max(1) as f64;
    ArmSummary {
        los: los.count,
        los_rate: los.rate,
        los_rate_ci95: los.rate_ci95,
        risk_ratio: los.ratio.ratio,
        risk_ratio_ci95: los.ratio.ci95,
        risk_ratio_method: los.ratio.method,
        induced: los.induced,
        unresolved: los.count - los.induced,
        mean_extra_time_s: mean,
        p95_extra_time_s: p95(&extra),
        alert_rate: share(mine.iter().filter(|r| r.outcome.alert).count()),
        nuisance_alert_rate: share(
            mine.iter()
                .filter(|r| r.outcome.alert && safe_without(r))
                .count(),
        ),
        nmac: nmac.count,
        nmac_rate: nmac.rate,
        nmac_rate_ci95: nmac.rate_ci95,
        nmac_risk_ratio: nmac.ratio.ratio,
        nmac_risk_ratio_ci95: nmac.ratio.ci95,
        nmac_induced: nmac.induced,
        lowc: lowc.count,
        lowc_rate: lowc.rate,
        lowc_rate_ci95: lowc.rate_ci95,
        lowc_risk_ratio: lowc.ratio.ratio,
        lowc_risk_ratio_ci95: lowc.ratio.ci95,
        lowc_induced: lowc.induced,
        mean_lowc_time_s: mine.iter().map(|r| r.outcome.lowc_time_s).sum::<f64>()
            / mine.len().max(1) as f64,
        los_avoidable: by_limit(Some(true)),
        los_unavoidable: by_limit(Some(false)),
        los_unwarned: by_limit(None),
        p95_descent_below_start_m: p95(&descent),
        max_descent_below_start_m: descent.last().copied().unwrap_or(0.0),
        descents_over_100_m: descent.iter().filter(|d| **d > DEEP_DESCENT_M).count() as u64,
        p95_climb_above_start_m: p95(&climb),
        max_airspeed_m_s: airspeed.last().copied().unwrap_or(0.0),
        ground_collisions: heights
            .as_ref()
            .map(|h| h.iter().filter(|h| **h <= 0.0).count() as u64),
        min_height_m: heights.and_then(|h| h.first().copied()),
    }
}
