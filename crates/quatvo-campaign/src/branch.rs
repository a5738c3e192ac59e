//! One trunk, many arms (issue 21 §7): the arms of an encounter whose
//! scenarios differ only in how they avoid (the plane policy, the velocity
//! source) fly one shared flight up to the first alert, and branch there.
//!
//! Before its first alert an arm's flight does not depend on how it would
//! avoid: the mode logic, the gate, the destination task, the laws and the
//! plant are the same, and neither the planes nor a velocity source is
//! consulted while the mode is off. So the trunk is flown once with the
//! first arm's scenario; at every guidance step it is copied
//! ([`quatvo_sim::Simulation::branch`], with its observers), and when the
//! mode turns on each arm goes on from the copy taken just before, with
//! its own decision and source. An encounter that never alerts gives every
//! arm the trunk's outcome. Each arm's outcome is the one it gives flown
//! alone, bit for bit (`tests/tests/campaign.rs`).

use crate::encounter::{Base, Flight, Outcome, Watch, fly_with, with_sources};
use crate::file::Arm;
use crate::{draw::Draw, external::ExternalArms};
use quatvo_io::scenario::{ObstacleSection, ScenarioFile};
use quatvo_sim::{Metrics, SimConfig, SimError, Simulation};

/// The arms `arms` (with their names) in groups that share a trunk: the
/// indices of arms whose scenarios are equal but for the plane policy.
/// `none` is left out (its flight is the placement's).
pub(crate) fn groups(base: &Base, arms: &[(Arm, &str)]) -> Vec<Vec<usize>> {
    let mut out: Vec<(ScenarioFile, Vec<usize>)> = Vec::new();
    for (i, (arm, _)) in arms.iter().enumerate() {
        if *arm == Arm::None {
            continue;
        }
        let key = trunk_key(base, *arm);
        match out.iter_mut().find(|(k, _)| *k == key) {
            Some((_, g)) => g.push(i),
            None => out.push((key, vec![i])),
        }
    }
    out.into_iter().map(|(_, g)| g).collect()
}

/// `arm`'s scenario with the plane policy set to the base's: what its
/// flight before the first alert depends on.
fn trunk_key(base: &Base, arm: Arm) -> ScenarioFile {
    let mut raw = base.arm_scenario(arm);
    raw.avoidance.plane_mode = base.raw.avoidance.plane_mode;
    raw.avoidance.fixed_plane_deg = base.raw.avoidance.fixed_plane_deg;
    raw
}

/// The outcomes of the arms `arms` of one group ([`groups`]) in encounter
/// `draw`, in their order.
pub(crate) fn fly_group(
    base: &Base,
    arms: &[(Arm, &str)],
    draw: &Draw,
    intruders: &[ObstacleSection],
    external: Option<&ExternalArms>,
) -> Result<Vec<Outcome>, SimError> {
    let cfgs = arms
        .iter()
        .map(|(a, _)| base.config(&base.scenario(*a, draw, intruders)))
        .collect::<Result<Vec<SimConfig>, _>>()?;
    let g = cfgs[0].ownship().guidance();
    let (goal, t_c) = (g.goal_n, draw.time_to_cpa_s);
    let Some(fork) = trunk(&cfgs[0], goal, t_c)? else {
        return arms
            .iter()
            .map(|&a| fly_with(base, a, draw, intruders, true, external))
            .collect();
    };
    let at = match fork {
        Fork::Shared(o) => return Ok(vec![o; arms.len()]),
        Fork::At(at) => at,
    };
    arms.iter()
        .zip(&cfgs)
        .map(|(&arm, cfg)| {
            let sim = at.sim.branch(cfg)?.ok_or_else(|| not_branched(cfg))?;
            let sim = with_sources(base, arm, sim, cfg, external)?;
            let (metrics, watch) = (at.metrics.clone(), at.watch.clone());
            Flight {
                sim,
                metrics,
                watch,
            }
            .finish(goal, t_c, true)
        })
        .collect()
}

/// Where the trunk ends.
enum Fork {
    /// It ended before any alert: every arm's outcome.
    Shared(Outcome),
    /// The flight and its observers just before the guidance step at
    /// which the mode turned on.
    At(Box<Flight>),
}

/// Flies the trunk of `cfg` to its first alert or its end; `None` when it
/// cannot be copied (each arm then flies alone).
fn trunk(cfg: &SimConfig, goal: glam::DVec3, t_c: f64) -> Result<Option<Fork>, SimError> {
    let g = cfg.ownship().guidance();
    let mut flight = Flight {
        sim: Simulation::new(cfg)?,
        metrics: Metrics::new(cfg),
        watch: Watch::new(g, *cfg.volumes()),
    };
    let mut before: Option<Flight> = None;
    loop {
        if flight.sim.guidance_due() {
            let Some(sim) = flight.sim.fork()? else {
                return Ok(None);
            };
            let (metrics, watch) = (flight.metrics.clone(), flight.watch.clone());
            before = Some(Flight {
                sim,
                metrics,
                watch,
            });
        }
        let end = flight.step(true)?;
        // Any UAV's alert: intruders that avoid too branch the arms as well.
        if (0..cfg.uavs().len()).any(|u| flight.sim.avoiding(u)) {
            return Ok(before.map(|f| Fork::At(Box::new(f))));
        }
        if end {
            return Ok(Some(Fork::Shared(flight.outcome(goal, t_c))));
        }
    }
}

fn not_branched(cfg: &SimConfig) -> SimError {
    SimError::Invalid {
        file: cfg.name().to_owned(),
        key: "arms".into(),
        problem: "the trunk could not be branched before its first alert".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The example campaign's arms, grouped as their scenario files say:
    /// `quatvo`, `fixed:45` and the three baselines with a velocity source
    /// fly the base's `all-threats` decision with its gate; `paper` (the
    /// printed gate and frames) and `mvp` (its own decision) fly alone.
    #[test]
    fn the_example_arms_share_one_trunk_but_paper_and_mvp() {
        let dir =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/campaigns");
        let base = Base::from_path(&dir.join("base-head-on.toml")).unwrap();
        let names = [
            "none",
            "quatvo",
            "paper",
            "fixed:45",
            "orca",
            "orca-plain",
            "tcas-like",
            "mvp",
        ];
        let arms: Vec<(Arm, &str)> = names.iter().map(|n| (Arm::parse(n).unwrap(), *n)).collect();
        assert_eq!(
            groups(&base, &arms),
            vec![vec![1, 3, 4, 5, 6], vec![2], vec![7]]
        );
    }
}
