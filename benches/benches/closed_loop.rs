//! Criterion bench `closed_loop`: Simulation 1 of the paper flown to arrival
//! by the whole closed loop (guidance every 0.5 s, laws every 10 ms, RK4
//! every 1 ms, recording every 50 ms), beside the bare plant integrated over
//! the same number of steps with the inputs held. Goal (issue 4): the closed
//! loop costs at most 1.5× the bare plant. Issue 22: the same with
//! `protect = "well-clear"` (the exact well-clear cylinder VO in every
//! decision), beside the bare plant over that flight's own step count;
//! and with the kinodynamic VO, without and with `turn_buffer` (D53),
//! whose ratio is the turn buffer's cost; and Simulation 1 as a new file
//! flies it (the lines that state the paper's choices left out, so the
//! look-ahead, the kinodynamic VO, the NMAC volume, the turning intent and
//! the banked turns take their defaults), alone and with well clear: the
//! cost of it all. Each also prints the ratio of medians over 31
//! alternated pairs, and the median and quartiles of the pairs' own
//! ratios.
//!
//! `several_uavs`: the eight UAVs of `scenarios/examples/eight-uavs-antipodal.toml`
//! for 40 s of simulated time (all of them avoiding each other from t = 0)
//! beside its first UAV flying alone for the same 40 s, both by the stepper
//! with no observers and by `run` (with the metrics and their physical-limit
//! assessments). Goal (issue 9): eight cost at most 8.5× one. Because the
//! two are measured one after the other, a drift of the machine between
//! them moves criterion's ratio; so the bench first prints the ratio of
//! medians over 15 alternated pairs (one, eight), which a drift cannot
//! bias.

use criterion::{Criterion, criterion_group, criterion_main};
use quatvo_dynamics::{Controls, Plant};
use quatvo_io::LoadScenario as _;
use quatvo_sim::{SimConfig, run};
use std::hint::black_box;
use std::path::Path;

fn closed_loop(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper");
    let text = std::fs::read_to_string(dir.join("sim1.toml")).unwrap();
    let s = SimConfig::from_toml_str(&text, "sim1.toml", Some(&dir)).unwrap();
    let wc_text = text.replacen("protect = \"sphere\"", "protect = \"well-clear\"", 1);
    assert_ne!(wc_text, text);
    let wc = SimConfig::from_toml_str(&wc_text, "sim1.toml", Some(&dir)).unwrap();
    // The kinodynamic VO, without and with the turn buffer (D53): the
    // buffer's cost is the ratio of the two.
    let kino_text = text.replacen("kinodynamic = false", "kinodynamic = true", 1);
    assert_ne!(kino_text, text);
    let kino = SimConfig::from_toml_str(&kino_text, "sim1.toml", Some(&dir)).unwrap();
    let tb_text = kino_text.replacen(
        "kinodynamic = true",
        "kinodynamic = true\nturn_buffer = true",
        1,
    );
    let tb = SimConfig::from_toml_str(&tb_text, "sim1.toml", Some(&dir)).unwrap();
    // Simulation 1 as a new file flies it: the lines that state the
    // paper's choices left out, so every such key takes its default; and
    // those defaults with the most expensive volume, well clear.
    let def_text = quatvo_benches::without_paper_choices(&text);
    let def = SimConfig::from_toml_str(&def_text, "sim1.toml", Some(&dir)).unwrap();
    let def_wc_text = quatvo_benches::defaults_well_clear(&text);
    let def_wc = SimConfig::from_toml_str(&def_wc_text, "sim1.toml", Some(&dir)).unwrap();
    let mut group = c.benchmark_group("closed_loop");
    group.sample_size(20);
    let variants = [
        ("", &s),
        ("_well_clear", &wc),
        ("_kinodynamic", &kino),
        ("_turn_buffer", &tb),
        ("_defaults", &def),
        ("_defaults_well_clear", &def_wc),
    ];
    for (name, config) in variants {
        let steps = (run(config).unwrap().summary.sim_time_s / config.time().spec.plant_step_s)
            .round() as usize;
        eprintln!("closed_loop{name}: {steps} plant steps per run");
        alternated_loop_ratio(name, config, steps);
        group.bench_function(format!("paper_sim1_closed_loop{name}"), |b| {
            b.iter(|| black_box(run(black_box(config)).unwrap().summary.sim_time_s))
        });
        group.bench_function(format!("bare_plant_same_steps{name}"), |b| {
            b.iter(|| bare_plant(config, steps))
        });
    }
    group.finish();
}

/// Prints the medians of 31 alternated pairs (the closed loop of `s`,
/// then the bare plant over `steps`) and their ratio, which a drift of
/// the machine between criterion's two measurements cannot bias; and
/// the median and quartiles of the 31 pairs' own ratios.
fn alternated_loop_ratio(name: &str, s: &SimConfig, steps: usize) {
    let (mut looped, mut bare) = (Vec::new(), Vec::new());
    for _ in 0..31 {
        let t = std::time::Instant::now();
        black_box(run(black_box(s)).unwrap().summary.sim_time_s);
        looped.push(t.elapsed().as_secs_f64());
        let t = std::time::Instant::now();
        bare_plant(s, steps);
        bare.push(t.elapsed().as_secs_f64());
    }
    // Each pair's own ratio too: its two flights are a few ms apart, so
    // a drift of the machine moves both; their quartiles show the noise.
    let mut paired: Vec<f64> = looped.iter().zip(&bare).map(|(l, b)| l / b).collect();
    for v in [&mut looped, &mut bare, &mut paired] {
        v.sort_by(f64::total_cmp);
    }
    let (l, b) = (looped[15], bare[15]);
    eprintln!(
        "closed_loop{name} alternated: {:.2} ms / bare plant {:.2} ms, ratio {:.2} (goal <= 1.5); \
         pair by pair: median {:.2}, quartiles {:.2}-{:.2}",
        l * 1e3,
        b * 1e3,
        l / b,
        paired[15],
        paired[7],
        paired[23]
    );
}

/// The plant of `s`'s ownship integrated `steps` times at 1 ms with its
/// inputs held.
fn bare_plant(s: &SimConfig, steps: usize) -> glam::DVec3 {
    let held = Controls {
        thrust_n: 40.0,
        surfaces_rad: glam::DVec3::new(0.0, -0.02, 0.0),
    };
    let mut p = Plant::new(s.ownship().model().clone(), s.ownship().spec().initial);
    for _ in 0..steps {
        p.step(black_box(held), 1e-3).unwrap();
    }
    black_box(p.state.p_n)
}

fn several_uavs(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios/examples/eight-uavs-antipodal.toml");
    let eight = SimConfig::from_path(&path).unwrap();
    let mut b = eight.to_builder();
    b.time.duration_s = 40.0;
    let eight = b.clone().build().unwrap();
    b.uavs.truncate(1);
    let one = b.build().unwrap();
    alternated_ratios(&one, &eight);
    let mut group = c.benchmark_group("several_uavs");
    group.sample_size(10);
    for (name, config) in [("one_uav_40s", &one), ("eight_uavs_40s", &eight)] {
        group.bench_function(format!("stepper_{name}"), |b| {
            b.iter(|| {
                let mut sim = quatvo_sim::Simulation::new(black_box(config)).unwrap();
                black_box(sim.run_until(f64::INFINITY, &mut []).unwrap())
            })
        });
        group.bench_function(format!("run_{name}"), |b| {
            b.iter(|| black_box(run(black_box(config)).unwrap().summary.sim_time_s))
        });
    }
    group.finish();
}

/// Prints, for the stepper and for `run`, the medians of 15 alternated
/// pairs of flights (one UAV, then eight) and their ratio.
fn alternated_ratios(one: &SimConfig, eight: &SimConfig) {
    let stepper = |c: &SimConfig| {
        let mut sim = quatvo_sim::Simulation::new(black_box(c)).unwrap();
        black_box(sim.run_until(f64::INFINITY, &mut []).unwrap());
    };
    let observed = |c: &SimConfig| {
        black_box(run(black_box(c)).unwrap().summary.sim_time_s);
    };
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    for (name, fly) in [
        ("stepper", &stepper as &dyn Fn(&SimConfig)),
        ("run", &observed),
    ] {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for _ in 0..15 {
            for (c, out) in [(one, &mut a), (eight, &mut b)] {
                let t = std::time::Instant::now();
                fly(c);
                out.push(t.elapsed().as_secs_f64());
            }
        }
        let (m1, m8) = (median(a), median(b));
        eprintln!(
            "several_uavs alternated, {name}: one {:.2} ms, eight {:.2} ms, ratio {:.2} (goal <= 8.5)",
            m1 * 1e3,
            m8 * 1e3,
            m8 / m1
        );
    }
}

criterion_group!(benches, closed_loop, several_uavs);
criterion_main!(benches);
