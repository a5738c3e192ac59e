//! `cargo xtask fuzz [--cases N] [--seed S]`: a seeded random search over
//! the geometry (VO cone, plane selection) and the loaders of scenario
//! files, campaign files and DAIDALUS `.daa` files. It counts panics,
//! non-finite outputs and contract violations; all three must be 0. The tests run a short version of the same code. With
//! `QUATVO_FUZZ_SHOW=1` in the environment, each violation is printed.
//!
//! Contracts checked on every geometry case:
//! - every number returned is finite, and `|α| ≤ α_max`;
//! - a `One/TwoIntersections` answer lies outside the VO (parry3d's ray
//!   cast against a ball 1e-9 smaller than r_ps: tangency counts as outside);
//! - a `Clear` answer means v_UAV is outside the VO by the same oracle;
//! - the several-intruder entry point `avoid`, on the same encounter:
//!   finite, and a `Free` answer outside the VO by the same oracle.
//!
//! Scenario cases replace one number of a shipped scenario with an absurd
//! value (or drop a line); loading must return `Ok` or an error, never
//! panic, and what loads must have finite, bounded derived values. One
//! accepted file in 50 is also flown for 2,000 plant steps: no panic, and
//! finite metrics (a run may still fail with its typed error).
//!
//! Campaign cases do the same to a shipped campaign file; what loads must
//! draw 20 encounters with finite values. `.daa` cases replace a field of
//! a shipped `.daa` file with an absurd token, or drop, repeat or swap a
//! line; what reads must hold finite states, and turning it into a
//! scenario (with the head-on example as template) must not panic.

use glam::DVec3;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::Ball;
use quatvo_geometry::{AvoidanceCase, PAPER_PLANES_RAD, SFrame, VoCone, select_avoidance};
use quatvo_io::LoadScenario as _;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What a fuzz run found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Findings {
    /// Cases run.
    pub cases: u64,
    /// Panics caught.
    pub panics: u64,
    /// Non-finite outputs.
    pub non_finite: u64,
    /// Contract violations.
    pub violations: u64,
}

/// A magnitude spread over many decades, with a sign.
fn wide(rng: &mut StdRng, lo_exp: f64, hi_exp: f64) -> f64 {
    let m = 10f64.powf(rng.random_range(lo_exp..hi_exp));
    if rng.random_bool(0.5) { m } else { -m }
}

fn vec_wide(rng: &mut StdRng, lo: f64, hi: f64) -> DVec3 {
    DVec3::new(wide(rng, lo, hi), wide(rng, lo, hi), wide(rng, lo, hi))
}

/// Whether the relative velocity ray from the UAV enters the protected
/// sphere shrunk by 1e-9 (parry3d: an oracle independent of the cone code).
fn enters(p_uav: DVec3, p_obs: DVec3, v_obs: DVec3, r: f64, v: DVec3) -> bool {
    let rel = v - v_obs;
    if rel == DVec3::ZERO {
        return false;
    }
    let ray = Ray::new(p_uav - p_obs, rel);
    Ball::new(r * (1.0 - 1e-9))
        .cast_ray(&Pose::IDENTITY, &ray, f64::MAX, true)
        .is_some()
}

/// One geometry case: `Some(non_finite, violation)` unless it panicked.
fn geometry_case(rng: &mut StdRng) -> (bool, bool) {
    let p_uav = vec_wide(rng, -1.0, 4.0);
    let far = if rng.random_bool(0.01) { 160.0 } else { 4.0 };
    let p_obs = p_uav + vec_wide(rng, 0.0, far);
    let v_obs = vec_wide(rng, -2.0, 2.5);
    // A third of the cases at near-zero relative speed.
    let fast = if rng.random_bool(0.01) { 155.0 } else { 2.5 };
    let v_uav = if rng.random_bool(0.33) {
        v_obs + vec_wide(rng, -4.0, 0.0)
    } else {
        vec_wide(rng, -1.0, fast)
    };
    let r = 10f64.powf(rng.random_range(0.0..3.0));
    let alpha_max = rng.random_range(0.01..3.1);
    let Ok(cone) = VoCone::new(p_uav, p_obs, v_obs, r) else {
        return (false, false);
    };
    let cone_finite = cone.axis.is_finite()
        && cone.half_angle_rad.is_finite()
        && cone.distance_m.is_finite()
        && cone.d_ai_m.is_finite()
        && cone.r_vo_m.is_finite();
    let Ok(frame) = SFrame::from_velocity(v_uav) else {
        return (!cone_finite, false);
    };
    let Ok(sel) = select_avoidance(&cone, &frame, v_uav, &PAPER_PLANES_RAD, alpha_max) else {
        return (!cone_finite, false);
    };
    let s = sel.solution;
    let finite = cone_finite && s.velocity_n.is_finite() && s.alpha_rad.is_finite();
    let violation = match s.case {
        AvoidanceCase::Clear => enters(p_uav, p_obs, v_obs, r * (1.0 - 1e-6), v_uav),
        AvoidanceCase::OneIntersection | AvoidanceCase::TwoIntersections => {
            enters(p_uav, p_obs, v_obs, r, s.velocity_n)
        }
        AvoidanceCase::NoIntersection => false,
    } || s.alpha_rad.abs() > alpha_max + 1e-12;
    let (nf, v2) = avoid_case(p_uav, v_uav, frame, &[(p_obs, v_obs, r)], alpha_max);
    if (violation || v2) && std::env::var_os("QUATVO_FUZZ_SHOW").is_some() {
        eprintln!(
            "violation (geometry; select {violation}, avoid {v2}): p_uav {p_uav:?} v_uav {v_uav:?} \
             p_obs {p_obs:?} v_obs {v_obs:?} r {r} alpha_max {alpha_max}: {s:?}"
        );
    }
    (!finite || nf, violation || v2)
}

/// The same encounter through the several-intruder entry point: a free
/// answer must lie outside the VO (parry3d), and nothing may be NaN.
fn avoid_case(
    p_uav: DVec3,
    v_uav: DVec3,
    frame: SFrame,
    intruders: &[(DVec3, DVec3, f64)],
    alpha_max: f64,
) -> (bool, bool) {
    use quatvo_geometry::{AvoidConfig, AvoidOutcome, Intruder, Ownship, avoid};
    let own = Ownship {
        p_n: p_uav,
        v_n: v_uav,
        frame,
    };
    let list: Vec<Intruder> = intruders
        .iter()
        .map(|&(p_n, v_n, r)| Intruder {
            p_n,
            v_n,
            protected_radius_m: r,
            volume: None,
        })
        .collect();
    let cfg = AvoidConfig {
        planes_rad: &PAPER_PLANES_RAD,
        alpha_max_rad: alpha_max,
        refine: true,
        floor: None,
    };
    let Ok(a) = avoid(&own, &list, &cfg) else {
        return (false, false);
    };
    let nf = !(a.velocity_n.is_finite() && a.alpha_rad.is_finite());
    let bad = matches!(a.outcome, AvoidOutcome::Free { .. })
        && intruders
            .iter()
            .any(|&(p, v, r)| enters(p_uav, p, v, r, a.velocity_n));
    (nf, bad)
}

const ABSURD: [&str; 12] = [
    "0.0",
    "-1.0",
    "1e-300",
    "1e300",
    "1e16",
    "nan",
    "inf",
    "-inf",
    "4294967296.0",
    "1e308",
    "-1e308",
    "2.3283064365386963e-10",
];

/// The shipped files the loaders are fuzzed from.
#[derive(Clone, Debug, Default)]
pub struct Corpus {
    /// Scenario texts (paper and examples).
    pub scenarios: Vec<String>,
    /// Campaign file texts.
    pub campaigns: Vec<String>,
    /// `.daa` texts.
    pub daas: Vec<String>,
}

/// `text` with one `key = value` line's value replaced by an absurd one
/// (a line without ` = ` is dropped): `(the new text, the line changed)`.
fn mutate_toml(rng: &mut StdRng, text: &str) -> (String, usize) {
    let lines: Vec<&str> = text.lines().collect();
    let i = rng.random_range(0..lines.len());
    let mut out = String::with_capacity(text.len() + 32);
    for (j, l) in lines.iter().enumerate() {
        if j == i {
            if let Some((k, _)) = l.split_once(" = ") {
                let v = ABSURD[rng.random_range(0..ABSURD.len())];
                let v = if l.contains('[') {
                    format!("[{v}, {v}, {v}]")
                } else {
                    v.to_owned()
                };
                out.push_str(&format!("{k} = {v}\n"));
            }
            continue;
        }
        out.push_str(l);
        out.push('\n');
    }
    (out, i)
}

/// One scenario case: a shipped scenario with one number replaced.
fn scenario_case(rng: &mut StdRng, texts: &[String]) -> (bool, bool) {
    let text = &texts[rng.random_range(0..texts.len())];
    let lines: Vec<&str> = text.lines().collect();
    let (out, i) = mutate_toml(rng, text);
    match quatvo_sim::SimConfig::from_toml_str(&out, "<fuzz>", None) {
        Ok(c) => {
            let t = c.time();
            let bounded = t.max_steps <= quatvo_sim::MAX_PLANT_STEPS
                && t.steps_per_guidance() <= t.max_steps
                && c.obstacles().iter().all(|o| {
                    [0.0, 1e3].iter().all(|&t| {
                        let s = o.at(t);
                        s.p_n.is_finite() && s.v_n.is_finite()
                    })
                });
            // One accepted file in 50 is flown for up to 2,000 plant steps:
            // what validate accepts, run must fly (or fail with a typed
            // error), with finite metrics.
            let (nf, failed) = if rng.random_bool(0.02) {
                fly_briefly(&c)
            } else {
                (false, false)
            };
            if (nf || failed || !bounded) && std::env::var_os("QUATVO_FUZZ_SHOW").is_some() {
                eprintln!("violation (flown): line {}: {}", i + 1, lines[i]);
            }
            (nf, failed || !bounded)
        }
        // Every error names its key: a parameter the file-key table does
        // not know is a violation.
        Err(e) => {
            let m = e.to_string();
            let bad = m.is_empty() || m.contains("(unmapped)");
            if bad && std::env::var_os("QUATVO_FUZZ_SHOW").is_some() {
                eprintln!("violation: line {}: {m}", i + 1);
            }
            (false, bad)
        }
    }
}

/// One campaign case: a shipped campaign file with one number replaced.
/// What loads must draw 20 encounters with finite values.
fn campaign_case(rng: &mut StdRng, texts: &[String]) -> (bool, bool) {
    let text = &texts[rng.random_range(0..texts.len())];
    let (out, _) = mutate_toml(rng, text);
    match quatvo_campaign::Campaign::from_toml_str(&out, "<fuzz>", None) {
        Ok(c) => {
            let nf = (0..20.min(c.count)).any(|i| {
                c.draw(i).is_none_or(|d| {
                    format!("{d:?}").contains("NaN") || format!("{d:?}").contains("inf")
                })
            });
            (nf, false)
        }
        Err(e) => (false, e.to_string().is_empty()),
    }
}

/// Tokens a `.daa` field is replaced with.
const DAA_TOKENS: [&str; 10] = [
    "nan", "inf", "-1e400", "1e300", "", "x", "[m]", "0x10", "-0", "1e-320",
];

/// One `.daa` case: a field replaced, or a line dropped, repeated or
/// swapped with the next. What reads must hold finite states.
fn daa_case(
    rng: &mut StdRng,
    texts: &[String],
    template: &quatvo_io::ScenarioFile,
) -> (bool, bool) {
    let text = &texts[rng.random_range(0..texts.len())];
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let i = rng.random_range(0..lines.len());
    match rng.random_range(0..4) {
        0 => {
            let mut f: Vec<String> = lines[i].split([',', ' ']).map(str::to_owned).collect();
            let k = rng.random_range(0..f.len());
            f[k] = DAA_TOKENS[rng.random_range(0..DAA_TOKENS.len())].to_owned();
            lines[i] = f.join(" ");
        }
        1 => {
            lines.remove(i);
        }
        2 => lines.insert(i, lines[i].clone()),
        _ if i + 1 < lines.len() => lines.swap(i, i + 1),
        _ => {}
    }
    let out = lines.join("\n");
    match quatvo_io::daa::read_daa(&out) {
        Ok(f) => {
            let nf = f
                .states
                .iter()
                .any(|s| !(s.t_s.is_finite() && s.p_n.is_finite() && s.v_n.is_finite()));
            let _ = quatvo_io::daa::to_scenario(&f, template, "fuzz");
            (nf, false)
        }
        Err(e) => (false, e.to_string().is_empty()),
    }
}

/// Flies `c` for at most 2,000 plant steps: `(a metric is not finite, it
/// failed at the very first step)`.
fn fly_briefly(c: &quatvo_sim::SimConfig) -> (bool, bool) {
    let Ok(mut sim) = quatvo_sim::Simulation::new(c) else {
        return (false, true);
    };
    let mut m = quatvo_sim::Metrics::new(c);
    for k in 0..2000 {
        match sim.step(&mut [&mut m]) {
            // Failing at the very first step: validate accepted a file that
            // run cannot fly at all.
            Err(_) if k == 0 => return (false, true),
            Ok(true) | Err(_) => break,
            Ok(false) => {}
        }
    }
    let s = m.summary();
    let finite = s.sim_time_s.is_finite()
        && s.max_thrust_n.is_finite()
        && s.max_abs_deflection_deg.is_finite()
        && s.min_separation_m.is_none_or(f64::is_finite);
    (!finite, false)
}

/// Runs `cases` cases from `seed`: half geometry, a quarter scenario
/// files, an eighth each campaign files and `.daa` files (a kind whose
/// corpus is empty is replaced by geometry).
pub fn fuzz_cases(cases: u64, seed: u64, corpus: &Corpus) -> Findings {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut f = Findings::default();
    let template = corpus
        .scenarios
        .iter()
        .find_map(|t| quatvo_io::ScenarioFile::from_toml_str(t, "<template>").ok());
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for n in 0..cases {
        // Of every 8 cases: 4 geometry, 2 scenario files, 1 campaign file,
        // 1 `.daa` file.
        let r = catch_unwind(AssertUnwindSafe(|| match (n % 8, &template) {
            (1 | 5, _) if !corpus.scenarios.is_empty() => {
                scenario_case(&mut rng, &corpus.scenarios)
            }
            (3, _) if !corpus.campaigns.is_empty() => campaign_case(&mut rng, &corpus.campaigns),
            (7, Some(t)) if !corpus.daas.is_empty() => daa_case(&mut rng, &corpus.daas, t),
            _ => geometry_case(&mut rng),
        }));
        f.cases += 1;
        match r {
            Ok((nf, v)) => {
                f.non_finite += u64::from(nf);
                f.violations += u64::from(v);
            }
            Err(_) => f.panics += 1,
        }
    }
    std::panic::set_hook(hook);
    f
}

/// The texts of the files in `scenarios/<sub>/` (each of `subs`) that end
/// in `.<ext>`, in name order.
fn texts(root: &std::path::Path, subs: &[&str], ext: &str) -> Vec<String> {
    let mut out = Vec::new();
    for sub in subs {
        let Ok(rd) = std::fs::read_dir(root.join("scenarios").join(sub)) else {
            continue;
        };
        let mut files: Vec<_> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
        files.sort();
        for p in files
            .iter()
            .filter(|p| p.extension().is_some_and(|x| x == ext))
        {
            if let Ok(t) = std::fs::read_to_string(p) {
                out.push(t);
            }
        }
    }
    out
}

/// The shipped files: scenarios (paper and examples), campaign files, and
/// `.daa` samples.
pub fn shipped(root: &std::path::Path) -> Corpus {
    let campaigns = texts(root, &["campaigns"], "toml")
        .into_iter()
        .filter(|t| t.contains("arms"))
        .collect();
    Corpus {
        scenarios: texts(root, &["paper", "examples"], "toml"),
        campaigns,
        daas: texts(root, &["daa"], "daa"),
    }
}

#[allow(dead_code)] // used by xtask's main, not by the test that includes this file
/// `cargo xtask fuzz`.
pub fn fuzz(root: &std::path::Path, args: &[String]) -> Result<(), String> {
    let arg = |name: &str, default: u64| -> Result<u64, String> {
        match args.iter().position(|a| a == name) {
            Some(i) => args
                .get(i + 1)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| format!("{name} takes a whole number")),
            None => Ok(default),
        }
    };
    let (cases, seed) = (arg("--cases", 1_000_000)?, arg("--seed", 1)?);
    let corpus = shipped(root);
    let start = std::time::Instant::now();
    let f = fuzz_cases(cases, seed, &corpus);
    println!(
        "fuzz: {} cases (seed {seed}; half geometry, a quarter scenario files, an eighth \
         each campaign and .daa files) in {:.1} s: {} panics, {} non-finite, {} contract \
         violations",
        f.cases,
        start.elapsed().as_secs_f64(),
        f.panics,
        f.non_finite,
        f.violations
    );
    if f.panics + f.non_finite + f.violations > 0 {
        return Err("fuzz found problems".into());
    }
    Ok(())
}
