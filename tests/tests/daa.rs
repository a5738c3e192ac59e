//! DAIDALUS `.daa` interoperability: each shipped sample goes import → run
//! → export → import, and the second import gives the same intruder tracks
//! and the same ownship start as the first, within the exported file's
//! precision (four decimals of a metre).

use crate::common::{load_raw, scenario_path};
use quatvo_io::LoadScenario as _;
use quatvo_io::daa::{DaaTraffic, Imported, read_daa, to_scenario};
use quatvo_sim::{Observer, SimConfig, Simulation};
use std::path::Path;

/// Imports `text` with the head-on template into `dir` and builds it.
fn import(text: &str, dir: &Path, stem: &str) -> (Imported, SimConfig) {
    let daa = read_daa(text).unwrap();
    let mut raw = load_raw("examples/head-on.toml");
    raw.time.duration_s = 40.0;
    let imp = to_scenario(&daa, &raw, stem).unwrap();
    for (name, csv) in &imp.tracks {
        std::fs::write(dir.join(name), csv).unwrap();
    }
    let cfg = SimConfig::from_file(&imp.scenario, stem, Some(dir)).unwrap();
    (imp, cfg)
}

fn round_trip(sample: &str) {
    let dir = std::env::temp_dir().join(format!("quatvo-daa-{sample}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(scenario_path(&format!("daa/{sample}.daa"))).unwrap();
    let (first, cfg) = import(&text, &dir, "first");
    let mut traffic = DaaTraffic::new(&cfg);
    let mut sim = Simulation::new(&cfg).unwrap();
    sim.run_until(f64::INFINITY, &mut [&mut traffic as &mut dyn Observer])
        .unwrap();
    let exported = traffic.finish();
    let (second, cfg2) = import(&exported, &dir, "second");
    // The ownship's start.
    let (a, b) = (&first.scenario.aircraft, &second.scenario.aircraft);
    for k in 0..3 {
        assert!(
            (a.position_n_m[k] - b.position_n_m[k]).abs() < 2e-4,
            "position {k}"
        );
        assert!((a.velocity_b_m_s[k] - b.velocity_b_m_s[k]).abs() < 2e-4);
    }
    // Every intruder's track, at every exported time.
    let times: Vec<f64> = read_daa(&exported)
        .unwrap()
        .track("obstacle0")
        .iter()
        .map(|s| s.t_s)
        .collect();
    assert!(times.len() > 100, "{} samples", times.len());
    assert_eq!(cfg.obstacles().len(), cfg2.obstacles().len());
    for (o1, o2) in cfg.obstacles().iter().zip(cfg2.obstacles()) {
        for &t in &times {
            let d = (o1.at(t).p_n - o2.at(t).p_n).length();
            assert!(d < 2e-4, "{sample}: t = {t} s: tracks differ by {d} m");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn regress_euclidean_sample_round_trips() {
    round_trip("head-on-turning");
}

#[test]
fn regress_geodetic_sample_round_trips() {
    round_trip("crossing-geodetic");
}

/// The geodetic sample's intruder was placed 1200 m north and 1200 m east
/// of the ownship's start, 10 m above it (the generator's NED numbers,
/// written as WGS-84 latitude, longitude and feet): the import finds it
/// there within the file's rounding (10⁻⁸ deg ≈ 1 mm, 10⁻³ ft).
#[test]
fn regress_geodetic_sample_lands_where_it_was_placed() {
    let text = std::fs::read_to_string(scenario_path("daa/crossing-geodetic.daa")).unwrap();
    let f = read_daa(&text).unwrap();
    let own = f.track("UAV")[0];
    let intr = f.track("N123AB")[0];
    let rel = intr.p_n - own.p_n;
    assert!(
        (rel - glam::DVec3::new(1200.0, 1200.0, -10.0)).length() < 0.01,
        "{rel}"
    );
    assert!((intr.v_n - glam::DVec3::new(0.0, -40.0, 0.0)).length() < 0.01);
}
